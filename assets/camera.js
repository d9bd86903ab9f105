/* Keep the user's 3-D camera (the helices of the phase-portrait view).

   uirevision keeps what the user did over a redraw, but Dash 4's dcc.Graph redraws a figure right after
   a relayout (it writes the edit into its figure prop), and a 3-D scene comes back from that redraw with
   the camera of the figure: the helix turned while dragging and snapped back on release.  This keeps,
   per graph and scene, the last camera the user set (plotly_relayout) and puts it back after every
   redraw of the same figure family (same layout.uirevision): on release, and when new data arrive after
   a slider change.  A reset (double click, the toolbar's home) is a camera the user set too.  It writes
   the camera into the plot directly (no relayout, so no request and no redraw loop) and into
   gd.layout.sceneN.camera, where the page's checks read it. */
(function () {
  var saved = {};  // graph id -> {rev: uirevision, cams: {sceneId: camera}}

  function same(a, b) { return JSON.stringify(a) === JSON.stringify(b); }

  function restore(gd) {
    var key = gd.parentElement && gd.parentElement.id, s = saved[key];
    if (!s || !gd._fullLayout || s.rev !== gd.layout.uirevision) { return; }
    Object.keys(s.cams).forEach(function (sid) {
      var full = gd._fullLayout[sid], sc = full && full._scene;
      if (!sc || !sc.getCamera) { return; }
      var cam = s.cams[sid];
      gd.layout[sid] = gd.layout[sid] || {};
      gd.layout[sid].camera = JSON.parse(JSON.stringify(cam));
      full.camera = JSON.parse(JSON.stringify(cam));
      var eye = sc.glplot && sc.glplot.camera ? Array.from(sc.glplot.camera.eye) : null;
      var want = cam.eye ? [cam.eye.x, cam.eye.y, cam.eye.z] : null;
      var off = !eye || !want || eye.some(function (v, i) { return Math.abs(v - want[i]) > 1e-6; });
      if (off && sc.setViewport) { sc.setViewport(full); }  // the scene's own way to take a camera
    });
  }

  function hook(gd) {
    if (gd._halfcarCamera || !gd.on) { return; }
    gd._halfcarCamera = true;
    gd.on('plotly_relayout', function (ev) {
      var key = gd.parentElement && gd.parentElement.id;
      Object.keys(ev || {}).forEach(function (k) {
        var m = /^(scene\d*)\.camera$/.exec(k);
        if (!m || !key) { return; }
        if (!saved[key] || saved[key].rev !== gd.layout.uirevision) {
          saved[key] = {rev: gd.layout.uirevision, cams: {}};
        }
        saved[key].cams[m[1]] = JSON.parse(JSON.stringify(ev[k]));
        // the redraw that follows a relayout may come a little later
        [30, 150, 400, 900].forEach(function (ms) { setTimeout(function () { restore(gd); }, ms); });
      });
    });
    gd.on('plotly_afterplot', function () { restore(gd); });
  }

  setInterval(function () {
    document.querySelectorAll('.js-plotly-plot').forEach(function (gd) {
      if (gd._fullLayout && gd._fullLayout._has && gd._fullLayout._has('gl3d')) { hook(gd); }
    });
  }, 300);
})();
