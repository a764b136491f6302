// Browser test of single-scan stepping and breakpoints, the engineer's test mode
// (docs/operator-ui.md "Breakpoints and single scans"; docs/semantics.md):
//  - an engineer sets a breakpoint by clicking a transition with "set breakpoints" on; it is
//    drawn on the chart;
//  - when the transition is about to fire the run holds: the page says where and why it would
//    fire (its condition part by part, as the engine evaluated it), and nothing has fired;
//  - "Advance 1 scan" runs one scan: the page says what fired and why, and what became active;
//    the run is held again; Resume continues; "Clear all" removes the breakpoints;
//  - an operator sees neither the breakpoint switch nor the advance button, and the server
//    refuses an operator's break command naming the engineer role.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { loginOnPage, until, startOnPage, openSession } from './harness.mjs';

const src = process.env.GRADEFLOW_SOURCE;
const GRADEFLOW = process.env.GRADEFLOW;
const ARTIFACTS = process.env.ARTIFACTS || fs.mkdtempSync(path.join(os.tmpdir(), 'gf-shots-'));

test('breakpoints and single scans in the browser', { timeout: 180000 }, async (t) => {
  const s = await openSession(t, src, GRADEFLOW, { users: { eva: 'engineer', otto: 'operator' } });
  const { port, page, errors, api } = s;
  const T = 20000;
  const byId = (id) => page.getByTestId(id);
  await loginOnPage(page, port, 'eva');
  await page.waitForSelector('[data-testid="start-A-B"]:not([disabled])', { timeout: T });
  assert.equal(await byId('break-mode').isVisible(), true, 'an engineer has the breakpoint switch');
  await startOnPage(page, 'A-B', { mode: 'semi' });
  await byId('ack-Start').waitFor({ timeout: T });
  const run = async () => (await api('/runs')).runs.at(-1);

  assert.ok(await page.evaluate(() => { const a = document.getElementById('chart-area'); return a.scrollWidth <= a.clientWidth; }),
    'the top level, its start checks folded, fits at 1600 px');
  // A breakpoint on the start: clicked with "set breakpoints" on, drawn as set.
  await byId('break-mode').check();
  await byId('transition-Start').click();
  await until('the breakpoint is set', async () => (await run()).breakpoints.transitions.includes('Start'));
  await until('the breakpoint is drawn', async () =>
    page.evaluate(() => document.querySelector('[data-testid="transition-Start"]').classList.contains('break')));
  assert.match(await byId('breakpoints').textContent(), /Breakpoints: Start/);
  await byId('break-mode').uncheck();

  // The acknowledged start would fire: the run holds before it, and the page says why it would.
  await byId('ack-Start').click();
  await until('held at the breakpoint', async () => (await byId('run-state').textContent()) === 'held', T);
  assert.match(await byId('debug-paused').textContent(), /Held at a breakpoint: Start is about to fire/);
  const heldBack = page.locator('[data-testid="debug"] li[data-transition="Start"] .part');
  assert.ok(await heldBack.count() >= 2, 'the start condition part by part');
  for (const v of await heldBack.evaluateAll((ps) => ps.map((p) => p.dataset.truth))) assert.equal(v, 'true');
  let r = await run();
  assert.equal(r.paused.transition, 'Start');
  assert.equal(r.change_started, null, 'nothing has fired');
  assert.ok(r.active_steps.some((a) => a.id === 'Grade_A'));
  assert.equal(await page.evaluate(() =>
    document.querySelector('[data-testid="transition-Start"]').classList.contains('paused')), true);
  // Held: the scan count stands still.
  const scan = r.scan;
  await new Promise((res) => setTimeout(res, 500));
  assert.equal((await run()).chart_time, r.chart_time, 'chart time stands still while held');

  // One scan: Start fires; the page says so, and why; the run is held again.
  assert.equal(await byId('advance').isEnabled(), true);
  await byId('advance').click();
  await until('the advanced scan is reported', async () => /Scan \d+ at t = /.test(await byId('debug').textContent()), T);
  assert.match(await byId('debug-scan').textContent(), /held again/);
  const did = await byId('debug-did').textContent();
  assert.match(did, /fired Start because/);
  assert.match(did, /activated .*Change/);
  assert.match(did, /left Grade_A/);
  // At 1600 px the levels of a library chart fit their panel: the macro step's inside (shown,
  // following) and, before, the top level with its start checks folded.
  assert.ok(await page.evaluate(() => { const a = document.getElementById('chart-area'); return a.scrollWidth <= a.clientWidth; }),
    'the inside of the change fits at 1600 px');
  await page.screenshot({ path: path.join(ARTIFACTS, 'debug-advanced-1600.png') });
  r = await run();
  assert.equal(r.run_state, 'held');
  assert.ok(r.scan >= scan);
  assert.ok(r.change_started != null, 'the start fired in the advanced scan');
  assert.ok(r.last_scan.fired.some((w) => w.transition === 'Start' && w.value === true));

  // Resume, then clear the breakpoints: the panel goes.
  await page.locator('.commands button[data-cmd="resume"]').click();
  await until('running again', async () => (await byId('run-state').textContent()) === 'running', T);
  await byId('clear-breaks').click();
  await until('no breakpoints', async () => (await run()).breakpoints.transitions.length === 0);
  await until('the panel is gone', async () => !(await byId('debug').isVisible()));

  // An operator: no breakpoint switch, no advance button; the server refuses the command.
  const op = await s.browser.newPage({ viewport: { width: 1600, height: 1200 } });
  op.on('pageerror', (e) => errors.push(e.stack || e.message));
  await loginOnPage(op, port, 'otto');
  assert.equal(await op.getByTestId('break-mode').isVisible(), false);
  assert.equal(await op.getByTestId('advance').isVisible(), false);
  const refused = await op.evaluate(async (id) => {
    const csrf = (await (await fetch('/api/v1/session')).json()).csrf;
    const res = await fetch(`/api/v1/runs/${id}/commands`, {
      method: 'POST', headers: { 'Content-Type': 'application/json', 'X-CSRF-Token': csrf },
      body: JSON.stringify({ cmd: 'break', transition: 'Hand_over' }),
    });
    return { status: res.status, body: await res.json() };
  }, r.id);
  assert.equal(refused.status, 403);
  assert.match(refused.body.error, /setting a breakpoint needs the engineer role; you are operator/);
  assert.deepEqual(errors, []);
});

