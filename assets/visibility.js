/* Which views are on screen, for the server: a view off screen (scrolled away, or hidden in
   presentation mode) is not recomputed or redrawn until it comes into view.  Publishes
   {"visible": [...], "stale": [...]} to the store #visible-views (dash_clientside.set_props);
   "stale" are the visible views whose figure does not carry the token the page expects
   (#view-tokens), i.e. the ones to draw now.  A token names the parameters and the display mode
   (presentation mode, a narrow screen), so a view drawn in another mode is stale too.  A view that
   is not a plotly graph (the moving car) carries its token as data-token.  The views and their graphs are the registered
   ones, read from #view-figures ({view: graph id}, written by the layout). */
(function () {
  var FIGS = null;
  var VIEWS = [];
  var onScreen = {};
  var last = null;
  var t0 = performance.now();

  function drawnToken(view) {
    var el = document.getElementById(FIGS[view]);
    if (el && el.hasAttribute('data-token')) { return el.getAttribute('data-token'); }  // not a plotly graph
    var gd = el && el.querySelector('.js-plotly-plot');
    return gd && gd.layout && gd.layout.meta ? gd.layout.meta.token : null;
  }

  function expected() {
    var el = document.getElementById('view-tokens');
    try { return el && el.textContent ? JSON.parse(el.textContent) : {}; } catch (e) { return {}; }
  }

  function publish() {
    var exp = expected();
    var visible = VIEWS.filter(function (v) { return onScreen[v]; });
    var stale = visible.filter(function (v) { return !exp[v] || drawnToken(v) !== exp[v]; });
    var text = visible.join(',') + '|' + stale.join(',');
    if (text === last) { return; }
    last = text;
    window.dash_clientside.set_props('visible-views', {data: {visible: visible, stale: stale}});
  }

  function registered() {
    var el = document.getElementById('view-figures');
    try { return el && el.textContent ? JSON.parse(el.textContent) : null; } catch (e) { return null; }
  }

  function start() {
    FIGS = FIGS || registered();
    if (!FIGS) { setTimeout(start, 50); return; }
    VIEWS = Object.keys(FIGS);
    var els = VIEWS.map(function (v) { return document.getElementById(FIGS[v]); });
    // Start once the page load has drawn every view (the store is unset until then: all are drawn).
    var ready = window.dash_clientside && window.dash_clientside.set_props &&
        els.every(function (el) { return el; }) &&
        (VIEWS.every(function (v) { return drawnToken(v); }) || performance.now() - t0 > 20000);
    if (!ready) { setTimeout(start, 50); return; }
    var io = new IntersectionObserver(function (entries) {
      entries.forEach(function (e) { onScreen[e.target.getAttribute('data-view')] = e.isIntersecting; });
      publish();
    }, {rootMargin: '150px 0px'});
    VIEWS.forEach(function (v, i) { els[i].setAttribute('data-view', v); io.observe(els[i]); });
  }

  if (document.readyState === 'loading') {
    document.addEventListener('DOMContentLoaded', start);
  } else {
    start();
  }
})();
