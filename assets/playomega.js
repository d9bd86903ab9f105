/* Play omega (halfcar/ui/views/car.py): step the road frequency across its slider's range, for a live
   "watch the wheels leave the road as we speed up".

   A click on #play-omega asks the server to prepare the steps (store #omega-prefetch: it computes the
   time responses into the cache and answers with the plan in #omega-plan); then each step sets the
   omega slider (or the vehicle speed v, when omega is set from it) as if it had been moved, waits until
   the views on screen show it, holds it for a moment, and goes on.  A second click stops.  The steps
   taken and how long each took to show are kept in window.halfcarPlayOmega.log, and the button carries
   data-visited (the values shown so far) for the page's checks. */
(function () {
  var P = {playing: false, plan: null, i: 0, timer: null, log: [], hold: 900, requested: null};

  function button() { return document.getElementById('play-omega'); }

  function label() {
    var b = button();
    if (b) {
      b.textContent = P.playing ? '■ Stop ω' : '▶ Play ω';
      b.setAttribute('aria-pressed', P.playing ? 'true' : 'false');
      b.setAttribute('data-visited', JSON.stringify(P.log.map(function (s) { return s.value; })));
    }
  }

  function expected() {
    var el = document.getElementById('view-tokens');
    try { return el && el.textContent ? JSON.parse(el.textContent) : {}; } catch (e) { return {}; }
  }

  // every view on screen shows the parameters the page expects (the ones off screen wait to be seen)
  function shown(exp) {
    var figs = {};
    try { figs = JSON.parse(document.getElementById('view-figures').textContent); } catch (e) { return false; }
    return Object.keys(figs).every(function (v) {
      var el = document.getElementById(figs[v]);
      if (!el || el.offsetParent === null) { return true; }
      var r = el.getBoundingClientRect();
      if (r.bottom <= -150 || r.top >= window.innerHeight + 150) { return true; }
      var tok = el.hasAttribute('data-token') ? el.getAttribute('data-token') : null;
      if (tok === null) {
        var gd = el.querySelector('.js-plotly-plot');
        tok = gd && gd.layout && gd.layout.meta ? gd.layout.meta.token : null;
      }
      return tok === exp[v];
    });
  }

  function stop() {
    P.playing = false;
    if (P.timer) { clearTimeout(P.timer); P.timer = null; }
    label();
  }

  function step() {
    if (!P.playing || !P.plan) { return; }
    if (P.i >= P.plan.values.length) { stop(); return; }
    var value = P.plan.values[P.i], control = P.plan.control;
    var before = JSON.stringify(expected());
    var thumb = document.querySelector('#omega [role=slider]');
    var now = thumb ? parseFloat(thumb.getAttribute('aria-valuenow')) : NaN;
    var same = Math.abs(P.plan.omegas[P.i] - now) < 1e-9;  // nothing will change: do not wait for it
    var t0 = performance.now();
    window.dash_clientside.set_props(control, {value: value});
    var wait = function () {
      if (!P.playing) { return; }
      var exp = expected();
      var done = (same || JSON.stringify(exp) !== before) && shown(exp);
      if (done || performance.now() - t0 > 10000) {
        P.log.push({value: value, omega: P.plan.omegas[P.i], ms: performance.now() - t0, ok: done});
        P.i += 1;
        label();
        P.timer = setTimeout(step, P.hold);
      } else {
        P.timer = setTimeout(wait, 8);
      }
    };
    P.timer = setTimeout(wait, 16);
  }

  document.addEventListener('click', function (ev) {
    if (!(ev.target.closest && ev.target.closest('#play-omega'))) { return; }
    if (P.playing) { stop(); return; }
    P.playing = true;
    P.log = [];
    P.i = 0;
    P.plan = null;
    label();
    P.requested = Date.now();
    window.dash_clientside.set_props('omega-prefetch', {data: {at: P.requested}});
  });

  window.halfcarPlayOmega = P;
  window.dash_clientside = Object.assign({}, window.dash_clientside, {
    playomega: {
      start: function (plan, title) {
        if (P.playing && plan && plan.values && plan.at === P.requested) {
          P.plan = plan;
          P.i = 0;
          step();
        }
        return window.dash_clientside.no_update;
      }
    }
  });
})();
