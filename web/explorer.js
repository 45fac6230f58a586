// The explorer's page: the controls hold the state (CLI option names, mirrored in the URL), every
// change asks the server's JSON API (the library's commands) and redraws the panels with uPlot.
'use strict';

// The sliders: CLI option name, range, step. Their defaults come from the server (/api/options).
const SLIDERS = [
  ['n', 1, 10000, 1], ['friction', 0.1, 5, 0.01], ['gx', 0.1, 20, 0.1], ['gv', 0.1, 20, 0.1],
  ['rho-x', 0, 1, 0.01], ['rho-v', 0, 1, 0.01], ['headway', 0, 3, 0.05], ['tau', 0.01, 1, 0.01],
  ['sensing-delay', 0, 1, 0.01], ['comm-delay', 0, 1, 0.01], ['actuation-delay', 0, 1, 0.01],
];
const MODEL = ['preset', 'topology', ...SLIDERS.map(s => s[0])];
const client = Math.random().toString(36).slice(2, 10);
const defaults = {};
const state = {};           // the options that differ from the defaults
const results = {};         // the latest answer of each request
const pending = {};         // AbortController per request kind
const plots = {};
window.explorer = { state, results, plots, updates: 0, lastLatencyMs: null };

const $ = id => document.getElementById(id);
const hyphen = k => k.replace(/_/g, '-');

function setStatus(text, kind) { const s = $('status'); s.textContent = text; s.dataset.state = kind; }

function modelQuery(extra) {
  const q = new URLSearchParams();
  for (const k of MODEL) if (state[k] !== undefined) q.set(k, state[k]);
  for (const [k, v] of Object.entries(extra || {})) q.set(k, v);
  return q;
}

// A request of one kind; a newer one of the same kind aborts it here and cancels it on the server.
async function ask(kind, endpoint, query) {
  if (pending[kind]) pending[kind].abort();
  const controller = new AbortController();
  pending[kind] = controller;
  query.set('client', client + '-' + kind);
  const response = await fetch('/api/' + endpoint + '?' + query, { signal: controller.signal });
  const body = await response.json();
  if (pending[kind] === controller) delete pending[kind];
  if (response.status === 409) throw new DOMException('cancelled', 'AbortError');
  if (!response.ok) throw new Error(body.error || response.statusText);
  results[kind] = body;
  return body;
}

function value(k) { return state[k] !== undefined ? state[k] : defaults[k]; }
function num(k) { return Number(value(k)); }

function buildControls() {
  const box = $('sliders');
  for (const [k, lo, hi, step] of SLIDERS) {
    const row = document.createElement('div');
    row.className = 'slider';
    row.innerHTML = `<span>${k}</span><input type="range" id="s-${k}" min="${lo}" max="${hi}" ` +
      `step="${step}" data-option="${k}"><input type="number" id="v-${k}" step="${step}" data-option="${k}">`;
    box.appendChild(row);
  }
  for (const el of document.querySelectorAll('[data-option]')) {
    el.addEventListener('input', () => {
      const k = el.dataset.option;
      if (k === 'preset') { for (const s of SLIDERS) delete state[s[0]]; delete state.topology; }
      if (el.value === String(defaults[k])) delete state[k]; else state[k] = el.value;
      if (el.id.startsWith('s-')) $('v-' + k).value = el.value;
      if (el.id.startsWith('v-')) $('s-' + k).value = el.value;
      schedule();
    });
  }
  $('traced').addEventListener('change', schedule);
  $('reset').addEventListener('click', () => { for (const k of Object.keys(state)) delete state[k]; showState(); schedule(); });
  $('export-toml').addEventListener('click', exportToml);
  $('export-json').addEventListener('click', () => download('platoon-explore.json', JSON.stringify(results, null, 2), 'application/json'));
  $('export-csv').addEventListener('click', exportCsv);
  for (const b of document.querySelectorAll('.png')) b.addEventListener('click', () => exportPng(b.dataset.panel));
}

