/* PNG and SVG export of every view (the buttons in each card head, class "export"): the figure
   as the page shows it (zoom, turned helices, the pinned baseline), drawn in the browser -- no
   request to the server, no headless browser on it.  A plotly figure is drawn by plotly.js
   itself (Plotly.downloadImage): PNG at twice the screen resolution (as the toolbar's camera),
   SVG as vector graphics (WebGL layers -- the 3-D helices, the bifurcation diagram's points --
   embedded as images, as plotly.js does).  The moving car is an SVG already: it is saved with
   its style rules inlined (they live in the page's style sheet), and rasterised for the PNG.
   The file is halfcar-<view>.png / .svg. */
(function () {
  function save(blob, name) {
    var a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = name;
    document.body.appendChild(a);
    a.click();
    setTimeout(function () { URL.revokeObjectURL(a.href); a.remove(); }, 1000);
  }

  function standalone(svg) {
    var copy = svg.cloneNode(true);
    var rules = [];
    Array.prototype.forEach.call(document.styleSheets, function (sheet) {
      var list;
      try { list = sheet.cssRules; } catch (e) { return; }  // another origin's sheet
      Array.prototype.forEach.call(list || [], function (r) {
        if (r.selectorText && r.selectorText.indexOf('.car-svg') >= 0) { rules.push(r.cssText); }
      });
    });
    var style = document.createElementNS('http://www.w3.org/2000/svg', 'style');
    style.textContent = rules.join('\n');
    copy.insertBefore(style, copy.firstChild);
    var box = svg.getBoundingClientRect();
    copy.setAttribute('width', String(Math.round(box.width)));
    copy.setAttribute('height', String(Math.round(box.height)));
    return {text: new XMLSerializer().serializeToString(copy), width: box.width, height: box.height};
  }

  function exportSvgDrawing(svg, fmt, name) {
    var out = standalone(svg);
    var blob = new Blob([out.text], {type: 'image/svg+xml'});
    if (fmt === 'svg') { save(blob, name + '.svg'); return Promise.resolve(); }
    return new Promise(function (resolve, reject) {
      var img = new Image();
      img.onload = function () {
        var canvas = document.createElement('canvas');
        canvas.width = Math.round(2 * out.width);
        canvas.height = Math.round(2 * out.height);
        var g = canvas.getContext('2d');
        g.fillStyle = 'white';
        g.fillRect(0, 0, canvas.width, canvas.height);
        g.drawImage(img, 0, 0, canvas.width, canvas.height);
        canvas.toBlob(function (png) { save(png, name + '.png'); resolve(); }, 'image/png');
      };
      img.onerror = reject;
      img.src = URL.createObjectURL(blob);
    });
  }

  document.addEventListener('click', function (ev) {
    var btn = ev.target && ev.target.closest ? ev.target.closest('button.export') : null;
    if (!btn) { return; }
    var card = btn.closest('.card');
    var fmt = btn.getAttribute('data-format');
    if (!card || (fmt !== 'png' && fmt !== 'svg')) { return; }
    var name = 'halfcar-' + (btn.getAttribute('data-view') || 'figure');
    var gd = card.querySelector('.js-plotly-plot');
    var drawing = gd ? null : card.querySelector('svg.car-svg');
    var job;
    if (gd && window.Plotly && gd._fullLayout) {
      job = window.Plotly.downloadImage(gd, {
        format: fmt, filename: name, scale: fmt === 'png' ? 2 : 1,
        width: gd._fullLayout.width, height: gd._fullLayout.height
      });
    } else if (drawing) {
      job = exportSvgDrawing(drawing, fmt, name);
    } else {
      return;
    }
    btn.disabled = true;
    job.catch(function (e) { btn.title = 'export failed: ' + e; }).then(function () { btn.disabled = false; });
  });
})();
