// divelab serve: keeps the session page current while the session is being
// analysed. Polls the session's live data (a relative address, so the access
// token in the page's path carries over) and, when it changed, redraws the
// latest dive, the counts, the dives table and the faults, then hands the
// data to the session script for the charts. Text from the data goes into the
// page as text only, never as markup.
(function () {
  'use strict';
  const status = document.getElementById('live-status');
  const intervalMs = Number(document.body.getAttribute('data-poll-ms')) || 2000;
  let data = JSON.parse(document.getElementById('session-data').textContent);
  let updates = 0;

  function el(tag, text, cls) {
    const e = document.createElement(tag);
    if (text != null) e.textContent = text;
    if (cls) e.className = cls;
    return e;
  }
  function fixed(v, digits) { return v == null || !isFinite(v) ? '–' : v.toFixed(digits); }

  function renderLatest(d) {
    const box = document.getElementById('latest');
    box.replaceChildren();
    const l = d.latest;
    if (!l) {
      box.appendChild(el('p', 'No dive analysed yet: the latest one appears here as soon as it is.',
                         'latest-none'));
      return;
    }
    const title = el('h2');
    const who = [l.athlete || '(no athlete)', l.dive || '(dive unknown)'].join(' · ');
    title.appendChild(document.createTextNode('Latest dive #' + l.index + ': ' + who + ' '));
    if (l.report) {
      const a = el('a', 'report');
      a.href = l.report;
      title.appendChild(a);
    }
    box.appendChild(title);
    const grid = el('dl', null, 'latest-numbers');
    l.numbers.forEach(function (n) {
      const item = el('div');
      item.appendChild(el('dt', n.label));
      item.appendChild(el('dd', n.text));
      grid.appendChild(item);
    });
    box.appendChild(grid);
    box.appendChild(el('p', l.advice, 'latest-advice'));
    if (l.warnings > 0) {
      box.appendChild(el('p', l.warnings + (l.warnings === 1 ? ' warning' : ' warnings') +
                         " about this dive's numbers: read the report before acting on them.",
                         'latest-warnings'));
    }
  }

  function renderCounts(d) {
    const c = d.counts;
    let text = d.source + ': ' + c.videos + ' videos, ' + c.done + ' analysed, ' + c.failed +
        ' failed';
    if (c.not_analysed > 0) text += ', ' + c.not_analysed + ' not analysed yet';
    document.querySelector('#summary p').textContent = text + '.';
  }

  function renderRows(d) {
    const body = document.querySelector('#dives tbody');
    body.replaceChildren();
    d.rows.forEach(function (r) {
      const tr = el('tr', null, r.status === 'done' ? 'done' : 'failed');
      tr.appendChild(el('td', String(r.index)));
      const id = el('td');
      if (r.report) {
        const a = el('a', r.id);
        a.href = r.report;
        id.appendChild(a);
      } else {
        id.textContent = r.id;
      }
      if (typeof r.recording_takeoff_s === 'number') {
        const tenths = Math.round(r.recording_takeoff_s * 10) / 10;
        const minutes = Math.floor(tenths / 60);
        const seconds = (tenths - 60 * minutes).toFixed(1);
        id.appendChild(document.createTextNode(' '));
        id.appendChild(el('span', 'at ' + minutes + ':' + (seconds < 10 ? '0' : '') + seconds, 'at'));
      }
      tr.appendChild(id);
      ['athlete', 'dive', 'date'].forEach(function (k) { tr.appendChild(el('td', r[k])); });
      let st = r.status;
      if (r.status === 'failed') st += ' in ' + r.stage + ': ' + r.message;
      tr.appendChild(el('td', st));
      d.columns.forEach(function (col) {
        tr.appendChild(el('td', fixed(r.metrics[col.key], col.digits), 'num'));
      });
      tr.appendChild(el('td', r.final_conclusion));
      body.appendChild(tr);
    });
  }

  function renderFaults(d) {
    const section = document.getElementById('faults');
    section.replaceChildren(el('h2', 'Faults concluded most often'));
    if (d.faults.length === 0) {
      section.appendChild(el('p', "No fault was concluded in this session's analysed dives."));
      return;
    }
    const table = el('table');
    const head = el('tr');
    ['fault', 'dives', 'which'].forEach(function (h) { head.appendChild(el('th', h)); });
    table.appendChild(el('thead')).appendChild(head);
    const body = table.appendChild(el('tbody'));
    d.faults.forEach(function (f) {
      const tr = el('tr');
      tr.appendChild(el('td', f.text));
      tr.appendChild(el('td', String(f.count), 'num'));
      tr.appendChild(el('td', f.dives.join(', ')));
      body.appendChild(tr);
    });
    section.appendChild(table);
  }

  // A live practice: whether the camera is still recording, for how long.
  function renderRecording(r) {
    const p = document.getElementById('recording');
    if (!p) return;
    if (!r) {
      p.hidden = true;
      return;
    }
    const s = Math.round(r.recorded_s);
    const clock = Math.floor(s / 60) + ':' + String(s % 60).padStart(2, '0');
    const dives = r.dives + (r.dives === 1 ? ' dive' : ' dives') + ' found';
    const still = r.ended_because === 'still recording';
    p.textContent = still
        ? 'Recording take ' + r.take + ': ' + clock + ' so far, ' + dives + '.'
        : 'Take ' + r.take + ' ended after ' + clock + ' (' + r.ended_because + '); ' + dives + '.';
    p.setAttribute('data-state', still ? 'recording' : 'ended');
    p.hidden = false;
  }

  function setStatus(text, state) {
    status.textContent = text;
    status.setAttribute('data-state', state);
    status.setAttribute('data-updates', String(updates));
    status.setAttribute('data-generation', data.generation);
  }

  function poll() {
    fetch('.divelab/live.json', { cache: 'no-store', credentials: 'same-origin' })
      .then(function (r) {
        if (!r.ok) {
          return r.text().then(function (t) { throw new Error('HTTP ' + r.status + ': ' + t); });
        }
        return r.json();
      })
      .then(function (d) {
        if (d.generation !== data.generation) {
          data = d;
          ++updates;
          renderLatest(d);
          renderCounts(d);
          renderRows(d);
          renderFaults(d);
          if (window.divelabSession) window.divelabSession.update(d);
        }
        renderRecording(d.recording);
        setStatus('Live: checked at ' + new Date().toLocaleTimeString() + '.', 'live');
      })
      .catch(function (e) {
        setStatus('Cannot reach divelab serve (' + e.message + '); trying again.', 'unreachable');
      })
      .finally(function () { setTimeout(poll, intervalMs); });
  }

  renderLatest(data);
  renderRecording(data.recording);
  setStatus('Live: updates as dives complete.', 'live');
  setTimeout(poll, intervalMs);
})();