function showState() {
  for (const k of MODEL) {
    for (const id of [k, 's-' + k, 'v-' + k]) { const el = $(id); if (el) el.value = value(k); }
  }
}

// The preset's values as the server used them (the model of the stability answer).
function showModel(parameters) {
  for (const [k] of SLIDERS) {
    const p = parameters[k.replace(/-/g, '_')];
    if (state[k] === undefined && typeof p === 'number') { $('s-' + k).value = p; $('v-' + k).value = p; }
  }
}

function readUrl() {
  const q = new URLSearchParams(location.search);
  for (const [k, v] of q) if (MODEL.includes(hyphen(k))) state[hyphen(k)] = v;
  if (q.has('traced')) $('traced').value = q.get('traced');
}

function writeUrl() {
  const q = modelQuery();
  if ($('traced').value) q.set('traced', $('traced').value);
  const url = location.pathname + (q.toString() ? '?' + q : '');
  history.replaceState(null, '', url);
}

let scheduled = false;
function schedule() {
  if (scheduled) return;
  scheduled = true;
  // A timer, not requestAnimationFrame: the latter never fires in a tab in the background.
  setTimeout(() => { scheduled = false; update(); }, 0);
}

// The predicted transient sets the simulated interval: a little past one half period T.
function horizon(waves) {
  const n = num('n');
  if (waves && waves.c_plus && waves.c_minus) {
    return Math.min(5000, Math.max(20, 1.3 * n * (1 / Math.abs(waves.c_plus) + 1 / Math.abs(waves.c_minus))));
  }
  return Math.min(5000, Math.max(50, 4 * n));
}

function tracedVehicles(n) {
  const text = $('traced').value.trim();
  const list = text ? text.split(',').map(Number).filter(v => v >= 1 && v <= n) : [];
  return list.length ? list : [...new Set([1, Math.ceil(n / 2), n])];
}

let lastMapKey = null;
async function update() {
  writeUrl();
  const started = performance.now();
  const n = num('n');
  setStatus('computing', 'busy');
  $('progress').hidden = n < 2000;
  try {
    const waves = await ask('waves', 'waves', modelQuery()).catch(() => null);
    const t_end = horizon(waves);
    // At most ~240 samples and ~200 vehicles whatever N: a few hundred kB to parse and draw.
    const dt = Math.max(t_end / 240, 0.05);
    const stride = Math.max(1, Math.ceil((n + 1) / 200));
    const vehicles = [];
    for (let i = 0; i <= n; i += stride) vehicles.push(i);
    if (vehicles[vehicles.length - 1] !== n) vehicles.push(n);
    const traced = tracedVehicles(n);
    // The traced vehicles are sampled too (a few extra rows of the heat map at large N).
    for (const v of traced) if (!vehicles.includes(v)) vehicles.push(v);
    vehicles.sort((a, b) => a - b);
    const grid = n > 2000 ? 11 : 17;
    // The map depends on every option but the point itself: a move of rho_x or rho_v redraws it.
    const mapQuery = modelQuery({ 'rho-x-grid': `0:1:${grid}`, 'rho-v-grid': `0:1:${grid}` });
    mapQuery.delete('rho-x'); mapQuery.delete('rho-v');
    const mapKey = mapQuery.toString();
    const jobs = [
      ask('stability', 'stability', modelQuery({ 'no-path': 'true' })).then(drawVerdict),
      ask('simulate', 'simulate', modelQuery({ 't-end': t_end, dt, vehicles: vehicles.join(',') }))
        .then(s => drawResponse(s, waves, traced)),
      ask('bode', 'frequency', modelQuery({ output: 'gap', vehicles: traced.join(','), omega: '1e-3:10:120' })).then(drawBode),
      ask('growth', 'frequency', modelQuery({ 'n-list': growthSizes(n) })).then(drawGrowth),
      mapKey === lastMapKey && results.map ? Promise.resolve(results.map).then(drawMap)
        : ask('map', 'map', mapQuery).then(m => { lastMapKey = mapKey; drawMap(m); }),
    ];
    if (n <= 2000) jobs.push(ask('transient', 'transient', modelQuery({ amplitudes: 2 })).then(drawVerdict));
    else delete results.transient;
    // A panel whose request failed (an option its command refuses) says so; the others stand.
    const failed = [];
    await Promise.all(jobs.map(j => j.catch(e => {
      if (e.name === 'AbortError') throw e;
      failed.push(e.message);
    })));
    window.explorer.lastLatencyMs = performance.now() - started;
    window.explorer.updates++;
    if (failed.length) setStatus(failed[0], 'error');
    else setStatus(`updated in ${window.explorer.lastLatencyMs.toFixed(0)} ms`, 'idle');
    $('progress').hidden = true;
  } catch (e) {
    if (e.name === 'AbortError') return;
    setStatus(e.message, 'error');
    $('progress').hidden = true;
  }
}

