// The explorer's page in headless chromium (puppeteer-core, web/package.json): loads the page,
// moves a slider, clicks the stability map, checks the verdict panel against
// `platoon stability --json` and `platoon waves --json` for the same options, round-trips the
// URL, keeps screenshots under --out and records the slider-to-update latency at N = 250
// (printed and written to <out>/latency.json; a measurement, not a pass/fail criterion).
// Exit 77 (CTest's skip) where chromium or puppeteer-core is missing.
'use strict';
const { spawn, execFileSync } = require('child_process');
const fs = require('fs');
const path = require('path');

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].slice(2)] = process.argv[i + 1];
let puppeteer;
try { puppeteer = require('puppeteer-core'); } catch (e) {
  console.log('skipped: puppeteer-core not installed (scripts/install-deps.sh runs npm ci in web/)');
  process.exit(77);
}
if (!fs.existsSync(args.chromium)) { console.log(`skipped: no ${args.chromium}`); process.exit(77); }
fs.mkdirSync(args.out, { recursive: true });

let failures = 0;
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
}
const close = (a, b, rtol) => Math.abs(a - b) <= rtol * Math.max(Math.abs(a), Math.abs(b), 1e-12);

function cli(command, options) {
  const argv = [command, '--json'];
  for (const [k, v] of Object.entries(options)) argv.push('--' + k, String(v));
  if (command === 'stability') argv.push('--no-path');
  return JSON.parse(execFileSync(args.platoon, argv, { encoding: 'utf8' }));
}

function startServer() {
  const server = spawn(args.platoon, ['explore', '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let text = '';
    server.stdout.on('data', d => {
      text += d;
      const m = text.match(/serving (http:\/\/\S+)/);
      if (m) resolve({ server, url: m[1] });
    });
    server.on('exit', code => reject(new Error(`platoon explore exited with ${code}`)));
  });
}

async function updated(page, before) {
  await page.waitForFunction(n => window.explorer.updates > n, { timeout: 60000 }, before);
}

async function verdict(page) {
  return page.evaluate(() => {
    const out = {};
    for (const td of document.querySelectorAll('#verdict-table td[data-key]')) out[td.dataset.key] = td.textContent;
    return out;
  });
}

// The verdict panel against the CLI for the page's options.
function compare(v, options, label) {
  const s = cli('stability', options), w = cli('waves', options);
  const yn = x => x === true ? 'yes' : x === false ? 'no' : 'n/a';
  check(v.stable_this_n === yn(s.stable_this_n), `${label}: stable (this N) ${v.stable_this_n} = CLI ${yn(s.stable_this_n)}`);
  check(v.stable_every_n === yn(s.stable_every_n), `${label}: stable (every N) ${v.stable_every_n} = CLI ${yn(s.stable_every_n)}`);
  if (s.margin !== null) check(close(Number(v.margin), s.margin, 1e-4), `${label}: margin ${v.margin} = CLI ${s.margin}`);
  check(close(Number(v.c_plus), w.c_plus, 1e-4), `${label}: c+ ${v.c_plus} = CLI ${w.c_plus}`);
  check(close(Number(v.c_minus), w.c_minus, 1e-4), `${label}: c- ${v.c_minus} = CLI ${w.c_minus}`);
}

async function screenshots(page, prefix) {
  await page.screenshot({ path: path.join(args.out, `${prefix}-page.png`), fullPage: true });
  for (const panel of ['verdict', 'response', 'frequency', 'map']) {
    const el = await page.$('#' + panel);
    await el.screenshot({ path: path.join(args.out, `${prefix}-${panel}.png`) });
  }
}

