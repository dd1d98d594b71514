// teleop view: a live page of a running scenario (docs/live_view.md).
//
// `teleop topic echo` (a participant of its own in the run's domain and partition) prints the run's
// samples as JSON lines, one in --every per topic; this keeps the newest of each, serves the page
// (index.html, app.js, uPlot from node_modules) on 127.0.0.1 with node:http, and pushes the newest
// values to every page over a WebSocket (the `ws` package) at 15 Hz. With --run-dir it stops
// --linger seconds after the run ended (its summary.json appears or its launcher is gone).
import { spawn, execFile } from 'node:child_process';
import { readFileSync, existsSync } from 'node:fs';
import { createServer } from 'node:http';
import { createInterface } from 'node:readline';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { WebSocketServer } from 'ws';

const here = dirname(fileURLToPath(import.meta.url));
const { values: opt } = parseArgs({
  options: {
    teleop: { type: 'string', default: 'teleop' },
    domain: { type: 'string' },
    partition: { type: 'string' },
    port: { type: 'string', default: '8765' },
    every: { type: 'string', default: '10' },
    discovery: { type: 'string', default: '1' },
    linger: { type: 'string', default: '2' },
    'run-dir': { type: 'string' },
  },
});
if (opt.domain === undefined || opt.partition === undefined) {
  console.error('teleop view: server.mjs needs --domain and --partition (teleop view passes them)');
  process.exit(2);
}
const PUSH_HZ = 15;
const STALE_NS = 100e6;  // a topic whose newest sample is older than this on its stamp clock is stale
const HISTORY = 600;     // points per plot series (40 s at 15 Hz)
// What the page always shows, whether or not the run has them (the echo waits for a late writer).
const WANTED = ['master/measured_cp', 'slave/measured_cp', 'delay/estimate', 'lockstep/clock', 'run_control'];

const where = ['--domain', opt.domain, '--partition', opt.partition, '--discovery', opt.discovery];
const runDir = opt['run-dir'];
const runJson = runDir && existsSync(join(runDir, 'run.json')) ? JSON.parse(readFileSync(join(runDir, 'run.json'), 'utf8')) : null;

// --- the newest values ---------------------------------------------------------------------------
const state = {
  run: { partition: opt.partition, domain: Number(opt.domain), time_mode: runJson?.time_mode ?? null,
         scenario: runJson?.scenario ?? null, every: Number(opt.every), ended: false },
  topics: {},        // name -> {taken, echoed, seq, source_time_ns, arrival_ns}
  tips: {},          // 'master' | 'slave' -> {seq, position, source_time_ns}
  delay: {},         // link -> {valid, forward_p50_s, one_way_bound_s, rtt_p50_s, samples, seq}
  clocks: {},        // service -> tick_time_ns
  start_time_ns: null,
  duration_s: null,
};

function take(line) {
  let j;
  try { j = JSON.parse(line); } catch { return; }
  const t = (state.topics[j.topic] ??= { taken: 0, echoed: 0, seq: null, source_time_ns: null, arrival_ns: null });
  const s = j.sample ?? {};
  t.taken = j.taken ?? t.taken + 1;
  t.echoed += 1;
  t.seq = s.sequence_number ?? s.seq ?? t.seq;
  t.source_time_ns = j.source_time_ns;
  t.arrival_ns = j.arrival_ns;
  if (j.topic === 'master/measured_cp' || j.topic === 'slave/measured_cp') {
    const who = j.topic.split('/')[0];
    state.tips[who] = { seq: s.sequence_number, position: s.position, source_time_ns: j.source_time_ns };
  } else if (j.topic === 'delay/estimate') {
    state.delay[s.link] = { valid: s.valid, forward_p50_s: s.forward?.p50_s, one_way_bound_s: s.one_way_bound_s,
                            rtt_p50_s: s.rtt?.p50_s, samples: s.forward?.samples, seq: s.sequence_number,
                            estimator: s.estimator, responder: s.responder };
  } else if (j.topic === 'lockstep/clock') {
    state.clocks[s.service] = s.tick_time_ns;
  } else if (j.topic === 'run_control' && s.command === 'RUN_START') {
    state.start_time_ns = s.start_time_ns;
    state.duration_s = s.duration_s;
  }
}

/// What the page gets: the newest values, the run's time and each topic's staleness.
function snapshot() {
  const lockstep = Object.keys(state.clocks).length > 0 || state.run.time_mode === 'lockstep';
  const ticks = Object.values(state.clocks);
  // The stamp clock's "now": simulated time in lockstep (the newest tick), the host's clock otherwise.
  const now_ns = lockstep ? (ticks.length ? Math.max(...ticks) : null) : Date.now() * 1e6;
  const time_s = now_ns !== null && state.start_time_ns !== null ? (now_ns - state.start_time_ns) * 1e-9 : null;
  const topics = {};
  for (const [name, t] of Object.entries(state.topics)) {
    const age_ns = now_ns !== null && t.source_time_ns !== null ? now_ns - t.source_time_ns : null;
    // run_control is written once (start) and once more (stop): not a stream that goes stale.
    const stale = name === 'run_control' || age_ns === null ? null : age_ns > STALE_NS;
    topics[name] = { ...t, age_s: age_ns === null ? null : age_ns * 1e-9, stale };
  }
  let error_m = null;
  const m = state.tips.master?.position, sl = state.tips.slave?.position;
  if (m && sl) error_m = Math.hypot(sl[0] - m[0], sl[1] - m[1], sl[2] - m[2]);
  return { run: state.run, time: { kind: lockstep ? 'simulated' : 'wall', time_s, duration_s: state.duration_s },
           tips: state.tips, error_m, delay: state.delay, clocks: state.clocks, topics, sent_ns: Date.now() * 1e6 };
}