function growthSizes(n) {
  const sizes = [];
  for (let m = Math.max(2, Math.round(n / 16)); m <= n; m *= 2) sizes.push(m);
  if (sizes[sizes.length - 1] !== n) sizes.push(n);
  return sizes.slice(-6).join(',');
}

const fmt = x => (x === null || x === undefined) ? 'n/a' : (typeof x === 'number' ? Number(x.toPrecision(5)).toString() : String(x));
const yesno = x => x === true ? 'yes' : x === false ? 'no' : 'n/a';

function drawVerdict() {
  const s = results.stability || {}, w = results.waves || {}, t = results.transient, b = results.bode;
  if (s.parameters) showModel(s.parameters);
  const rows = [
    ['stable (this N)', yesno(s.stable_this_n), 'stable_this_n'],
    ['stable (every N)', yesno(s.stable_every_n), 'stable_every_n'],
    ['basis', s.stable_basis, 'stable_basis'],
    ['margin', fmt(s.margin), 'margin'],
    ['critical friction', fmt(s.critical_friction), 'critical_friction'],
    ['string stable', yesno(b && b.local_string_stable ? b.local_string_stable.stable : undefined), 'string_stable'],
    ['c+ [veh/s]', fmt(w.c_plus), 'c_plus'],
    ['c- [veh/s]', fmt(w.c_minus), 'c_minus'],
  ];
  if (t && t.predicted) {
    rows.push(['T predicted / measured', `${fmt(t.predicted.half_period)} / ${fmt(t.measured.half_period)}`, 'half_period']);
    rows.push(['A1 predicted / measured', `${fmt(t.predicted.first_amplitude)} / ${fmt(t.measured.amplitudes && t.measured.amplitudes[0])}`, 'first_amplitude']);
    rows.push(['E estimate / measured', `${fmt(t.predicted.total_abs_error)} / ${fmt(t.measured.total_abs_error)}`, 'total_abs_error']);
  } else {
    rows.push(['T, A1, E', num('n') > 2000 ? 'not measured above N = 2000' : (t ? t.predicted_reason || 'n/a' : 'n/a'), 'transient']);
  }
  $('verdict-table').innerHTML = rows.map(([label, v, key]) =>
    `<tr><td>${label}</td><td data-key="${key}" class="${v === 'yes' ? 'yes' : v === 'no' ? 'no' : ''}">${v}</td></tr>`).join('');
}

function width(id) { return Math.max(300, $(id).parentElement.clientWidth - 16); }

function replot(id, opts, data) {
  if (plots[id]) plots[id].destroy();
  plots[id] = new uPlot(opts, data, $(id));
  return plots[id];
}

// Blue (negative) through white to red (positive), scaled by the largest |error|.
function diverging(v, max) {
  const r = Math.max(-1, Math.min(1, v / max));
  return r >= 0 ? [255, 255 * (1 - r), 255 * (1 - r)] : [255 * (1 + r), 255 * (1 + r), 255];
}