// The what-if of a manual action: before firing a transition in manual mode the page shows, from
// the plant model, where the levels and pumps go if it fires (and the chart is then followed)
// and if nobody acts; Cancel fires nothing, Fire fires it.
test('a what-if before a manual firing', { timeout: 180000 }, async (t) => {
  const s = await openSession(t, src, GRADEFLOW, { users: { otto: 'operator' } });
  const { port, page, errors, api } = s;
  const T = 20000;
  const byId = (id) => page.getByTestId(id);
  await loginOnPage(page, port, 'otto');
  await page.waitForSelector('[data-testid="start-A-B"]:not([disabled])', { timeout: T });
  await startOnPage(page, 'A-B', { mode: 'manual' });
  const run = async () => (await api('/runs')).runs.at(-1) || {};  // {} until the run is created
  await until('Start is enabled in manual mode', async () => (await run()).waiting_on?.some((w) => w.transition === 'Start'));
  await page.waitForSelector('[data-testid="fire-Start"]:not([disabled])', { timeout: T });

  await byId('transition-Start').click();
  await byId('what-if').waitFor({ timeout: T });
  const cells = async (tag) => page.locator(`[data-testid="what-if"] tr[data-tag="${tag}"] td`).allTextContents();
  const x1 = await cells('x1');
  // x1 | now | in 1 min: with · without | at the end: with · without
  assert.match(x1[1], /^7\.\d\d cm$/, `x1 now: ${x1}`);
  assert.ok(Math.abs(parseFloat(x1[4]) - 9) < 0.1, `x1 at the end with the start fired: ${x1}`);
  assert.ok(Math.abs(parseFloat(x1[5]) - 7) < 0.1, `x1 at the end with nobody acting: ${x1}`);
  assert.ok((await cells('u1')).length === 6, 'the pumps too');
  await page.screenshot({ path: path.join(ARTIFACTS, 'what-if-1600.png') });
  await page.locator('#dialog-cancel').click();
  await new Promise((res) => setTimeout(res, 300));
  assert.equal((await run()).change_started, null, 'Cancel fires nothing');

  await byId('fire-Start').click();
  await byId('what-if').waitFor({ timeout: T });
  await page.locator('#dialog-ok').click();
  await until('Start fired', async () => (await run()).change_started != null, T);
  assert.deepEqual(errors, []);
});
