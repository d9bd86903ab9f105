/* The design-studies panel (halfcar/ui/studies.py), in the browser: a cancelled study says so, and a
   result whose inputs (the panel's fields, or the vehicle on the left) changed since it was computed is
   marked stale, so old curves are never taken for the new study. */
(function () {
  window.dash_clientside = Object.assign({}, window.dash_clientside, {
    studies: {
      cancelled: function (n, text) {
        if (!n) { return window.dash_clientside.no_update; }
        var was = (text || '').replace(/ — cancelled.*$/, '');
        return (was && was !== 'idle' ? was : 'no sweep') + ' — cancelled (press Run study to start again)';
      },
      stale: function (done, kind, pFrom, pTo, pCount, kR, y0, threshold, studyY0, vehicle) {
        if (!done || !done.inputs) { return ['', 'study-result']; }
        var now = [kind, pFrom, pTo, pCount, kR, y0, threshold, studyY0];
        var same = JSON.stringify(now) === JSON.stringify(done.inputs);
        var sameCar = !done.vehicle || !vehicle || vehicle.token === done.vehicle;
        if (same && sameCar) { return ['', 'study-result']; }
        var why = !same ? 'the study inputs' : 'the vehicle on the left';
        return ['⚠ Stale: ' + why + ' changed since this result was computed — press Run study to update it.',
                'study-result stale'];
      }
    }
  });
})();
