// The browser view in headless Chromium (Debian's /usr/bin/chromium driven by playwright-core).
//   node view_test.mjs [--artefacts DIR] URL
//   node view_test.mjs [--artefacts DIR] -- COMMAND [ARGS...]
// COMMAND is started and must print the view's URL as its first stdout line (a bare URL, or
// `tofnav serve`'s JSON line {"http": "http://127.0.0.1:PORT/", ...}); it is stopped at the end.
// The test reads the server's own event stream (what was published, in order) next to the page's
// DOM (what was shown, in order) and asserts:
//   1. the page loads (title, #ri present);
//   2. the angles update: two different radiographic inclinations shown as current;
//   3. a lost instrument shows LOST in the first DOM state at or after the first published lost
//      state, i.e. before any later state is shown (within one frame, not a wall-clock limit);
//   4. a source that stops publishing turns the view STALE (numbers greyed), then LOST, with the
//      frame index unchanged (the page's watchdog, not a new state).
// Screenshots go to DIR: view.png (current), view-stale.png (a server-sent stale state) and
// view-stopped.png (the stopped source, lost); each takes up to 1.5 s on a loaded machine.
// Exit 0 pass, 1 fail, 77 skipped (no Chromium or no playwright-core: run scripts/bootstrap).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import readline from 'node:readline';

const CHROMIUM = '/usr/bin/chromium';
const SKIP = 77;
let OVERALL_MS = 45000;
let PATIENCE_MS = 15000;  // the longest wait for one expected state

function usage() {
  console.error('usage: node view_test.mjs [--artefacts DIR] [--patience-ms MS] [--overall-ms MS] ' +
    '(URL | -- COMMAND [ARGS...])');
  process.exit(2);
}

