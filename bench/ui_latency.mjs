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
  // Every change of a drawn step's "active" class, with the wall clock (ms) it was seen at; not
  // those of a drawing just drawn (a level switch marks its active steps: no activation).
  await page.evaluate(() => {
    window.seen = [];
    new MutationObserver((list) => {
      const now = performance.timeOrigin + performance.now();
      const drawn = new Set();
      for (const m of list) if (m.type === 'childList') for (const n of m.addedNodes) drawn.add(n);
      for (const m of list) {
        const g = m.target;
        if (m.type !== 'attributes' || !g.classList || !g.classList.contains('step') || !g.classList.contains('active')) continue;
        if ((m.oldValue || '').split(' ').includes('active') || drawn.has(g.ownerSVGElement)) continue;
        window.seen.push({ id: g.dataset.id, at: now });
      }
    }).observe(document.getElementById('chart-area'), { subtree: true, childList: true, attributes: true, attributeFilter: ['class'], attributeOldValue: true });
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
    // Each activation with the first sighting of its step after it and before the step's next
    // activation, each sighting used once; an activation not seen (its step on another level,
    // or active for less than a publication) has none.
    const seen = await page.evaluate(() => window.seen);
    const acts = ev.filter((e) => e.type === 'activation' && typeof e.wall === 'number');
    const used = new Set();
    acts.forEach((e, i) => {
      const wall = e.wall * 1000;
      const next = acts.slice(i + 1).find((o) => o.step === e.step);
      const until = next ? next.wall * 1000 : Infinity;
      const k = seen.findIndex((s, j) => !used.has(j) && s.id === e.step && s.at >= wall - 5 && s.at < until);
      if (k >= 0) {
        used.add(k);
        loop.push(seen[k].at - wall);
      }
    });
    // Settle at the new grade before the next change.
    await sleep(2000);
  }
  out.loop_to_screen = summary(loop);

  // Page load to live, logged in.
  const load = [];
  for (let k = 0; k < reloads; k++) {
    await page.reload();
    // The time is taken in the page, at the first animation frame the condition holds.
    const at = await page.waitForFunction(() => (document.getElementById('connection').textContent === 'live' &&
      document.querySelector('#chart-area svg, #chart-area .empty') ? performance.now() : false), null, { timeout: 20000, polling: 'raf' });
    load.push(await at.jsonValue());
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