function drawResponse(sim, waves, traced) {
  const t = sim.t, veh = sim.vehicles, e = sim.values.e, cols = veh.length, rowsN = t.length;
  let max = 1e-12;
  for (const v of e) if (Math.abs(v) > max) max = Math.abs(v);
  const img = document.createElement('canvas');
  img.width = rowsN; img.height = cols;
  const ctx = img.getContext('2d'), pixels = ctx.createImageData(rowsN, cols);
  for (let r = 0; r < rowsN; r++) {
    for (let c = 0; c < cols; c++) {
      const [R, G, B] = diverging(e[r * cols + c], max);
      const p = 4 * ((cols - 1 - c) * rowsN + r);
      pixels.data[p] = R; pixels.data[p + 1] = G; pixels.data[p + 2] = B; pixels.data[p + 3] = 255;
    }
  }
  ctx.putImageData(pixels, 0, 0);
  const n = veh[veh.length - 1];
  // The wave fronts: down the platoon at c+, back from vehicle N at |c-| (one half period T).
  const front = t.map(() => null), back = t.map(() => null);
  if (waves && waves.c_plus && waves.c_minus) {
    const cp = Math.abs(waves.c_plus), cm = Math.abs(waves.c_minus), tn = n / cp;
    t.forEach((tt, i) => {
      if (tt <= tn) front[i] = cp * tt;
      else if (tt <= tn + n / cm) back[i] = n - cm * (tt - tn);
    });
  }
  const w = width('heatmap');
  replot('heatmap', {
    width: w, height: 260, title: `vehicle vs time, |error| up to ${fmt(max)} m`,
    scales: { x: { time: false, range: [t[0], t[rowsN - 1]] }, y: { range: [0, n] } },
    axes: [{ label: 't [s]' }, { label: 'vehicle' }],
    series: [{}, { label: 'front c+', stroke: '#000', width: 1.5 }, { label: 'back c-', stroke: '#555', width: 1.5, dash: [6, 4] }],
    hooks: { drawClear: [u => {
      u.ctx.imageSmoothingEnabled = false;
      u.ctx.drawImage(img, u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
    }] },
  }, [t, front, back]);
  const columns = traced.map(v => veh.indexOf(v));
  const series = [{}], data = [t];
  traced.forEach((v, k) => {
    if (columns[k] < 0) return;
    series.push({ label: `vehicle ${v}`, stroke: `hsl(${k * 110}, 70%, 40%)` });
    data.push(t.map((_, r) => e[r * cols + columns[k]]));
  });
  replot('traces', { width: w, height: 200, scales: { x: { time: false } },
    axes: [{ label: 't [s]' }, { label: 'z0 - zi [m]' }], series }, data);
}

function drawBode(b) {
  drawVerdict();
  if (!b.omega) return;
  const cols = b.vehicles.length, series = [{}], data = [b.omega];
  b.vehicles.forEach((v, k) => {
    series.push({ label: `gap ${v}`, stroke: `hsl(${k * 110}, 70%, 40%)` });
    data.push(b.omega.map((_, r) => b.mag_db[r * cols + k]));
  });
  replot('bode', { width: width('bode'), height: 230, title: 'Bode: leader to gap of vehicle i',
    // Far down the platoon |G| falls below 10^-300 at high frequency: the plot shows the top 200 dB.
    scales: { x: { time: false, distr: 3 }, y: { range: (u, lo, hi) => [Math.max(lo, hi - 200), hi + 5] } },
    axes: [{ label: 'omega [rad/s]' }, { label: '|G| [dB]' }],
    series }, data);
}

function drawGrowth(g) {
  const pts = g.points || [];
  replot('growth', { width: width('growth'), height: 200, title: 'H-infinity norm vs N (leader to position of N)',
    scales: { x: { time: false, distr: 3 }, y: { distr: 3 } }, axes: [{ label: 'N' }, { label: '||T||inf' }],
    series: [{}, { label: 'norm', stroke: '#a40', points: { show: true } }] },
    [pts.map(p => p.n), pts.map(p => p.hinf_norm)]);
  $('growth-class').textContent = g.growth ? `growth class: ${g.growth.class}` : '';
  $('growth-class').dataset.growth = g.growth ? g.growth.class : '';
}

function drawMap(m) {
  const nx = m.rho_x.length, ny = m.rho_v.length;
  const img = document.createElement('canvas');
  img.width = nx; img.height = ny;
  const ctx = img.getContext('2d');
  m.stable_this_n.forEach((row, j) => row.forEach((s, i) => {
    const every = m.stable_every_n[j][i];
    ctx.fillStyle = every === true ? '#3a3' : s === true ? '#aee0a0' : s === false ? '#e77' : '#bbb';
    ctx.fillRect(i, ny - 1 - j, 1, 1);
  }));
  const dx = 0.5 / (nx - 1), dy = 0.5 / (ny - 1);
  const u = replot('mapplot', {
    width: width('mapplot'), height: 300, legend: { show: false },
    scales: { x: { time: false, range: [-dx, 1 + dx] }, y: { range: [-dy, 1 + dy] } },
    axes: [{ label: 'rho_x' }, { label: 'rho_v' }],
    series: [{}, { stroke: '#000', fill: '#000', points: { show: true, size: 10 } }],
    hooks: { drawClear: [u => {
      u.ctx.imageSmoothingEnabled = false;
      u.ctx.drawImage(img, u.bbox.left, u.bbox.top, u.bbox.width, u.bbox.height);
    }] },
  }, [[num('rho-x')], [num('rho-v')]]);
  u.over.addEventListener('click', ev => {
    const x = Math.min(1, Math.max(0, u.posToVal(ev.offsetX, 'x')));
    const y = Math.min(1, Math.max(0, u.posToVal(ev.offsetY, 'y')));
    state['rho-x'] = x.toFixed(3); state['rho-v'] = y.toFixed(3);
    showState(); schedule();
  });
}

function download(name, text, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name; a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// The scenario as `platoon simulate scenario.toml` reads it: the registry's keys, snake_case.
function exportToml() {
  // As the URL: the preset and the options that differ from their defaults (a default given
  // explicitly, tau say, could contradict the preset's plant).
  const lines = ['# platoon explore: the current model (platoon simulate this.toml)'];
  lines.push(`preset = "${value('preset')}"`);
  for (const k of MODEL) {
    if (k === 'preset' || state[k] === undefined) continue;
    const v = state[k];
    if (v === undefined || v === '') continue;
    const key = k.replace(/-/g, '_');
    lines.push(isNaN(Number(v)) ? `${key} = "${v}"` : `${key} = ${v}`);
  }
  download('platoon-explore.toml', lines.join('\n') + '\n', 'application/toml');
}

function exportCsv() {
  const s = results.simulate;
  if (!s) return;
  const cols = s.vehicles.length;
  const out = ['t,' + s.vehicles.map(v => 'e_' + v).join(',')];
  s.t.forEach((t, r) => out.push(t + ',' + s.values.e.slice(r * cols, (r + 1) * cols).join(',')));
  download('platoon-explore.csv', out.join('\n') + '\n', 'text/csv');
}

function exportPng(panel) {
  const canvases = $(panel).querySelectorAll('canvas');
  if (!canvases.length) { return; }
  const w = Math.max(...[...canvases].map(c => c.width));
  const h = [...canvases].reduce((s, c) => s + c.height, 0);
  const out = document.createElement('canvas');
  out.width = w; out.height = h;
  const ctx = out.getContext('2d');
  ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, w, h);
  let y = 0;
  for (const c of canvases) { ctx.drawImage(c, 0, y); y += c.height; }
  const a = document.createElement('a');
  a.href = out.toDataURL('image/png'); a.download = `platoon-${panel}.png`; a.click();
}

async function start() {
  const options = await (await fetch('/api/options')).json();
  for (const o of options.stability) defaults[hyphen(o.name)] = o.default;
  defaults.preset = defaults.preset || 'paper';
  buildControls();
  readUrl();
  showState();
  update();
}

start();
