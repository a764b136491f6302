// Browser test of the operator interface against a real `gradeflow serve` (quadruple tank,
// a library holding the A-to-B chart of examples/), driven by playwright-core in Debian's
// Chromium, headless. One scenario, in the order an operator works:
//   start A→B semi-automatic → the first pending request → acknowledge → the next step active
//   and the trend moving → manual mode, fire a transition → hold and resume → the server
//   restarts and the page recovers by itself. The DCS faceplates: an SP owned by the running
//   chart is refused (take over asks first); with no chart, LC1 to manual, OUT written and u2
//   follows, back to auto and a new SP applied; an FF out of range refused, then one written.
// The server runs with a records store (access control on): the operator logs in first; the
// restart is onto another store, where the old session is unknown, so the page asks to log in
// again. Screenshots of every stage go to $ARTIFACTS. Run by tests/browser/run.sh (ctest
// browser_operator_ui).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { sleep, freePort, makeStore, startServer as start, stopServer, apiGet, loginOnPage, startOnPage } from './harness.mjs';

const src = process.env.GRADEFLOW_SOURCE;
const require = createRequire(path.join(src, 'web', 'package.json'));
const { chromium } = require('playwright-core');

const GRADEFLOW = process.env.GRADEFLOW;
const ARTIFACTS = process.env.ARTIFACTS || fs.mkdtempSync(path.join(os.tmpdir(), 'gf-shots-'));
const SPEED = 4;

/// Starts `gradeflow serve` on a store.
const startServer = (port, library, store) => start(GRADEFLOW, src, port, library, { store, speed: SPEED });

