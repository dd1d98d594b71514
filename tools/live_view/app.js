// The live page: the newest values from server.mjs over a WebSocket, into the DOM (each number
// also in a data-* attribute, exact, for tests) and two uPlot charts.
'use strict';
const $ = (id) => document.getElementById(id);
const fmt = (v, digits) => (v === null || v === undefined || Number.isNaN(v) ? '–' : Number(v).toFixed(digits));
let history = { t: [], mx: [], my: [], mz: [], sx: [], sy: [], sz: [], err: [] };
const HISTORY = 600;
let tipsPlot = null, errorPlot = null;

function makePlots() {
  if (typeof uPlot === 'undefined') return;
  const axes = [{ label: 'time [s]' }, {}];
  const scales = { x: { time: false } };
  tipsPlot = new uPlot({ width: 600, height: 300, axes, scales, series: [
    {}, { label: 'master x', stroke: '#1f77b4' }, { label: 'master y', stroke: '#2ca02c' }, { label: 'master z', stroke: '#9467bd' },
    { label: 'slave x', stroke: '#ff7f0e', dash: [4, 3] }, { label: 'slave y', stroke: '#d62728', dash: [4, 3] },
    { label: 'slave z', stroke: '#8c564b', dash: [4, 3] }] }, [[], [], [], [], [], [], []], $('plot-tips'));
  errorPlot = new uPlot({ width: 600, height: 170, axes, scales, series: [{}, { label: '|slave − master| [mm]', stroke: '#444' }] },
    [[], []], $('plot-error'));
}

function setNumber(id, value, digits) {
  const el = $(id);
  el.textContent = fmt(value, digits);
  el.dataset.value = value === null || value === undefined ? '' : String(value);
}

function showTip(who, tip) {
  if (!tip || !tip.position) return;
  const row = $(who);
  ['x', 'y', 'z'].forEach((a, i) => { setNumber(`${who}-${a}`, tip.position[i], 6); row.dataset[a] = String(tip.position[i]); });
  $(`${who}-seq`).textContent = String(tip.seq);
  row.dataset.seq = String(tip.seq);
}

function row(table, key, attr, cells) {
  let tr = table.querySelector(`tr[${attr}="${CSS.escape(key)}"]`);
  if (!tr) {
    tr = document.createElement('tr');
    tr.setAttribute(attr, key);
    for (let i = 0; i < cells.length; ++i) tr.appendChild(document.createElement('td'));
    table.appendChild(tr);
  }
  cells.forEach((c, i) => { tr.children[i].textContent = c; });
  return tr;
}

function show(s) {
  $('run-id').textContent = s.run.partition;
  $('run-domain').textContent = String(s.run.domain);
  $('scenario').textContent = s.run.scenario ? `· ${s.run.scenario.split('/').pop()}` : '';
  $('every').textContent = String(s.run.every);
  $('status').textContent = s.run.ended ? 'the run ended' : 'live';
  $('status').className = s.run.ended ? 'ended' : 'live';
  $('time-kind').textContent = s.time.kind === 'simulated' ? 'simulated time' : 'wall time';
  $('time-kind').dataset.kind = s.time.kind;
  setNumber('time-s', s.time.time_s, 3);
  $('duration-s').textContent = fmt(s.time.duration_s, 0);
  showTip('master', s.tips.master);
  showTip('slave', s.tips.slave);
  setNumber('error-mm', s.error_m === null ? null : s.error_m * 1e3, 3);

  const links = Object.entries(s.delay);
  $('delay-none').style.display = links.length ? 'none' : '';
  for (const [link, d] of links) {
    const tr = row($('delay-table'), link, 'data-link',
      [link, fmt(d.forward_p50_s * 1e3, 3), fmt(d.one_way_bound_s * 1e3, 3), fmt(d.rtt_p50_s * 1e3, 3), d.valid ? 'yes' : 'no']);
    Object.assign(tr.dataset, { forwardP50S: String(d.forward_p50_s), oneWayBoundS: String(d.one_way_bound_s), valid: String(d.valid) });
  }
  for (const [name, t] of Object.entries(s.topics).sort(([a], [b]) => a.localeCompare(b))) {
    const state = t.stale === null ? '–' : t.stale ? 'STALE' : 'fresh';
    const tr = row($('topic-table'), name, 'data-topic',
      [name, t.seq === null ? '–' : String(t.seq), String(t.taken), fmt(t.age_s === null ? null : t.age_s * 1e3, 1), state]);
    tr.children[4].className = t.stale ? 'stale' : t.stale === false ? 'fresh' : '';
    Object.assign(tr.dataset, { seq: String(t.seq), taken: String(t.taken), stale: String(t.stale) });
  }

  const m = s.tips.master?.position, sl = s.tips.slave?.position;
  if (s.history) {  // the first message: the points since the view started
    for (const k of Object.keys(history)) history[k] = s.history[k].slice();
    if (tipsPlot) tipsPlot.setData([history.t, history.mx, history.my, history.mz, history.sx, history.sy, history.sz]);
    if (errorPlot) errorPlot.setData([history.t, history.err]);
  } else if (m && sl && s.time.time_s !== null && !s.run.ended) {
    const h = history;
    h.t.push(s.time.time_s); h.mx.push(m[0]); h.my.push(m[1]); h.mz.push(m[2]);
    h.sx.push(sl[0]); h.sy.push(sl[1]); h.sz.push(sl[2]); h.err.push(s.error_m * 1e3);
    if (h.t.length > HISTORY) for (const k of Object.keys(h)) h[k].shift();
    if (tipsPlot) tipsPlot.setData([h.t, h.mx, h.my, h.mz, h.sx, h.sy, h.sz]);
    if (errorPlot) errorPlot.setData([h.t, h.err]);
  }
  document.body.dataset.updates = String(Number(document.body.dataset.updates || 0) + 1);
}

function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  ws.onmessage = (e) => show(JSON.parse(e.data));
  ws.onclose = () => { $('status').textContent = 'disconnected (the view stopped)'; };
}
makePlots();
connect();
