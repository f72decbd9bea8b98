// divelab report: draws the charts (uPlot), links evidence to plot times, and
// checks the page against its own data. Everything it needs is in the page.
(function () {
  'use strict';
  // Anything that goes wrong is kept for the self-check, which a browser test reads.
  const problems = [];
  const consoleError = console.error.bind(console);
  console.error = function () {
    problems.push('console: ' + Array.prototype.join.call(arguments, ' '));
    consoleError.apply(null, arguments);
  };
  window.addEventListener('error', function (e) { problems.push('error: ' + e.message); });
  document.addEventListener('securitypolicyviolation', function (e) {
    problems.push('blocked: ' + e.blockedURI + ' (' + e.violatedDirective + ')');
  });

  const data = JSON.parse(document.getElementById('report-data').textContent);
  const palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2',
                   '#17becf'];
  const phaseFill = {
    hurdle: 'rgba(90, 140, 255, 0.10)', contact: 'rgba(255, 150, 0, 0.15)',
    flight: 'rgba(60, 180, 90, 0.10)', after: 'rgba(128, 128, 128, 0.12)'
  };
  const charts = [];
  let markedTime = null;

  function fmt(v, digits) { return v == null || !isFinite(v) ? '–' : v.toFixed(digits); }

  // Phases shaded behind the series, and the time a link points at.
  function phasePlugin() {
    return {
      hooks: {
        drawClear: function (u) {
          const ctx = u.ctx, top = u.bbox.top, height = u.bbox.height;
          ctx.save();
          (data.phases || []).forEach(function (p) {
            const x0 = u.valToPos(p.start_s, 'x', true), x1 = u.valToPos(p.end_s, 'x', true);
            ctx.fillStyle = phaseFill[p.name] || 'rgba(0, 0, 0, 0.05)';
            ctx.fillRect(x0, top, Math.max(0, x1 - x0), height);
          });
          ctx.restore();
        },
        draw: function (u) {
          if (markedTime == null) return;
          const x = u.valToPos(markedTime, 'x', true);
          const ctx = u.ctx;
          ctx.save();
          ctx.strokeStyle = '#000';
          ctx.setLineDash([4, 3]);
          ctx.beginPath();
          ctx.moveTo(x, u.bbox.top);
          ctx.lineTo(x, u.bbox.top + u.bbox.height);
          ctx.stroke();
          ctx.restore();
        }
      }
    };
  }

  function chartWidth(el) { return Math.max(320, Math.min(1100, el.clientWidth || 900)); }

  function makeChart(spec, el) {
    const twoAxes = spec.axes.length > 1;
    const pairs = spec.id === 'timing';
    const series = [{ label: 't (s)', value: function (u, v) { return fmt(v, 3); } }];
    spec.series.forEach(function (s, i) {
      const colour = palette[(pairs ? Math.floor(i / 2) : i) % palette.length];
      series.push({
        label: s.label + ' (' + s.unit + ')',
        scale: s.scale ? 'y2' : 'y',
        stroke: colour,
        width: 1.5,
        dash: pairs && i % 2 === 1 ? [6, 4] : undefined,
        spanGaps: true,
        value: function (u, v) { return fmt(v, 3); }
      });
    });
    const axes = [{ label: 'time (s)' }, { label: spec.axes[0], scale: 'y' }];
    if (twoAxes) axes.push({ label: spec.axes[1], scale: 'y2', side: 1, grid: { show: false } });
    const scales = { x: { time: false } };
    if (twoAxes) scales.y2 = { auto: true };
    const opts = {
      width: chartWidth(el), height: 260, scales: scales, axes: axes, series: series,
      plugins: [phasePlugin()], cursor: { drag: { x: true, y: false } }
    };
    const columns = [spec.x].concat(spec.series.map(function (s) { return s.values; }));
    const u = new uPlot(opts, columns, el);
    charts.push({ id: spec.id, plot: u, el: el });
  }

  (data.charts || []).forEach(function (spec) {
    const fig = document.getElementById('chart-' + spec.id);
    if (!fig) return;
    try {
      makeChart(spec, fig.querySelector('.plot'));
    } catch (e) {
      problems.push('chart ' + spec.id + ': ' + e.message);
    }
  });

  function resizeAll(width) {
    charts.forEach(function (c) {
      c.plot.setSize({ width: width || chartWidth(c.el), height: 260 });
    });
  }
  window.addEventListener('resize', function () { resizeAll(); });
  // An A4 page is about 680 CSS px wide inside its margins.
  window.addEventListener('beforeprint', function () { resizeAll(680); });
  window.addEventListener('afterprint', function () { resizeAll(); });

  // Evidence and key-frame links: mark the time on every plot.
  document.querySelectorAll('[data-goto-time]').forEach(function (a) {
    a.addEventListener('click', function () {
      markedTime = parseFloat(a.getAttribute('data-goto-time'));
      charts.forEach(function (c) { c.plot.redraw(false); });
    });
  });

  // The self-check: every number on the page against the data, every chart
  // drawn with data, every picture decoded, nothing loaded, nothing failed.
  function selfCheck() {
    const r = { numbers: 0, wrong_numbers: [], charts: 0, empty_charts: [], images: 0,
                broken_images: [], illustrations: 0, resources: 0, problems: problems };
    document.querySelectorAll('[data-key]').forEach(function (el) {
      const key = el.getAttribute('data-key'), digits = +el.getAttribute('data-digits');
      const expected = data.summary[key], shown = parseFloat(el.textContent);
      r.numbers++;
      if (typeof expected !== 'number' ||
          !(Math.abs(shown - expected) <= 0.5 * Math.pow(10, -digits) + 1e-9))
        r.wrong_numbers.push(key + ': shown ' + el.textContent + ', data ' + expected);
    });
    (data.charts || []).forEach(function (spec) {
      const c = charts.find(function (x) { return x.id === spec.id; });
      const canvas = c && c.el.querySelector('canvas');
      const points = c ? c.plot.data.slice(1).reduce(function (n, s) {
        return n + s.filter(function (v) { return v != null; }).length;
      }, 0) : 0;
      if (canvas && canvas.width > 0 && points > 0) r.charts++;
      else r.empty_charts.push(spec.id);
    });
    Array.prototype.forEach.call(document.images, function (img) {
      if (img.complete && img.naturalWidth > 0) r.images++;
      else r.broken_images.push(img.alt);
    });
    r.illustrations = document.querySelectorAll('svg.illustration').length;
    r.resources = performance.getEntriesByType('resource').filter(function (e) {
      return e.name.indexOf('data:') !== 0;
    }).length;
    const ok = r.wrong_numbers.length === 0 && r.empty_charts.length === 0 &&
               r.broken_images.length === 0 && r.resources === 0 && problems.length === 0;
    const el = document.getElementById('self-check');
    el.setAttribute('data-status', ok ? 'pass' : 'fail');
    el.setAttribute('data-result', JSON.stringify(r));
    el.textContent = 'Self-check ' + (ok ? 'passed' : 'FAILED') + ': ' + r.numbers +
        ' numbers match summary.json, ' + r.charts + ' charts drawn, ' + r.images +
        ' key frames decoded.';
  }
  const decoding = Array.prototype.map.call(document.images, function (img) {
    return img.decode().catch(function () {});
  });
  Promise.all(decoding).then(selfCheck);
})();