// --- the echo ------------------------------------------------------------------------------------
let echo = null;
function startEcho(topics) {
  echo = spawn(opt.teleop, ['topic', 'echo', ...topics, ...where, '--every', opt.every], { stdio: ['ignore', 'pipe', 'pipe'] });
  createInterface({ input: echo.stdout }).on('line', take);
  createInterface({ input: echo.stderr }).on('line', (l) => console.error(l));
  echo.on('exit', (code, signal) => {
    echo = null;
    if (!stopping) console.error(`teleop view: teleop topic echo ended (${signal ?? code})`);
  });
}
// Every topic the run has now, and those the page shows in any case.
execFile(opt.teleop, ['topic', 'list', ...where], (err, stdout) => {
  const listed = err ? [] : stdout.split('\n').map((l) => l.split('  ')[0]).filter((n) => n);
  if (err) console.error(`teleop view: teleop topic list: ${err.message.trim()}`);
  if (!stopping) startEcho([...new Set([...WANTED, ...listed])]);
});

// --- the page ------------------------------------------------------------------------------------
const files = {
  '/': ['index.html', 'text/html; charset=utf-8'],
  '/index.html': ['index.html', 'text/html; charset=utf-8'],
  '/app.js': ['app.js', 'text/javascript; charset=utf-8'],
  '/uPlot.min.css': ['node_modules/uplot/dist/uPlot.min.css', 'text/css; charset=utf-8'],
  '/uPlot.iife.min.js': ['node_modules/uplot/dist/uPlot.iife.min.js', 'text/javascript; charset=utf-8'],
};
const http = createServer((req, res) => {
  const path = new URL(req.url, 'http://localhost').pathname;
  if (path === '/state.json') {
    res.writeHead(200, { 'content-type': 'application/json' });
    return res.end(JSON.stringify(snapshot()));
  }
  const f = files[path];
  if (!f) {
    res.writeHead(404, { 'content-type': 'text/plain' });
    return res.end('not found\n');
  }
  try {
    const body = readFileSync(join(here, f[0]));
    res.writeHead(200, { 'content-type': f[1], 'cache-control': 'no-store' });
    res.end(body);
  } catch (e) {
    res.writeHead(500, { 'content-type': 'text/plain' });
    res.end(`${f[0]}: ${e.message} (npm ci in tools/live_view; deploy/setup does it)\n`);
  }
});
const wss = new WebSocketServer({ server: http, path: '/ws' });
// The plots' points since the view started (one per push), sent whole to a page when it connects.
const history = { t: [], mx: [], my: [], mz: [], sx: [], sy: [], sz: [], err: [] };
function remember(snap) {
  const m = snap.tips.master?.position, sl = snap.tips.slave?.position;
  if (!m || !sl || snap.time.time_s === null || state.run.ended) return;
  const h = history;
  h.t.push(snap.time.time_s); h.mx.push(m[0]); h.my.push(m[1]); h.mz.push(m[2]);
  h.sx.push(sl[0]); h.sy.push(sl[1]); h.sz.push(sl[2]); h.err.push(snap.error_m * 1e3);
  if (h.t.length > HISTORY) for (const k of Object.keys(h)) h[k].shift();
}
wss.on('connection', (ws) => ws.send(JSON.stringify({ ...snapshot(), history })));
const pusher = setInterval(() => {
  const snap = snapshot();
  remember(snap);
  if (wss.clients.size === 0) return;
  const msg = JSON.stringify(snap);
  for (const c of wss.clients) if (c.readyState === 1) c.send(msg);
}, 1000 / PUSH_HZ);

http.on('error', (e) => {
  console.error(`teleop view: cannot serve on 127.0.0.1:${opt.port}: ${e.message}`);
  stop(1);
});
http.listen(Number(opt.port), '127.0.0.1', () => {
  console.log(`teleop view: http://127.0.0.1:${opt.port}/ (run ${opt.partition} on domain ${opt.domain}; Ctrl-C stops)`);
});

// --- the end -------------------------------------------------------------------------------------
let stopping = false;
function stop(code) {
  if (stopping) return;
  stopping = true;
  clearInterval(pusher);
  if (echo) echo.kill('SIGINT');
  for (const c of wss.clients) c.close();
  http.close();
  setTimeout(() => process.exit(code), 300).unref();
}
process.on('SIGINT', () => stop(0));
process.on('SIGTERM', () => stop(0));

function runEnded() {
  if (existsSync(join(runDir, 'summary.json'))) return true;
  const pid = runJson?.launcher_pid;
  if (!pid) return false;
  try { process.kill(pid, 0); return false; } catch (e) { return e.code === 'ESRCH'; }
}
if (runDir) {
  const watch = setInterval(() => {
    if (!runEnded()) return;
    clearInterval(watch);
    state.run.ended = true;
    console.log(`teleop view: the run ended; stopping in ${opt.linger} s`);
    setTimeout(() => stop(0), Number(opt.linger) * 1000);
  }, 500);
}