function parseArgs(argv) {
  const options = { artefacts: process.cwd(), url: null, command: null };
  for (let i = 0; i < argv.length; ++i) {
    if (argv[i] === '--artefacts' && i + 1 < argv.length) options.artefacts = argv[++i];
    else if (argv[i] === '--patience-ms' && i + 1 < argv.length) PATIENCE_MS = Number(argv[++i]);
    else if (argv[i] === '--overall-ms' && i + 1 < argv.length) OVERALL_MS = Number(argv[++i]);
    else if (argv[i] === '--') { options.command = argv.slice(i + 1); break; }
    else if (!options.url && /^https?:/.test(argv[i])) options.url = argv[i];
    else usage();
  }
  if (!options.url && !(options.command && options.command.length)) usage();
  return options;
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function until(what, condition, timeoutMs) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const value = await condition();
    if (value) return value;
    if (Date.now() > end) throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}`);
    await sleep(20);
  }
}

// Starts the command; resolves to its URL (the first stdout line).
function startTarget(command) {
  const child = spawn(command[0], command.slice(1), { stdio: ['pipe', 'pipe', 'inherit'] });
  const url = new Promise((resolve, reject) => {
    const lines = readline.createInterface({ input: child.stdout });
    lines.once('line', (line) => {
      const text = line.trim();
      try {
        resolve(text.startsWith('{') ? JSON.parse(text).http : text);
      } catch (e) {
        reject(new Error(`cannot read a URL from the first line: ${text}`));
      }
    });
    child.once('error', reject);
    child.once('exit', (code) => reject(new Error(`${command[0]} exited (${code}) before a URL`)));
  });
  return { child, url };
}

// Reads the server's event stream: every published state this client got, in order.
function watchEvents(url) {
  const seen = [];
  const abort = new AbortController();
  const done = (async () => {
    const response = await fetch(new URL('api/events', url), { signal: abort.signal });
    const decoder = new TextDecoder();
    let buffer = '';
    for await (const chunk of response.body) {
      buffer += decoder.decode(chunk, { stream: true });
      let end;
      while ((end = buffer.indexOf('\n\n')) >= 0) {
        const block = buffer.slice(0, end);
        buffer = buffer.slice(end + 2);
        for (const line of block.split('\n')) {
          if (line.startsWith('data: ')) seen.push({ at: Date.now(), state: JSON.parse(line.slice(6)) });
        }
      }
    }
  })().catch((e) => { if (e.name !== 'AbortError') console.error(`event stream: ${e.message}`); });
  return { seen, stop: () => { abort.abort(); return done; } };
}

// Runs in the page before its own script: logs every distinct shown state of the watched ids.
function installDomLog() {
  window.__viewLog = [];
  const snapshot = () => {
    const get = (id) => document.getElementById(id);
    if (!get('ri')) return;
    const entry = {
      t: performance.now(),
      index: get('frame-index').textContent,
      ri: get('ri').textContent,
      riValidity: get('ri').dataset.validity || '',
      validity: get('validity').textContent,
    };
    const last = window.__viewLog[window.__viewLog.length - 1];
    const same = last && ['index', 'ri', 'riValidity', 'validity'].every((k) => last[k] === entry[k]);
    if (!same) window.__viewLog.push(entry);
  };
  document.addEventListener('DOMContentLoaded', () => {
    snapshot();
    new MutationObserver(snapshot).observe(document.body,
      { subtree: true, childList: true, characterData: true, attributes: true });
  });
}

// Published lost after having been current (a state before navigation may be lost with no
// reading at all; it is not an instrument that was lost).
function firstLost(seen) {
  const current = seen.findIndex((e) => e.state.validity === 'current');
  return current < 0 ? null : seen.slice(current).find((e) => e.state.validity === 'lost');
}
const numeric = (text) => /^-?\d+(\.\d+)?$/.test(text);

async function run(options, url, context) {
  const page = context.pages()[0] || (await context.newPage());
  await page.setViewportSize({ width: 1600, height: 1000 });
  await page.addInitScript(installDomLog);
  const log = () => page.evaluate(() => window.__viewLog);
  const shot = async (name) => {
    const file = path.join(options.artefacts, name);
    await page.screenshot({ path: file });
    console.log(`screenshot: ${file}`);
  };
  const events = watchEvents(url);
  try {
    // 1. The page loads.
    const response = await page.goto(url);
    if (!response || !response.ok()) throw new Error(`GET ${url}: ${response && response.status()}`);
    if (!(await page.title()).includes('tofnav')) throw new Error('page title lacks tofnav');
    await page.waitForSelector('#ri');
    console.log('ok 1: the page loads');

    // 2. The angles update.
    const values = await until('two different current RI values', async () => {
      const shown = new Set((await log()).filter((e) => e.riValidity === 'current' && numeric(e.ri))
        .map((e) => e.ri));
      return shown.size >= 2 ? [...shown] : null;
    }, PATIENCE_MS);
    console.log(`ok 2: the angles update (RI shown: ${values.slice(0, 5).join(', ')} ...)`);
    await page.waitForFunction(() =>
      document.getElementById('image-caption').textContent.startsWith('image frame'));
    await shot('view.png');

    // (A server-sent stale state, for its screenshot: greyed numbers labelled STALE.)
    const staleState = await until('a published stale state', () =>
      events.seen.find((e) => e.state.validity === 'stale'), PATIENCE_MS);
    await page.waitForFunction((index) =>
      Number(document.getElementById('frame-index').textContent) >= index &&
      document.getElementById('validity').textContent === 'STALE', staleState.state.index);
    await shot('view-stale.png');

    // 3. Lost within one frame: the first shown state at or after the first lost one says LOST.
    const lost = await until('a published lost state', () => firstLost(events.seen), PATIENCE_MS);
    const lostIndex = lost.state.index;
    const first = await until(`the page at frame ${lostIndex}`, async () =>
      (await log()).find((e) => numeric(e.index) && Number(e.index) >= lostIndex), 5000);
    if (first.ri !== 'LOST' || first.validity !== 'LOST') {
      throw new Error(`frame ${lostIndex} was published lost; the page showed frame ${first.index} ` +
        `with RI "${first.ri}" and validity "${first.validity}"`);
    }
    console.log(`ok 3: published lost at frame ${lostIndex}; the first shown frame at or after ` +
      `it (${first.index}) shows LOST`);

    // 4. A source that stops, after the instrument was found again: either nothing more is
    // published (the harness: the page's own watchdog must act, the frame index stays) or the
    // server's watchdog publishes stale, then lost states (tofnav serve). Either way the page
    // shows the last current reading, then STALE with the number kept (greyed), then LOST.
    const recovered = await until('a current state after the lost ones', () =>
      events.seen.find((e) => e.state.index > lostIndex && e.state.validity === 'current'), PATIENCE_MS);
    const after = async () => (await log()).filter((e) => numeric(e.index) &&
      Number(e.index) >= recovered.state.index);
    const pattern = (entries) => {
      const stale = entries.findIndex((e, k) => k > 0 && e.validity === 'STALE');
      const gone = entries.findIndex((e, k) => k > stale && stale >= 0 && e.validity === 'LOST');
      const current = entries.slice(0, Math.max(stale, 0)).map((e) => e.riValidity === 'current')
        .lastIndexOf(true);
      return stale >= 0 && gone >= 0 && current >= 0 ? { current, stale, gone } : null;
    };
    const found = await until('STALE then LOST after the last current frame', async () =>
      pattern(await after()), PATIENCE_MS);
    await shot('view-stopped.png');
    const tail = await after();
    const [current, stale, gone] = [tail[found.current], tail[found.stale], tail[found.gone]];
    if (!numeric(stale.ri) || stale.riValidity !== 'stale' || gone.ri !== 'LOST') {
      throw new Error(`stale must keep the greyed number and lost replace it: ` +
        `${JSON.stringify([current, stale, gone])}`);
    }
    const by = stale.index === current.index && gone.index === current.index
      ? "the page's watchdog" : 'published states';
    console.log(`ok 4: a stopped source (last current frame ${current.index}) turned STALE ` +
      `after ${Math.round(stale.t - current.t)} ms, LOST after ${Math.round(gone.t - current.t)} ` +
      `ms (page clock; by ${by}; the watchdog's thresholds 150 / 500 ms)`);
    console.log(`figures: ${events.seen.length} states on the test's stream, ` +
      `${(await log()).length} distinct DOM states`);
  } finally {
    await events.stop();
  }
}

