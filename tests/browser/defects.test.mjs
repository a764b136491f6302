// Browser tests of what an operator needs to trust the page during a real change (docs/
// operator-ui.md), each a defect found by trying a whole A → B change as an operator would:
//  - the start mode chosen stays chosen across the page's refreshes of the library;
//  - the header's grade follows the push (not a 10 s poll): "between grades" as soon as the
//    plant leaves grade A, and every Start of a chart that begins at a grade is disabled there;
//  - Enter in a dialog's Reason field confirms (it cancelled: Cancel was the first submit button);
//  - a faceplate's refusal and typed value do not outlive the run that caused them;
//  - while the connection is lost, every acting control is disabled, and enabled again after;
//  - alarms sorted by priority then time, summed up in the header, words not broken;
//  - no 404 for a favicon; the role note reads as a sentence.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { stopServer, loginOnPage, sleep, until, startOnPage, openSession } from './harness.mjs';

const src = process.env.GRADEFLOW_SOURCE;
const GRADEFLOW = process.env.GRADEFLOW;
const ARTIFACTS = process.env.ARTIFACTS || fs.mkdtempSync(path.join(os.tmpdir(), 'gf-shots-'));

test('an operator\'s choices, the grade, dialogs, faceplates and the lost connection', { timeout: 240000 }, async (t) => {
  const session = await openSession(t, src, GRADEFLOW);
  const { port, page, errors, api } = session;
  const missing = [];
  page.on('response', (r) => { if (r.status() === 404) missing.push(r.url()); });
  const T = 20000;
  const byId = (id) => page.getByTestId(id);

  await loginOnPage(page, port, 'otto');
  await page.waitForSelector('[data-testid="start-A-B"]:not([disabled])', { timeout: T });
  assert.match(await byId('role-note').textContent(), /^Signed in as otto \(role operator\): forcing a step needs the engineer role/);

  // The start mode survives the library's refreshes (every 10 s, and at every run change).
  await byId('start-mode-A-B').selectOption('semi');
  await sleep(11000);
  assert.equal(await byId('start-mode-A-B').inputValue(), 'semi', 'the choice is kept across a refresh');
  await startOnPage(page, 'A-B');
  await page.waitForFunction(() => document.getElementById('run-state').textContent === 'running', null, { timeout: T });
  const runs = (await api('/runs')).runs;
  const run = runs[runs.length - 1];
  assert.equal(run.mode, 'semi', 'the run started in the mode chosen');

  // A faceplate refusal while the chart holds LC1.sp: the typed value and the message are there…
  // (semi-automatic: each request is acknowledged on the page as it comes)
  const ackAll = async () => {
    const ack = page.locator('[data-testid^="ack-"]:not([disabled])').first();
    if (await ack.count()) await ack.click().catch(() => {});
  };
  await until('the chart holds LC1.sp', async () => {
    await ackAll();
    return ((await api('/tags/LC1.sp')).owner || '').startsWith('chart:');
  }, 60000);
  await byId('fp-sp-input-LC1').fill('8');
  await byId('fp-sp-set-LC1').click();
  await byId('fp-takeover-LC1').waitFor({ timeout: T });

  // The header says "between grades" as the push does, not 10 s later.
  await until('the plant leaves grade A (REST)', async () => {
    await ackAll();
    return (await api('/plant')).current_grade === null;
  }, 60000);
  const left = Date.now();
  await until('the header says between grades', async () => /between grades/.test(await byId('grade').textContent()), 3000);
  assert.ok(Date.now() - left < 2000, `the header follows within 2 s (${Date.now() - left} ms)`);

  // Abort with a reason, confirmed with Enter in the Reason field.
  await page.locator('.commands button[data-cmd="abort"]').click();
  await byId('dialog').waitFor({ timeout: T });
  await byId('dialog-reason').fill('test: Enter confirms');
  await byId('dialog-reason').press('Enter');
  await page.waitForFunction(() => document.getElementById('run-state').textContent === 'aborted', null, { timeout: T });

  // …and once the run has ended (the chart no longer holds LC1.sp) neither is left.
  await until('the refusal is cleared', async () => await byId('fp-msg-LC1').isHidden(), 10000);
  assert.equal(await byId('fp-sp-input-LC1').inputValue(), '', 'the typed 8 is cleared');
  assert.equal(await page.locator('[data-testid="fp-takeover-LC1"]').count(), 0, 'no take-over offered any more');

  // Between grades, no chart that starts from a grade can start, and the reason says so.
  // (aborted mid-ramp, the loops hold set points between A and B)
  assert.equal((await api('/plant')).current_grade, null, 'the plant is between grades after the abort');
  for (const c of ['A-B', 'B-A', 'C-A']) {
    const b = byId(`start-${c}`);
    assert.equal(await b.isDisabled(), true, `${c} cannot start between grades`);
    assert.match(await b.getAttribute('title'), /between grades/);
  }
  await page.screenshot({ path: path.join(ARTIFACTS, 'defects-aborted-between-grades.png'), fullPage: true });

  // The connection is lost: every acting control is disabled; back, they are enabled again.
  await stopServer(session.server);
  await page.waitForFunction(() => document.getElementById('connection').classList.contains('lost'), null, { timeout: T });
  const enabled = await page.evaluate(() => [...document.querySelectorAll(
    '.commands button, #mode-chart, #alarms button, #faceplates button, #faceplates input, #library button, #library select, #manual button, #pending button')]
    .filter((el) => !el.disabled).map((el) => el.outerHTML.slice(0, 80)));
  assert.deepEqual(enabled, [], 'nothing that acts is enabled while disconnected');
  // A view action (it renders the page again) does not enable them either.
  await page.locator('#follow').click();
  await page.locator('#follow').click();
  const again = await page.evaluate(() => [...document.querySelectorAll(
    '.commands button, #mode-chart, #alarms button, #faceplates button, #faceplates input, #library button, #library select, #manual button, #pending button, #macro-modes select')]
    .filter((el) => !el.disabled).map((el) => el.outerHTML.slice(0, 80)));
  assert.deepEqual(again, [], 'still nothing that acts after the page renders again offline');
  await page.screenshot({ path: path.join(ARTIFACTS, 'defects-disconnected.png'), fullPage: true });
  await session.restart();
  await page.waitForFunction(() => document.getElementById('connection').textContent.startsWith('live'), null, { timeout: T });
  await page.waitForSelector('[data-testid="fp-toggle-LC1"]:not([disabled])', { timeout: T });
  assert.equal(await page.locator('[data-offline]').count(), 0, 'every control disabled for the loss is back');

  // Alarms: sorted by priority, then newest first; the header sums them up; words are not
  // broken. (The list as the push would carry it, given to the page's live state.)
  await page.evaluate(() => {
    const l = window.gradeflow.live;
    const t = l.time;
    const a = (id, priority, raised, state, message, source = 'x1', kind = 'deviation') =>
      ({ id, kind, source, priority, message, state, active: state !== 'rtn-unack', acknowledged: state === 'ack', raised, cleared: null, shelved_until: null, run: null });
    l.alarms = [a(901, 'medium', t - 120, 'unack', 'LC2: |sp - pv| exceeds the loop\'s deviation limit', 'LC2', 'loop'),
      a(902, 'high', t - 30, 'ack', 'x1 = 9.40 is 1.20 from the predicted 8.20 (band 1)'),
      a(903, 'high', t - 10, 'unack', 'tank x1 overflows', 'x1_overflow', 'overflow'),
      a(904, 'medium', t - 5, 'rtn-unack', 'LC1: |sp - pv| exceeds the loop\'s deviation limit', 'LC1', 'loop')];
    l.emit('change', { alarmsChanged: true, runsChanged: false, events: [] });
  });
  const order = await page.evaluate(() => [...document.querySelectorAll('#alarms tr[data-alarm]')].map((r) => Number(r.dataset.alarm)));
  assert.deepEqual(order, [903, 902, 904, 901], 'high first, newest first within a priority');
  const summary = await byId('alarm-summary').textContent();
  assert.match(summary, /^alarms: 2 high, 1 medium · 3 unacknowledged, oldest 2 min( \d\d? s)? ago$/, summary);
  const broken = await page.evaluate(() => [...document.querySelectorAll('#alarms td')].filter((td) => {
    // A word split across two lines: a text line that ends or starts inside a word.
    const range = document.createRange();
    range.selectNodeContents(td);
    const lines = [...range.getClientRects()].length;
    return /unacknowledged/.test(td.textContent) && td.textContent.trim() === 'unacknowledged' && lines > 1;
  }).length + [...document.querySelectorAll('#alarms button')].filter((b) => {
    const range = document.createRange();
    range.selectNodeContents(b);
    return range.getClientRects().length > 1;  // its text on two lines
  }).length);
  await page.screenshot({ path: path.join(ARTIFACTS, 'defects-alarms.png'), fullPage: false });
  assert.equal(broken, 0, '"unacknowledged" and the buttons on one line');

  assert.deepEqual(missing, [], 'no request answered 404 (a favicon)');
  assert.deepEqual(errors, [], 'no script errors on the page');
});
