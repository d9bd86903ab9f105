/* The moving car (halfcar/ui/views/car.py, halfcar/figures/car.py): animates the SVG drawing from the
   current time response, in the browser: no request to the server per frame.

   The server writes the store #car-data: the drawing (svg), where its parts are (geometry, pixels),
   the run at a uniform time step (t0, dt, n and float32 base64 series x, phi, x1, x2, xr1, xr2) and
   the airborne intervals of each wheel.  Each animation frame moves the body by x and phi, each wheel
   by x_i, each road by xr_i, stretches the springs and dampers and bends the anti-roll bar between
   them, colours a tyre whose wheel is in the air, and moves a time cursor over the time-response
   plot.  Controls: #play (play / pause), #car-speed (0.1x to 1x of real time), #car-scrub (the time
   shown), #car-scale (displacements drawn x1 ... x10).  #car-animation carries data-token (the run it
   shows) and data-frame (frames drawn so far) for the page's checks. */
(function () {
  var S = {data: null, t: 0, playing: false, speed: 0.25, scale: 1, last: null, frame: 0, raf: null,
           svgText: null, el: {}};

  function decode(b64) {
    var bin = atob(b64), n = bin.length, bytes = new Uint8Array(n);
    for (var i = 0; i < n; i++) { bytes[i] = bin.charCodeAt(i); }
    return new Float32Array(bytes.buffer);
  }

  function stage() { return document.getElementById('car-animation'); }

  function duration() { var d = S.data; return d ? d.dt * (d.n - 1) : 0; }

  function at(a, t) {
    var d = S.data, u = (t - d.t0) / d.dt, i = Math.floor(u);
    if (i < 0) { return a[0]; }
    if (i >= d.n - 1) { return a[d.n - 1]; }
    var f = u - i;
    return a[i] * (1 - f) + a[i + 1] * f;
  }

  function inAir(intervals, t) {
    for (var i = 0; i < intervals.length; i++) {
      if (t >= intervals[i][0] && t < intervals[i][1]) { return true; }
    }
    return false;
  }

  function load(data) {
    var root = stage();
    if (!root || !data || !data.svg) { return; }
    var fresh = !S.data;
    S.data = {token: data.token, g: data.geometry, t0: data.t0, dt: data.dt, n: data.n,
              x: decode(data.x), phi: decode(data.phi), x1: decode(data.x1), x2: decode(data.x2),
              xr1: decode(data.xr1), xr2: decode(data.xr2), air1: data.air1, air2: data.air2};
    if (S.svgText !== data.svg || !root.querySelector('svg')) {
      root.innerHTML = data.svg;
      S.svgText = data.svg;
      var q = function (id) { return root.querySelector('#' + id); };
      S.el = {body: q('car-body'), w1: q('car-wheel-1'), w2: q('car-wheel-2'), r1: q('car-road-1'),
              r2: q('car-road-2'), s1: q('car-spring-1'), s2: q('car-spring-2'), d1: q('car-damper-1'),
              d2: q('car-damper-2'), rod1: q('car-rod-1'), rod2: q('car-rod-2'), bar: q('car-bar'),
              time: q('car-time'), note: q('car-scale-note')};
    }
    var dur = duration();
    if (S.t > dur) { S.t = fresh ? 0 : S.t % Math.max(dur, 1e-9); }
    root.setAttribute('data-token', data.token);
    render();
  }

  function bodyPoint(bx, by, th, u, v) {
    var c = Math.cos(th), s = Math.sin(th);
    return [bx + u * c - v * s, by + u * s + v * c];
  }

  function stretch(el, p0, p1) {  // a unit-length part along y from p0 to p1
    if (!el) { return; }
    var dx = p1[0] - p0[0], dy = p1[1] - p0[1], len = Math.sqrt(dx * dx + dy * dy) || 1;
    var nx = -dy / len, ny = dx / len;
    el.setAttribute('transform', 'matrix(' + [nx, ny, dx, dy, p0[0], p0[1]].join(',') + ')');
  }

  function damper(el, rod, p0, p1, len) {  // a cylinder of fixed length on the wheel, its rod to the body
    if (!el) { return; }
    var dx = p1[0] - p0[0], dy = p1[1] - p0[1], l = Math.sqrt(dx * dx + dy * dy) || 1;
    var deg = Math.atan2(dx, -dy) * 180 / Math.PI;
    el.setAttribute('transform', 'translate(' + p0[0] + ',' + p0[1] + ') rotate(' + deg + ')');
    var inside = Math.min(len * 0.55, l);
    rod.setAttribute('x1', p1[0]); rod.setAttribute('y1', p1[1]);
    rod.setAttribute('x2', p0[0] + dx / l * inside); rod.setAttribute('y2', p0[1] + dy / l * inside);
  }

  function render() {
    var d = S.data, e = S.el;
    if (!d || !e.body) { return; }
    var g = d.g, k = g.scale * S.scale, t = S.t;
    var x = at(d.x, t), phi = at(d.phi, t), xs = [at(d.x1, t), at(d.x2, t)], rs = [at(d.xr1, t), at(d.xr2, t)];
    var bx = g.cx, by = g.cy - k * x, th = S.scale * phi;
    e.body.setAttribute('transform', 'translate(' + bx + ',' + by + ') rotate(' + (th * 180 / Math.PI) + ')');
    var wheels = [e.w1, e.w2], roads = [e.r1, e.r2], springs = [e.s1, e.s2], dampers = [e.d1, e.d2];
    var rods = [e.rod1, e.rod2], air = [inAir(d.air1, t), inAir(d.air2, t)], hubs = [];
    for (var w = 0; w < 2; w++) {
      var wx = g.wheel_x[w], wy = g.wheel_y - k * xs[w];
      wheels[w].setAttribute('transform', 'translate(' + wx + ',' + wy + ')');
      wheels[w].classList.toggle('airborne', air[w]);
      var ry = g.wheel_y + g.radius - k * (g.static[w] + rs[w]);
      roads[w].setAttribute('transform', 'translate(' + wx + ',' + ry + ')');
      var inward = w === 0 ? 1 : -1;
      stretch(springs[w], [wx, wy - g.hub], bodyPoint(bx, by, th, g.attach[w], g.attach_y));
      damper(dampers[w], rods[w], [wx + inward * g.damper_dx, wy - g.hub],
             bodyPoint(bx, by, th, g.attach[w] + inward * g.damper_dx, g.attach_y), 34);
      hubs.push([wx + inward * 10, wy - g.hub]);
    }
    var mount = bodyPoint(bx, by, th, g.bar_x, g.bar_y);
    e.bar.setAttribute('points', [hubs[0], [hubs[0][0] + 0.25 * (mount[0] - hubs[0][0]), mount[1] + 4],
                                  mount, [hubs[1][0] + 0.25 * (mount[0] - hubs[1][0]), mount[1] + 4],
                                  hubs[1]].map(function (p) { return p.join(','); }).join(' '));
    var words = function (a) { return a ? 'in the air' : 'on the road'; };
    e.time.textContent = 't = ' + t.toFixed(3) + ' s · left ' + words(air[0]) + ' · right ' + words(air[1]);
    e.note.textContent = S.scale === 1 ? 'displacements true to scale' : 'displacements drawn ×' + S.scale;
    var scrub = document.getElementById('car-scrub');
    var dur = duration();
    if (scrub && document.activeElement !== scrub && dur > 0) { scrub.value = String(Math.round(1000 * t / dur)); }
    cursor(t);
  }

  var cursorEl = null;
  function cursor(t) {
    var gd = document.querySelector('#fig-time .js-plotly-plot');
    if (!cursorEl) {
      cursorEl = document.createElement('div');
      cursorEl.id = 'time-cursor';
      cursorEl.className = 'time-cursor';
      document.body.appendChild(cursorEl);
    }
    var fl = gd && gd._fullLayout, xa = fl && fl.xaxis;
    if (!S.data || !xa || !xa.l2p || gd.offsetParent === null) { cursorEl.style.display = 'none'; return; }
    var r = xa.range, lo = Math.min(r[0], r[1]), hi = Math.max(r[0], r[1]);
    if (t < lo || t > hi) { cursorEl.style.display = 'none'; return; }
    var top = Infinity, bottom = -Infinity;
    Object.keys(fl).forEach(function (key) {
      if (/^yaxis\d*$/.test(key) && fl[key]._length) {
        top = Math.min(top, fl[key]._offset);
        bottom = Math.max(bottom, fl[key]._offset + fl[key]._length);
      }
    });
    var box = gd.getBoundingClientRect();
    cursorEl.style.display = 'block';
    cursorEl.style.left = (box.left + window.scrollX + xa._offset + xa.l2p(t) - 1) + 'px';
    cursorEl.style.top = (box.top + window.scrollY + top) + 'px';
    cursorEl.style.height = Math.max(0, bottom - top) + 'px';
    cursorEl.setAttribute('data-t', t.toFixed(4));
  }

  function tick(now) {
    S.raf = null;
    if (!S.playing || !S.data) { return; }
    if (S.last !== null) {
      var dur = duration();
      S.t += (now - S.last) / 1000 * S.speed;
      if (S.t > dur) { S.t = dur > 0 ? S.t % dur : 0; }
    }
    S.last = now;
    render();
    S.frame += 1;
    var root = stage();
    if (root) { root.setAttribute('data-frame', String(S.frame)); }
    S.raf = requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    S.playing = on && !!S.data;
    S.last = null;
    var btn = document.getElementById('play');
    if (btn) {
      btn.textContent = S.playing ? '❚❚ Pause' : '▶ Play';
      btn.setAttribute('aria-pressed', S.playing ? 'true' : 'false');
    }
    if (S.playing && S.raf === null) { S.raf = requestAnimationFrame(tick); }
  }

  document.addEventListener('click', function (ev) {
    var btn = ev.target.closest && ev.target.closest('#play');
    if (btn) { setPlaying(!S.playing); return; }
    var sym = ev.target.closest && ev.target.closest('.car-svg .sym');
    if (sym && window.halfcarFocusControl) { window.halfcarFocusControl(sym.getAttribute('data-control')); }
  });
  document.addEventListener('input', function (ev) {
    var id = ev.target && ev.target.id;
    if (id === 'car-speed') {
      S.speed = Math.min(1, Math.max(0.1, parseFloat(ev.target.value) || 0.25));
      var lab = document.getElementById('car-speed-value');
      if (lab) { lab.textContent = S.speed.toFixed(2).replace(/0$/, '') + '×'; }
    } else if (id === 'car-scrub') {
      setPlaying(false);
      S.t = duration() * (parseFloat(ev.target.value) || 0) / 1000;
      render();
    }
  });
  document.addEventListener('change', function (ev) {
    var box = ev.target.closest && ev.target.closest('#car-scale');
    if (box && ev.target.value) { S.scale = parseFloat(ev.target.value) || 1; render(); }
  });
  window.addEventListener('scroll', function () { if (!S.playing && S.data) { cursor(S.t); } }, {passive: true});
  window.addEventListener('resize', function () { if (S.data) { cursor(S.t); } });
  // the time-response plot may be redrawn (new parameters, zoom): put the cursor back on it
  setInterval(function () { if (!S.playing && S.data) { cursor(S.t); } }, 500);

  window.halfcarCar = {state: S, play: setPlaying, render: render};
  window.dash_clientside = Object.assign({}, window.dash_clientside, {
    car: {
      load: function (data) {
        load(data);
        return window.dash_clientside.no_update;
      }
    }
  });
})();
