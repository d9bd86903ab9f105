/* PNG and SVG export of every view (the buttons in each card head, class "export"): the figure
   as the page shows it (zoom, turned helices, the pinned baseline), drawn by plotly.js itself in
   the browser -- no request to the server, no headless browser on it.  PNG at twice the screen
   resolution (as the toolbar's camera), SVG as vector graphics (WebGL layers -- the 3-D helices,
   the bifurcation diagram's points -- are embedded as images, as plotly.js does).  The file is
   halfcar-<view>.png / .svg. */
(function () {
  document.addEventListener('click', function (ev) {
    var btn = ev.target && ev.target.closest ? ev.target.closest('button.export') : null;
    if (!btn) { return; }
    var card = btn.closest('.card');
    var gd = card && card.querySelector('.js-plotly-plot');
    var fmt = btn.getAttribute('data-format');
    if (!gd || !window.Plotly || !gd._fullLayout || (fmt !== 'png' && fmt !== 'svg')) { return; }
    var name = 'halfcar-' + (btn.getAttribute('data-view') || 'figure');
    btn.disabled = true;
    window.Plotly.downloadImage(gd, {
      format: fmt, filename: name, scale: fmt === 'png' ? 2 : 1,
      width: gd._fullLayout.width, height: gd._fullLayout.height
    }).catch(function (e) { btn.title = 'export failed: ' + e; }).then(function () { btn.disabled = false; });
  });
})();