test('operator drives a grade change in the browser', { timeout: 150000 }, async (t) => {
  assert.ok(GRADEFLOW && fs.existsSync(GRADEFLOW), `gradeflow binary: ${GRADEFLOW}`);
  const library = fs.mkdtempSync(path.join(os.tmpdir(), 'gf-library-'));
  fs.copyFileSync(path.join(src, 'examples', 'quadtank-a-to-b.xml'), path.join(library, 'A-B.xml'));
  const users = { otto: 'operator', vera: 'viewer' };
  const store = makeStore(GRADEFLOW, users, library);
  const store2 = makeStore(GRADEFLOW, users, library);  // the restarted server's
  let key = store.key;
  const port = await freePort();
  let server = await startServer(port, library, store.db);
  let browser = null;
  t.after(async () => {
    if (browser) await browser.close().catch(() => {});
    await stopServer(server).catch(() => {});
    fs.rmSync(library, { recursive: true, force: true });
    for (const d of [store.dir, store2.dir]) fs.rmSync(d, { recursive: true, force: true });
  });
  assert.equal((await fetch(`http://127.0.0.1:${port}/api/v1/plant`)).status, 401, 'no credentials: 401');
  const drawing = await fetch(`http://127.0.0.1:${port}/api/v1/library/A-B/drawing`, { headers: { Authorization: `Bearer ${key}` } });
  assert.equal(drawing.status, 200,
    `the server must serve the chart's drawing data (GET /api/v1/library/A-B/drawing): ${await drawing.clone().text()}`);
  assert.equal((await drawing.json()).format, 'gradeflow-drawing-1');
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu'],
  });
  const errors = [];
  const page = await browser.newPage({ viewport: { width: 1600, height: 1200 } });
  page.on('pageerror', (e) => errors.push(e.stack || e.message));
  let shot = 0;
  const snap = async (name) => {
    const file = path.join(ARTIFACTS, `${String(++shot).padStart(2, '0')}-${name}.png`);
    await page.screenshot({ path: file, fullPage: true });
    return file;
  };
  const T = 20000;
  const byId = (id) => page.getByTestId(id);
  const stepActive = (id) =>
    page.waitForSelector(`svg.grafcet [data-testid="step-${id}"].active`, { timeout: T });

  await page.goto(`http://127.0.0.1:${port}/`);
  await loginOnPage(page, port, 'otto');
  assert.equal(await byId('user').textContent(), 'otto (operator)');
  await page.waitForSelector('[data-testid="start-A-B"]:not([disabled])', { timeout: T });
  assert.match(await byId('grade').textContent(), /at grade A/);
  assert.match(await byId('faceplates').textContent(), /LC1/);
  await snap('grade-A');

  // Start A→B in semi-automatic mode.
  // The start is confirmed first: the dialog names the chart, the mode, the planned duration
  // and what the first steps do, in plain units.
  const said = await startOnPage(page, 'A-B', { mode: 'semi' });
  assert.match(said, /Start A → B\?/, said);
  assert.match(said, /Mode: semi-automatic\. Planned duration: not given\./, said); // a chart without a horizon
  assert.match(said, /First it will:/, said);
  assert.match(said, /\b(LC1|LC2)\.(ff|sp)\b[^;]* \d+(\.\d+)? (V|cm)\b/, said);
  assert.doesNotMatch(said, /\d\.\d{4,}/, `no unrounded numbers: ${said}`);
  await page.waitForFunction(() => document.getElementById('run-state').textContent === 'running', null, { timeout: T });
  assert.equal(await byId('run-mode').textContent(), 'semi-automatic');
  await stepActive('Grade_A');

  // The first pending request: start_change, once Grade_A has been active 10 s.
  const request = byId('request-start_change');
  await request.waitFor({ timeout: T });
  assert.match(await request.textContent(), /start_change/);
  await page.waitForSelector('svg.grafcet [data-testid="transition-start_change"].pending', { timeout: T });
  const waiting = await byId('waiting').textContent();
  assert.match(waiting, /waiting for acknowledgement/);
  assert.match(waiting, /Grade_A active ≥ 10 s/);
  // The part's truth is the engine's (the run's `waiting_on`), not the page's guess.
  const part = page.locator('[data-testid="waiting"] li[data-transition="start_change"] .part').first();
  assert.equal(await part.getAttribute('data-by'), 'engine');
  assert.equal(await part.getAttribute('data-truth'), 'true');
  await snap('first-request');

  // Acknowledge it: Change becomes active (the view follows into the macro step).
  await byId('ack-start_change').click();
  await page.waitForSelector('svg.grafcet[data-level="Change"]', { timeout: T });
  await stepActive('Change_enter');
  assert.match(await byId('crumbs').textContent(), /Change/);
  // Inside, the split waits for its own acknowledgement; acknowledge it and the tables run.
  await byId('request-split').waitFor({ timeout: T });
  const x1Before = await page.evaluate(() => window.gradeflow.live.value('x1'));
  const pointsBefore = Number(await page.locator('.trend-latest').first().getAttribute('data-points'));
  await byId('ack-split').click();
  for (const s of ['FF_u1', 'FF_u2', 'SP_x1', 'SP_x2']) await stepActive(s);
  // The trend moves: new samples, and the level leaves grade A.
  await page.waitForFunction((x0) => Math.abs(window.gradeflow.live.value('x1') - x0) > 0.01, x1Before, { timeout: T });
  await page.waitForFunction((n0) => Number(document.querySelector('.trend-latest').dataset.points) > n0 + 10, pointsBefore, { timeout: T });
  const timer = await page.locator('[data-testid="step-SP_x1"] .timer').textContent();
  assert.match(timer, /active \d/);
  await snap('tables-running');

  // The chart owns LC1's setpoint: the operator's SP write is refused with the server's words
  // next to the faceplate, and taking over asks first; cancelling leaves the chart in charge.
  const spOwner = await apiGet(port, key, '/tags/LC1.sp');
  assert.match(spOwner.owner, /^chart:/, 'a running chart holds LC1.sp');
  const runId = spOwner.owner.slice('chart:'.length);
  assert.match(await byId('faceplate-LC1').textContent(), new RegExp(`SP( and FF)? set by grade change ${runId} \\(`));
  await byId('fp-sp-input-LC1').fill('7.3');
  await byId('fp-sp-set-LC1').click();
  const fpMsg = byId('fp-msg-LC1');
  await fpMsg.waitFor({ state: 'visible', timeout: T });
  const refusal = await fpMsg.textContent();
  // In the operator's words: who sets it (not the claimant's name or the REST field).
  assert.match(refusal, new RegExp(`^LC1 SP not changed: grade change ${runId} \\(.+\\) sets LC1\\.sp\\. Take it over`), refusal);
  assert.doesNotMatch(refusal, /chart:|"takeover"/, refusal);
  await snap('sp-refused');
  await byId('fp-takeover-LC1').click();
  await byId('dialog').waitFor({ state: 'visible', timeout: T });
  assert.match(await byId('dialog').textContent(), /Take over LC1 SP/);
  await page.locator('#dialog-cancel').click();
  await sleep(300);
  const spAfter = await apiGet(port, key, '/tags/LC1.sp');
  assert.equal(spAfter.owner, spOwner.owner, 'the chart still holds LC1.sp');
  assert.equal(spAfter.writer, spOwner.owner, 'nobody else wrote LC1.sp');
  assert.notEqual(spAfter.value, 7.3);

  // Manual mode: the manual panel offers the enabled transition; fire it.
  await byId('mode-chart').selectOption('manual');
  await page.waitForFunction(() => document.getElementById('run-mode').textContent === 'manual', null, { timeout: T });
  const fire = byId('fire-tables_done');
  await fire.waitFor({ timeout: T });
  await snap('manual');
  await fire.click();
  // The what-if of the firing comes first (docs/operator-ui.md); then it fires.
  await byId('what-if').waitFor({ timeout: T });
  assert.match(await byId('dialog').textContent(), /Fire tables_done\?/);
  await page.locator('#dialog-ok').click();
  await stepActive('Change_exit');
  for (const s of ['FF_u1', 'SP_x1']) {
    assert.equal(await page.locator(`[data-testid="step-${s}"].active`).count(), 0, `${s} left`);
  }

  // Back to semi-automatic: leaving manual asks for confirmation first.
  await byId('mode-chart').selectOption('semi');
  await byId('dialog').waitFor({ state: 'visible', timeout: T });
  assert.match(await byId('dialog').textContent(), /Leave manual mode/);
  await page.locator('#dialog-ok').click();
  await page.waitForFunction(() => document.getElementById('run-mode').textContent === 'semi-automatic', null, { timeout: T });

  // Hold and resume; measure how long the page takes to show the new state.
  const holdMs = await page.evaluate(async () => {
    const t0 = performance.now();
    document.querySelector('button[data-cmd="hold"]').click();
    const el = document.getElementById('run-state');
    while (el.textContent !== 'held') {
      if (performance.now() - t0 > 10000) return -1;
      await new Promise((r) => requestAnimationFrame(r));
    }
    return performance.now() - t0;
  });
  assert.ok(holdMs > 0, 'the page shows held');
  assert.ok(await page.locator('button[data-cmd="resume"]:not([disabled])').count(), 'resume enabled');
  assert.equal(await page.locator('button[data-cmd="hold"][disabled]').count(), 1, 'hold disabled');
  await snap('held');
  await page.locator('button[data-cmd="resume"]').click();
  await page.waitForFunction(() => document.getElementById('run-state').textContent === 'running', null, { timeout: T });
  const stats = await page.evaluate(() => window.gradeflow.stats);
  const times = stats.times.slice().sort((a, b) => a - b);
  const q = (p) => times[Math.min(times.length - 1, Math.floor(p * times.length))];
  console.log(`hold shown after ${holdMs.toFixed(0)} ms (click → REST → control loop → push → page); ` +
    `applying a push: p50 ${q(0.5).toFixed(2)} ms, p99 ${q(0.99).toFixed(2)} ms, ` +
    `max ${stats.maxMs.toFixed(2)} ms over ${stats.updates} pushes`);
  assert.ok(q(0.99) < 100, `a push is applied in under 100 ms (p99 ${q(0.99)} ms)`);
  assert.ok(holdMs < 1000, `hold shown within 1 s (${holdMs} ms)`);

  // Abort asks for confirmation; cancelling changes nothing.
  await page.locator('button[data-cmd="abort"]').click();
  await byId('dialog').waitFor({ state: 'visible', timeout: T });
  await snap('abort-confirmation');
  await page.locator('#dialog-cancel').click();
  await sleep(300);
  assert.equal(await byId('run-state').textContent(), 'running');

  // Taking over LC1's setpoint, confirmed: the operator's value is written with "takeover" and
  // the operator holds the tag from then on.
  await byId('fp-sp-input-LC1').fill('7.3');
  await byId('fp-sp-set-LC1').click();
  await byId('fp-takeover-LC1').waitFor({ timeout: T });
  await byId('fp-takeover-LC1').click();
  await byId('dialog').waitFor({ state: 'visible', timeout: T });
  assert.match(await byId('dialog').textContent(), /grade change r\d+ \(.+\) writes LC1\.sp\. If you take it over, LC1 SP is set to /);
  await snap('takeover-confirmation');
  // A takeover needs a reason: without one the dialog stays open.
  await page.locator('#dialog-ok').click();
  assert.equal(await byId('dialog').isVisible(), true, 'a takeover without a reason is not sent');
  await byId('dialog-reason').fill('LC1 tuned by hand');
  await page.locator('#dialog-ok').click();
  await page.waitForFunction(() => window.gradeflow.live.value('LC1.sp') === 7.3, null, { timeout: T });
  const taken = await apiGet(port, key, '/tags/LC1.sp');
  assert.equal(taken.owner, 'otto', `the operator holds LC1.sp after taking over: ${JSON.stringify(taken)}`);
  // The answer comes once the audit entry is committed, possibly after the push: wait for it.
  await byId('fp-msg-LC1').waitFor({ state: 'hidden', timeout: T });
  await page.waitForFunction(() => /SP set by otto/.test(document.querySelector('[data-testid="faceplate-LC1"]').textContent), null, { timeout: T });

  // The server restarts: the page says so, reconnects by itself and shows the new server.
  const timeBefore = await page.evaluate(() => window.gradeflow.live.time);
  await stopServer(server);
  await page.waitForFunction(() => document.getElementById('connection').classList.contains('lost'), null, { timeout: T });
  assert.equal(await byId('banner').isVisible(), true);
  await snap('connection-lost');
  server = await startServer(port, library, store2.db);
  key = store2.key;
  // The new server does not know the session: the page goes to the login page by itself.
  await page.waitForURL(/\/login\.html/, { timeout: T });
  await snap('login-again');
  await loginOnPage(page, port, 'otto');
  await page.waitForFunction((t0) => window.gradeflow.live.time < t0, timeBefore, { timeout: T });
  await page.waitForSelector('[data-testid="start-A-B"]:not([disabled])', { timeout: T });
  assert.equal(await byId('banner').isVisible(), false);
  assert.equal(await byId('run-title').textContent(), 'No grade change');
  // Live again: the clock moves.
  const t1 = await page.evaluate(() => window.gradeflow.live.time);
  await page.waitForFunction((x) => window.gradeflow.live.time > x + 0.5, t1, { timeout: T });
  await snap('recovered');

  // No chart running: the operator puts LC1 in manual (confirming, the dialog names the loop),
  // writes its output and sees u2 follow; an output outside the range is refused and changes
  // nothing; back in automatic, a new setpoint is applied.
  const u2Before = await page.evaluate(() => window.gradeflow.live.value('u2'));
  assert.equal(await byId('fp-mode-LC1').textContent(), 'AUTO');
  assert.equal(await byId('fp-out-input-LC1').isVisible(), false, 'OUT is locked in automatic');
  await byId('fp-toggle-LC1').click();
  await byId('dialog').waitFor({ state: 'visible', timeout: T });
  const toMan = await byId('dialog').textContent();
  assert.match(toMan, /Switch LC1 to MAN/);
  assert.match(toMan, /level of tank 1 by pump 2/);
  await page.locator('#dialog-ok').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="fp-mode-LC1"]').textContent === 'MAN', null, { timeout: T });
  assert.equal(await byId('fp-sp-input-LC1').isVisible(), false, 'SP entry hidden in manual');
  assert.match(await page.locator('[data-testid="faceplate-LC1"] .fp-entry-out').textContent(), /OUT\s*V/);
  await byId('fp-out-input-LC1').fill('30');
  await byId('fp-out-set-LC1').click();
  await page.waitForFunction(() => /outside the limits/.test(document.querySelector('[data-testid="fp-msg-LC1"]').textContent), null, { timeout: T });
  assert.ok(Math.abs(await page.evaluate(() => window.gradeflow.live.value('u2')) - u2Before) < 1e-9, 'a refused OUT changes nothing');
  const outValue = Number((u2Before + 1).toFixed(2));
  await byId('fp-out-input-LC1').fill(String(outValue));
  await byId('fp-out-set-LC1').click();
  await page.waitForFunction((x) => Math.abs(window.gradeflow.live.value('u2') - x) < 1e-9, outValue, { timeout: T });
  await page.waitForFunction((x) => document.querySelector('[data-testid="fp-out-LC1"]').textContent === x.toFixed(2), outValue, { timeout: T });
  await byId('fp-msg-LC1').waitFor({ state: 'hidden', timeout: T });  // the refusal is cleared by a good write
  const u2Tag = await apiGet(port, key, '/tags/u2');
  assert.ok(Math.abs(u2Tag.value - outValue) < 1e-9, `u2 follows OUT: ${u2Tag.value}`);
  await snap('lc1-manual');
  await byId('faceplate-LC1').screenshot({ path: path.join(ARTIFACTS, `${String(++shot).padStart(2, '0')}-faceplate-LC1-manual.png`) });

  await byId('fp-toggle-LC1').click();
  await byId('dialog').waitFor({ state: 'visible', timeout: T });
  assert.match(await byId('dialog').textContent(), /Switch LC1 to AUTO/);
  await page.locator('#dialog-ok').click();
  await page.waitForFunction(() => document.querySelector('[data-testid="fp-mode-LC1"]').textContent === 'AUTO', null, { timeout: T });
  assert.match(await page.locator('[data-testid="faceplate-LC1"] .fp-entry-sp').textContent(), /SP\s*cm/);
  await byId('fp-sp-input-LC1').fill('7.4');
  await byId('fp-sp-set-LC1').press('Enter');
  await page.waitForFunction(() => window.gradeflow.live.value('LC1.sp') === 7.4, null, { timeout: T });
  await page.waitForFunction(() => document.querySelector('[data-testid="fp-sp-LC1"]').textContent === '7.40', null, { timeout: T });
  const loop = await apiGet(port, key, '/loops/LC1');
  assert.equal(loop.mode, 'auto');
  assert.equal(loop.sp, 7.4);
  assert.equal(await byId('fp-sp-input-LC1').inputValue(), '', 'the entry clears after a write');
  await snap('lc1-auto-sp');
  // FF: an entry in both modes; out of range refused with nothing changed, then written.
  const ffBefore = await apiGet(port, key, '/loops/LC1');
  assert.match(await page.locator('[data-testid="faceplate-LC1"] .fp-entry-ff').textContent(), /FF\s*V/);
  await byId('fp-ff-input-LC1').fill('300');
  await byId('fp-ff-set-LC1').click();
  await page.waitForFunction(() => /LC1 FF refused: /.test(document.querySelector('[data-testid="fp-msg-LC1"]').textContent), null, { timeout: T });
  assert.equal((await apiGet(port, key, '/loops/LC1')).ff, ffBefore.ff, 'a refused FF changes nothing');
  await byId('fp-ff-input-LC1').fill('2.5');
  await byId('fp-ff-set-LC1').press('Enter');
  await page.waitForFunction(() => window.gradeflow.live.value('LC1.ff') === 2.5, null, { timeout: T });
  await page.waitForFunction(() => document.querySelector('[data-testid="fp-ff-LC1"]').textContent === '2.50', null, { timeout: T });
  await byId('fp-msg-LC1').waitFor({ state: 'hidden', timeout: T });
  assert.equal((await apiGet(port, key, '/loops/LC1')).ff, 2.5);
  await byId('faceplates').screenshot({ path: path.join(ARTIFACTS, `${String(++shot).padStart(2, '0')}-faceplates.png`) });

  assert.deepEqual(errors, [], 'no script errors on the page');
});
