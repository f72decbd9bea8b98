// divelab session report: draws the trend charts (uPlot) and checks the page
// against its own data. Everything it needs is in the page. `divelab serve`
// adds live.js, which calls window.divelabSession.update with new data when
// a dive completes.
(function () {
  'use strict';
  const problems = [];
  window.addEventListener('error', function (e) { problems.push('error: ' + e.message); });
  document.addEventListener('securitypolicyviolation', function (e) {
    problems.push('blocked: ' + e.blockedURI + ' (' + e.violatedDirective + ')');
  });
  const palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2',
                   '#17becf'];
  let charts = [];
  function fmt(v, digits) { return v == null || !isFinite(v) ? '–' : v.toFixed(digits); }
  function width(el) { return Math.max(320, Math.min(1100, el.clientWidth || 900)); }

  function draw(data) {
    charts.forEach(function (c) { c.plot.destroy(); });
    charts = [];
    (data.charts || []).forEach(function (spec) {
      const fig = document.getElementById('chart-' + spec.id);
      if (!fig) return;
      const el = fig.querySelector('.plot');
      try {
        const series = [{ label: 'dive #', value: function (u, v) { return v == null ? '–' : v; } }];
        spec.series.forEach(function (s, i) {
          series.push({ label: s.label, stroke: palette[i % palette.length], width: 1.5,
                        spanGaps: true, points: { show: true, size: 6 },
                        value: function (u, v) { return fmt(v, 3); } });
        });
        const opts = { width: width(el), height: 220, scales: { x: { time: false } },
                       axes: [{ label: 'dive in the session' }, { label: spec.unit }],
                       series: series, cursor: { drag: { x: true, y: false } } };
        const columns = [spec.x].concat(spec.series.map(function (s) { return s.values; }));
        charts.push({ id: spec.id, plot: new uPlot(opts, columns, el), el: el });
      } catch (e) {
        problems.push('chart ' + spec.id + ': ' + e.message);
      }
    });
  }
  window.addEventListener('resize', function () {
    charts.forEach(function (c) { c.plot.setSize({ width: width(c.el), height: 220 }); });
  });

  // The self-check: one table row per dive, a chart for every trend that has
  // data, nothing loaded (but the live page's own polls), nothing failed.
  function selfCheck(data) {
    const r = { rows: document.querySelectorAll('#dives tbody tr').length,
                expected_rows: data.rows.length, charts: 0, empty_charts: [], resources: 0,
                problems: problems };
    (data.charts || []).forEach(function (spec) {
      const c = charts.find(function (x) { return x.id === spec.id; });
      const values = spec.series.reduce(function (n, s) {
        return n + s.values.filter(function (v) { return v != null; }).length;
      }, 0);
      if (values === 0) return;
      if (c && c.el.querySelector('canvas')) r.charts++;
      else r.empty_charts.push(spec.id);
    });
    const live = new URL('.divelab/live.json', document.baseURI).href;
    r.resources = performance.getEntriesByType('resource').filter(function (e) {
      return e.name.indexOf('data:') !== 0 && e.name !== live;
    }).length;
    const ok = r.rows === r.expected_rows && r.empty_charts.length === 0 && r.resources === 0 &&
               problems.length === 0;
    const el = document.getElementById('self-check');
    el.setAttribute('data-status', ok ? 'pass' : 'fail');
    el.setAttribute('data-result', JSON.stringify(r));
    el.textContent = 'Self-check ' + (ok ? 'passed' : 'FAILED') + ': ' + r.rows + ' dives, ' +
        r.charts + ' charts drawn.';
  }

  const data = JSON.parse(document.getElementById('session-data').textContent);
  draw(data);
  selfCheck(data);
  window.divelabSession = {
    update: function (d) { draw(d); selfCheck(d); },
    problems: problems
  };
})();