async function main() {
  const { server, url } = await startServer();
  const browser = await puppeteer.launch({
    executablePath: args.chromium, headless: 'new',
    args: ['--no-sandbox', '--headless=new', '--disable-gpu', '--no-proxy-server'],
  });
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1500, height: 1000 });
    const errors = [];
    page.on('pageerror', e => errors.push(e.message));
    page.on('console', m => { if (m.type() === 'error') errors.push(m.text()); });

    await page.goto(url + '?n=100&rho-v=0.45');
    await updated(page, 0);
    compare(await verdict(page), { n: 100, 'rho-v': 0.45 }, 'loaded');
    await screenshots(page, 'n100');

    // A slider moved by the keyboard, as a user would: rho_v one step (0.01) down.
    let before = await page.evaluate(() => window.explorer.updates);
    await page.focus('#s-rho-v');
    await page.keyboard.press('ArrowLeft');
    await updated(page, before);
    check(page.url().includes('rho-v=0.44'), `slider: URL ${page.url()} holds rho-v=0.44`);
    compare(await verdict(page), { n: 100, 'rho-v': 0.44 }, 'slider');

    // A click on the map at (rho_x, rho_v) = (0.4, 0.4): off rho_x = 1/2, not stable for every N.
    before = await page.evaluate(() => window.explorer.updates);
    const point = await page.evaluate(() => {
      const u = window.explorer.plots.mapplot, r = u.over.getBoundingClientRect();
      return { x: r.left + u.valToPos(0.4, 'x'), y: r.top + u.valToPos(0.4, 'y') };
    });
    await page.mouse.click(point.x, point.y);
    await updated(page, before);
    const q = new URL(page.url()).searchParams;
    const rx = Number(q.get('rho-x')), rv = Number(q.get('rho-v'));
    check(Math.abs(rx - 0.4) < 0.01 && Math.abs(rv - 0.4) < 0.01, `map click: rho-x ${rx}, rho-v ${rv} near 0.4`);
    const clicked = await verdict(page);
    compare(clicked, { n: 100, 'rho-x': q.get('rho-x'), 'rho-v': q.get('rho-v') }, 'map click');
    check(clicked.stable_every_n === 'no', `map click: not stable for every N off rho_x = 1/2`);
    await screenshots(page, 'clicked');

    // The URL alone restores the view.
    const shared = page.url();
    const other = await browser.newPage();
    await other.setViewport({ width: 1500, height: 1000 });
    await other.goto(shared);
    await updated(other, 0);
    const restored = await verdict(other);
    check(JSON.stringify(restored) === JSON.stringify(clicked), 'URL round trip: the same verdict');
    check(other.url() === shared, `URL round trip: ${other.url()} = ${shared}`);
    const slider = await other.$eval('#s-rho-x', el => el.value);
    check(Math.abs(Number(slider) - rx) < 0.011, `URL round trip: the rho-x slider at ${slider}`);
    await other.close();
    await page.bringToFront();

    // Slider-to-update latency at N = 250: key press until every panel is redrawn.
    await page.goto(url + '?n=250');
    await updated(page, 0);
    const latencies = [], inPage = [];
    for (let i = 0; i < 6; i++) {
      before = await page.evaluate(() => window.explorer.updates);
      await page.focus(i % 2 ? '#s-gx' : '#s-rho-v');
      const t0 = Date.now();
      await page.keyboard.press(i < 3 ? 'ArrowRight' : 'ArrowLeft');
      await updated(page, before);
      latencies.push(Date.now() - t0);
      inPage.push(Math.round(await page.evaluate(() => window.explorer.lastLatencyMs)));
    }
    latencies.sort((a, b) => a - b);
    const median = latencies[Math.floor(latencies.length / 2)];
    console.log(`latency at N = 250 (ms), key press to every panel redrawn: ${latencies.join(', ')}; ` +
      `median ${median} (the page's own count from the request to the redraw: ${inPage.join(', ')})`);
    fs.writeFileSync(path.join(args.out, 'latency.json'),
      JSON.stringify({ n: 250, latencies, median, in_page: inPage }) + '\n');
    await screenshots(page, 'n250');

    // N = 10^4: coarse sampling, and the page finishes.
    const t0 = Date.now();
    await page.goto(url + '?n=10000');
    await updated(page, 0);
    console.log(`N = 10000: every panel in ${Date.now() - t0} ms`);
    const large = await verdict(page);
    check(large.c_plus !== undefined && large.c_plus !== 'n/a', 'N = 10000: verdict shown');
    await screenshots(page, 'n10000');
    check(errors.length === 0, `no page errors (${errors.join('; ')})`);
  } finally {
    await browser.close();
    server.kill('SIGINT');
  }
  const code = await new Promise(resolve => server.on('exit', (c, s) => resolve(c === null ? s : c)));
  check(code === 0, `platoon explore stopped by SIGINT with exit ${code}`);
  console.log(failures ? `${failures} failures` : 'all passed');
  process.exit(failures ? 1 : 0);
}

main().catch(e => { console.error(e); process.exit(1); });
