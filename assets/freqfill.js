/* The second step of the frequency view (halfcar/ui/views/freq.py): the steady state computed after the
   quick answer to a new car arrives in #freq-filled; it is painted only if the page still expects that
   figure (#view-tokens), so a fill for an older car is dropped.  If only the current point moved
   meanwhile (the omega lines of the quick figure were patched), it is painted with its omega lines
   moved to the current omega.  The overlay check box must be as it was asked: if it was switched,
   its own fill follows. */
(function () {
  function fill(filled, tokens, point, overlay) {
    var nu = window.dash_clientside.no_update;
    if (!filled || !filled.figure || typeof filled.token !== 'string') { return [nu, nu]; }
    var expected;
    try { expected = JSON.parse(tokens || '{}').freq; } catch (e) { return [nu, nu]; }
    var on = Array.isArray(overlay) && overlay.indexOf('on') >= 0;
    if (on !== filled.window || typeof expected !== 'string') { return [nu, nu]; }
    if (expected === filled.token) { return [filled.figure, filled.status]; }
    // the same sweep, theme and baseline, another current point: the token's middle part
    var head = filled.head, tail = filled.tail;
    var same = expected.length > head.length + tail.length && expected.indexOf(head) === 0 &&
        expected.slice(expected.length - tail.length) === tail;
    var middle = same ? expected.slice(head.length, expected.length - tail.length) : '';
    if (!same || /[:|]/.test(middle) || !point || typeof point.omega !== 'number') { return [nu, nu]; }
    var layout = Object.assign({}, filled.figure.layout);
    var shapes = (layout.shapes || []).slice();
    filled.omega_shapes.forEach(function (i) {
      if (shapes[i]) { shapes[i] = Object.assign({}, shapes[i], {x0: point.omega, x1: point.omega}); }
    });
    layout.shapes = shapes;
    layout.meta = Object.assign({}, layout.meta, {token: expected});
    return [Object.assign({}, filled.figure, {layout: layout}), filled.status];
  }

  window.dash_clientside = Object.assign({}, window.dash_clientside, {freq: {fill: fill}});
})();