async function main() {
  const options = parseArgs(process.argv.slice(2));
  if (!fs.existsSync(CHROMIUM)) {
    console.log(`skipped: ${CHROMIUM} missing (Debian package chromium; run scripts/bootstrap)`);
    process.exit(SKIP);
  }
  let chromium;
  try {
    ({ chromium } = await import('playwright-core'));
  } catch (e) {
    console.log('skipped: playwright-core missing in tests/browser/node_modules (run scripts/bootstrap)');
    process.exit(SKIP);
  }
  fs.mkdirSync(options.artefacts, { recursive: true });
  const target = options.command ? startTarget(options.command) : null;
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'tofnav-view-'));
  let context = null;
  const overall = setTimeout(() => { console.error(`FAIL: over ${OVERALL_MS} ms`); process.exit(1); },
    OVERALL_MS);
  let failed = false;
  try {
    const url = target ? await target.url : options.url;
    console.log(`view: ${url}`);
    context = await chromium.launchPersistentContext(profile, {
      executablePath: CHROMIUM,
      headless: true,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
        '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    });
    await run(options, url, context);
  } catch (e) {
    failed = true;
    console.error(`FAIL: ${e.message}`);
  } finally {
    clearTimeout(overall);
    if (context) await context.close().catch(() => {});
    if (target) target.child.kill('SIGTERM');
    fs.rmSync(profile, { recursive: true, force: true });
  }
  process.exit(failed ? 1 : 0);
}

main();
