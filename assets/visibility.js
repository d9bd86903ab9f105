/* Which views are on screen, for the server: a view off screen (scrolled away, or hidden in
   presentation mode) is not recomputed or redrawn until it comes into view.  Publishes
   {"visible": [...], "stale": [...]} to the store #visible-views (dash_clientside.set_props);
   "stale" are the visible views whose figure does not carry the token the page expects
   (#view-tokens), i.e. the ones to draw now.  Until it first publishes, the server draws only the
   views of the first screen (#first-drawn).  A token names the parameters and the display mode
   (presentation mode, a narrow screen), so a view drawn in another mode is stale too.  A view that
   is not a plotly graph (the moving car) carries its token as data-token.  The views and their graphs are the registered
   ones, read from #view-figures ({view: graph id}, written by the layout). */
(function () {
  var FIGS = null;
  var VIEWS = [];
  var onScreen = {};
  var last = null;
  var lastStale = [];
  var seq = 0;
  var t0 = performance.now();

  function drawnToken(view) {
    var el = document.getElementById(FIGS[view]);
    if (el && el.hasAttribute('data-token')) { return el.getAttribute('data-token'); }  // not a plotly graph
    var gd = el && el.querySelector('.js-plotly-plot');
    return gd && gd.layout && gd.layout.meta ? gd.layout.meta.token : null;
  }

  function parsed(id) {  // the JSON text of a hidden element of the layout, or null
    var el = document.getElementById(id);
    try { return el && el.textContent ? JSON.parse(el.textContent) : null; } catch (e) { return null; }
  }

  function expected() { return parsed('view-tokens') || {}; }

  function send(visible, stale) {
    var text = visible.join(',') + '|' + stale.join(',');
    if (text === last) { return; }
    last = text;
    lastStale = stale;
    seq += 1;
    window.dash_clientside.set_props('visible-views', {data: {visible: visible, stale: stale, n: seq}});
  }

  function publish() {
    var exp = expected();
    var visible = VIEWS.filter(function (v) { return onScreen[v]; });
    send(visible, visible.filter(function (v) { return !exp[v] || drawnToken(v) !== exp[v]; }));
  }

  // Once every view the last report named stale is drawn, say so in #settled-views, which only the
  // state callback reads: it then treats them as up to date (a new current point is a patch of a
  // view, not a redraw), and no view callback fires for it.  Only those: a view whose answer is on
  // its way after a slider change is not stale, and is not reported.
  function settle() {
    if (!lastStale.length) { return; }
    var exp = expected();
    if (lastStale.every(function (v) { return exp[v] && drawnToken(v) === exp[v]; })) {
      lastStale = [];
      window.dash_clientside.set_props('settled-views', {data: {n: seq}});
    }
  }

  function start() {
    FIGS = FIGS || parsed('view-figures');
    if (!FIGS) { setTimeout(start, 50); return; }
    VIEWS = Object.keys(FIGS);
    // Start once the page load has drawn its views: those of the first screen, as the server lists
    // them in #first-drawn (the others wait until they come into view), else every view.
    var first = parsed('first-drawn');
    var waitFor = Array.isArray(first) ? first.filter(function (v) { return FIGS[v]; }) : VIEWS;
    var ready = window.dash_clientside && window.dash_clientside.set_props &&
        VIEWS.every(function (v) { return document.getElementById(FIGS[v]); }) &&
        (waitFor.every(function (v) { return drawnToken(v); }) || performance.now() - t0 > 20000);
    if (!ready) { setTimeout(start, 50); return; }
    var io = new IntersectionObserver(function (entries) {
      entries.forEach(function (e) {
        if (e.target.isConnected) { onScreen[e.target.getAttribute('data-view')] = e.isIntersecting; }
      });
      publish();
    }, {rootMargin: '150px 0px'});
    var els = VIEWS.map(function () { return null; });  // the nodes observed
    function observe() {
      // A graph not yet drawn can be replaced by its component once that has loaded: follow the node.
      VIEWS.forEach(function (v, i) {
        var el = document.getElementById(FIGS[v]);
        if (!el || el === els[i]) { return; }
        if (els[i]) { io.unobserve(els[i]); }
        els[i] = el;
        el.setAttribute('data-view', v);
        io.observe(el);
      });
    }
    observe();
    setInterval(function () { observe(); settle(); }, 400);
  }

  if (document.readyState === 'loading') {
    document.addEventListener('DOMContentLoaded', start);
  } else {
    start();
  }
})();
