/* The page's own behaviour, in the browser (clientside callbacks of halfcar/ui/callbacks.py):

   - screen: {"narrow": true} on a phone-sized screen (max-width 700px), written at load and when the
     window crosses that width; the server draws the figures for it (one column, wrapped titles);
   - panel: whether the control panel is shown.  On a wide screen it is open unless folded away (the
     top bar's button) or in presentation mode; on a phone it is a drawer, closed until opened, and a
     preset closes it (to show its figure);
   - layout: the root's classes (presentation mode, panel open or folded, narrow) and, in presentation
     mode, which cards are shown: the chosen view and its companion (the moving car beside the time
     response);
   - scrollToView: a preset, or a view= link, brings its view into sight (in presentation mode it is
     the one shown);
   - omegaReadout: "ω = 2π·v/(3.6·T) = … rad/s" under the speed input;
   - halfcarFocusControl(id): from a symbol of the car drawing to its control (opens the panel). */
(function () {
  var NARROW = '(max-width: 700px)';

  function narrow() { return window.matchMedia(NARROW).matches; }
  function checked(v) { return Array.isArray(v) ? v.indexOf('on') >= 0 : !!v; }
  function json(id) {
    var el = document.getElementById(id);
    try { return el && el.textContent ? JSON.parse(el.textContent) : {}; } catch (e) { return {}; }
  }
  function triggered() {
    var ctx = window.dash_clientside.callback_context;
    return (ctx && ctx.triggered || []).map(function (t) { return t.prop_id; });
  }

  var lastNarrow = null;
  window.addEventListener('resize', function () {
    var now = narrow();
    if (lastNarrow !== null && now !== lastNarrow && window.dash_clientside.set_props) {
      window.dash_clientside.set_props('screen', {data: {narrow: now}});
    }
    lastNarrow = now;
  });

  var lastView = null;  // the view radio's value at the last scrollToView

  function scrollTo(view) {
    var graph = view ? document.getElementById(json('view-figures')[view] || ('fig-' + view)) : null;
    var card = graph ? graph.closest('.card') : null;
    if (!card) { return; }
    // after this answer's redraws, so that nothing moves the page under it
    setTimeout(function () {
      card.scrollIntoView({block: 'start', behavior: 'smooth'});
      keepInSight(card);
    }, 60);
  }

  // Views are drawn as they come into view, and a card drawn on the way (a table filled in) can push
  // the card sought down after the scroll has ended: follow it until it has stayed put for 4 s (at
  // most 20 s: a slow machine draws the cards on the way late), unless the user scrolls, clicks or
  // types meanwhile.
  var keeping = 0;  // the newest scroll's number: an older one's loop stops
  function keepInSight(card) {
    var mine = ++keeping;
    var start = performance.now();
    var until = start + 4000, cap = start + 20000, last = null, stopped = false;
    var USER = ['wheel', 'touchstart', 'keydown', 'mousedown'];
    function stop() { stopped = true; }
    USER.forEach(function (e) { window.addEventListener(e, stop, {passive: true}); });
    (function check() {
      var now = performance.now();
      if (stopped || mine !== keeping || now > until || now > cap || !card.isConnected) {
        USER.forEach(function (e) { window.removeEventListener(e, stop); });
        return;
      }
      var top = card.getBoundingClientRect().top;
      var margin = parseFloat(getComputedStyle(card).scrollMarginTop) || 0;
      var atEnd = window.innerHeight + window.scrollY >= document.documentElement.scrollHeight - 2;
      var moving = last !== null && Math.abs(top - last) >= 1;
      var offMark = last !== null && !moving && Math.abs(top - margin) > 8 && !atEnd;
      if (offMark) {
        card.scrollIntoView({block: 'start', behavior: 'smooth'});  // the scroll has settled off its mark
      }
      if (moving || offMark) {
        until = Math.max(until, now + 4000);  // not at rest on its mark yet: keep following
      }
      last = top;
      setTimeout(check, 200);
    })();
  }

  window.halfcarFocusControl = function (id) {
    var el = document.getElementById(id);
    if (!el) { return; }
    window.dash_clientside.set_props('panel', {data: {open: true}});
    var more = el.closest('details');
    if (more && !more.open) { more.open = true; }
    var control = el.closest('.control') || el;
    setTimeout(function () {
      control.scrollIntoView({block: 'center', behavior: 'smooth'});
      var focus = el.querySelector('[role=slider]') || (el.tagName === 'INPUT' ? el : el.querySelector('input'));
      if (focus) { focus.focus({preventScroll: true}); }
      control.classList.add('flash');
      setTimeout(function () { control.classList.remove('flash'); }, 1600);
    }, 250);
  };

  window.dash_clientside = Object.assign({}, window.dash_clientside, {
    page: {
      screen: function () {
        lastNarrow = narrow();
        return {narrow: lastNarrow};
      },
      panel: function (toggle, close, shade, present, screen, presets, panel) {
        var small = !!(screen && screen.narrow);
        var open = panel && typeof panel.open === 'boolean' ? panel.open : (!small && !checked(present));
        var trig = triggered();
        var has = function (s) { return trig.some(function (p) { return p.indexOf(s) === 0; }); };
        if (!panel) {
          open = !small && !checked(present);
        } else if (has('panel-toggle.')) {
          open = !open;
        } else if (has('panel-close.') || has('panel-shade.')) {
          open = false;
        } else if (has('present.')) {
          open = !checked(present) && !small;
        } else if (has('screen.')) {
          open = !small && !checked(present);
        } else if (trig.some(function (p) { return p.indexOf('"type":"preset"') >= 0; }) && small) {
          open = false;
        }
        if (panel && panel.open === open) { return window.dash_clientside.no_update; }
        return {open: open};
      },
      layout: function (present, view, panel, screen) {
        var on = checked(present), small = !!(screen && screen.narrow);
        var open = panel && typeof panel.open === 'boolean' ? panel.open : (!small && !on);
        var companions = json('view-companions');
        var shown = {};
        shown[view] = true;
        if (companions[view]) { shown[companions[view]] = true; }
        Object.keys(companions).forEach(function (k) { if (companions[k] === view) { shown[k] = true; } });
        var outs = window.dash_clientside.callback_context.outputs_list[1] || [];
        var cards = outs.map(function (o) {
          var key = o.id.index;
          return 'card card-' + key + (on && !shown[key] ? ' hidden' : '');
        });
        var root = 'app' + (on ? ' present' : '') + (open ? ' panel-open' : ' panel-closed') +
            (small ? ' narrow' : '');
        return [root, cards];
      },
      scrollToView: function (view, presets, reset) {
        var trig = window.dash_clientside.callback_context.triggered_id;
        // The view radio is rewritten on every change of the state (a slider moved): only a new view,
        // a preset or Reset scrolls; a slider moved while reading another card leaves the page be.
        var same = trig === 'view' && view === lastView;
        lastView = view;
        if (same) { return window.dash_clientside.no_update; }
        var target = view;
        if (trig && typeof trig === 'object' && trig.type === 'preset') {
          target = json('preset-views')[trig.index] || 'time';
        }
        if (document.querySelector('.app.present')) {
          window.scrollTo({top: 0});
        } else if (target && !(target === 'time' && window.scrollY < 10 && !(trig && trig.type))) {
          scrollTo(target);
        }
        return window.dash_clientside.no_update;
      },
      omegaReadout: function (drag, value, wavelength, drive) {
        var v = (drag === undefined || drag === null) ? value : drag;
        var T = parseFloat(wavelength);
        if (v === undefined || v === null || !isFinite(T) || T <= 0) { return ''; }
        var w = 2 * Math.PI * v / (3.6 * T);
        var text = 'ω = 2π·v/(3.6·T) = 2π·' + v + '/(3.6·' + T + ') = ' + w.toFixed(2) + ' rad/s';
        if (w < 1 || w > 100) { text += ' — outside 1–100 rad/s, ω is set to the nearest end'; }
        return checked(drive) ? text : text + ' (tick the box to use it)';
      }
    }
  });
})();
