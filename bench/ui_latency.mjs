// Operator page latencies (docs/operator-ui.md, "Speed"), in Debian's Chromium through the
// browser tests' harness:
//  - loop → screen: from a step's activation in the control loop (the wall time the records
//    store keeps for its event) to the page marking it active (a MutationObserver on the
//    drawing, same machine clock), over whole A → B changes in automatic mode, for every
//    activation of a step drawn on the level shown;
//  - page load to live: from navigation start to the page showing "live" with the chart drawn,
//    logged in (a session cookie), over several reloads.
// Prints each sample set's median, p99 and max as JSON.
//
//   GRADEFLOW=build-release/cli/gradeflow GRADEFLOW_SOURCE=$PWD CHROMIUM=/usr/bin/chromium \
//     node bench/ui_latency.mjs [CHANGES=3] [RELOADS=15]
import path from 'node:path';
import fs from 'node:fs';
import { freePort, makeStore, startServer, stopServer, apiGet, loginOnPage, launchChromium, until, startOnPage, sleep } from '../tests/browser/harness.mjs';

const src = process.env.GRADEFLOW_SOURCE;
const GRADEFLOW = process.env.GRADEFLOW;
const changes = Number(process.argv[2] || 3);
const reloads = Number(process.argv[3] || 15);
const q = (xs, p) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length ? s[Math.min(s.length - 1, Math.floor(p * (s.length - 1) + 0.5))] : null;
};
const summary = (xs) => ({ n: xs.length, median_ms: q(xs, 0.5), p99_ms: q(xs, 0.99), max_ms: xs.length ? Math.max(...xs) : null });

const library = path.join(src, 'library', 'quadtank');
const store = makeStore(GRADEFLOW, { otto: 'operator' }, library);
const port = await freePort();
// Speed 1: the plant in real time, as in a control room.
const server = await startServer(GRADEFLOW, src, port, library, { store: store.db, speed: 1, extra: ['--grade', 'A'] });
const browser = await launchChromium(src);
const api = (p) => apiGet(port, store.key, p);
const out = {};
try {
  const page = await browser.newPage({ viewport: { width: 1600, height: 1000 } });
  await loginOnPage(page, port, 'otto');
  // Every change of a step's "active" class, with the wall clock (ms) it was seen at.
  await page.evaluate(() => {
    window.seen = [];
    new MutationObserver((list) => {
      const now = performance.timeOrigin + performance.now();
      for (const m of list) {
        const g = m.target;
        if (m.type === 'attributes' && g.classList && g.classList.contains('step') && g.classList.contains('active') &&
            !(m.oldValue || '').split(' ').includes('active')) window.seen.push({ id: g.dataset.id, at: now });
      }
    }).observe(document.getElementById('chart-area'), { subtree: true, attributes: true, attributeFilter: ['class'], attributeOldValue: true });
  });
  const loop = [];
  const pairs = [['A-B', 'B-A']];
  for (let k = 0; k < changes; k++) {
    const chart = pairs[0][k % 2];
    await page.waitForSelector(`[data-testid="start-${chart}"]:not([disabled])`, { timeout: 60000 });
    await page.evaluate(() => { window.seen = []; });
    await startOnPage(page, chart);
    await page.waitForFunction(() => document.getElementById('run-state').textContent === 'running', null, { timeout: 20000 });
    await page.waitForFunction(() => document.getElementById('run-state').textContent === 'complete', null, { timeout: 300000 });
    await sleep(500);
    const runs = (await api('/runs')).runs;
    const run = runs.at(-1);
    const ev = (await api(`/records/runs/${run.id}/events?limit=10000`)).events || [];
    const seen = await page.evaluate(() => window.seen);
    for (const e of ev) {
      if (e.type !== 'activation' || typeof e.wall !== 'number') continue;
      const wall = e.wall * 1000;
      const hit = seen.find((s) => s.id === e.step && s.at >= wall - 5);
      if (hit) loop.push(hit.at - wall);
    }
    // Settle at the new grade before the next change.
    await sleep(2000);
  }
  out.loop_to_screen = summary(loop);

  // Page load to live, logged in.
  const load = [];
  for (let k = 0; k < reloads; k++) {
    await page.reload();
    await page.waitForFunction(() => document.getElementById('connection').textContent === 'live' &&
      document.querySelector('#chart-area svg, #chart-area .empty'), null, { timeout: 20000 });
    load.push(await page.evaluate(() => performance.now()));
  }
  out.page_load_to_live = summary(load);
  out.plant_speed = 1;
  out.changes = changes;
} finally {
  await browser.close();
  await stopServer(server);
  fs.rmSync(store.dir, { recursive: true, force: true });
}
console.log(JSON.stringify(out, null, 1));
