// Browser tests of what the page says through a whole A → B change from the library, in
// semi-automatic mode (docs/operator-ui.md), each a defect found by running one as an operator:
//  - the start is confirmed in a dialog naming the chart, the mode, the planned duration and
//    what the first steps do, rounded and with units;
//  - requests and steps say in plain units what they will do, rounded to the tag's resolution;
//  - following, the drawing shows the level of the request waiting for an acknowledgement (the
//    last one, Hand_over, is at the top level while the macro step's exit step is active) and
//    scrolls it into view;
//  - the elapsed time says apart what was spent waiting for acknowledgements;
//  - the branches that end the run (the start checks) are folded, not shown as failures;
//  - the final step does not say "active 0.0 s" for ever;
//  - keyboard and screen readers: labelled selects, focusable steps (Enter opens a macro step),
//    live regions, the ACK? flag's contrast;
//  - the drawing is not shrunk below its size and its step labels are not cut.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { loginOnPage, until, startOnPage, openSession } from './harness.mjs';

const src = process.env.GRADEFLOW_SOURCE;
const GRADEFLOW = process.env.GRADEFLOW;
const ARTIFACTS = process.env.ARTIFACTS || fs.mkdtempSync(path.join(os.tmpdir(), 'gf-shots-'));

/// WCAG contrast ratio of two CSS colours "rgb(r, g, b)".
function contrast(a, b) {
  const lum = (c) => {
    const [r, g, bl] = c.match(/\d+(\.\d+)?/g).slice(0, 3).map(Number).map((v) => {
      const s = v / 255;
      return s <= 0.03928 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4;
    });
    return 0.2126 * r + 0.7152 * g + 0.0722 * bl;
  };
  const [x, y] = [lum(a), lum(b)].sort((p, q) => q - p);
  return (x + 0.05) / (y + 0.05);
}

test('a whole A → B change as the page tells it', { timeout: 240000 }, async (t) => {
  const { port, page, errors, api } = await openSession(t, src, GRADEFLOW, { viewport: { width: 1280, height: 800 } });
  const T = 20000;
  const byId = (id) => page.getByTestId(id);
  const unrounded = /\d\.\d{4,}|\de-\d/;

  await loginOnPage(page, port, 'otto');
  await page.waitForSelector('[data-testid="start-A-B"]:not([disabled])', { timeout: T });

  // Keyboard and screen readers: every select has a name; run state and requests are live
  // regions.
  const unnamed = await page.evaluate(() => [...document.querySelectorAll('select')]
    .filter((s) => !s.getAttribute('aria-label') && !s.closest('label') && !(s.id && document.querySelector(`label[for="${s.id}"]`)))
    .map((s) => s.outerHTML.slice(0, 80)));
  assert.deepEqual(unnamed, [], 'every select has an accessible name');
  assert.equal(await byId('run-state').getAttribute('role'), 'status');
  assert.equal(await byId('pending').getAttribute('aria-live'), 'polite');

  // The start is confirmed first.
  const said = await startOnPage(page, 'A-B', { mode: 'semi' });
  assert.match(said, /Start A → B\?/);
  assert.match(said, /Mode: semi-automatic\. Planned duration: 50 s\./, said);
  assert.match(said, /First it will:.*LC2\.ff \(u1\) to 0\.41 V, then ramp to 1\.03 V over 14 s/, said);
  assert.match(said, /LC1\.sp follows a table 7 → 9 cm over 50 s/, said);
  assert.doesNotMatch(said, unrounded, said);
  await page.waitForFunction(() => document.getElementById('run-state').textContent === 'running', null, { timeout: T });

  // The first request says what acknowledging it does, in plain units.
  const first = byId('request-Start');
  await first.waitFor({ timeout: T });
  const firstText = await first.textContent();
  assert.match(firstText, /enter change A to B \(50 s\): LC2\.ff \(u1\) 2\.89 → 0\.41 V at once, then ramp to 1\.03 V over 14 s/, firstText);
  assert.match(firstText, /LC1\.sp follows its table 7 → 9 cm over 50 s \(lowest 6\.6\d cm\)/, firstText);
  assert.doesNotMatch(firstText, unrounded, firstText);

  // The start checks are folded into one quiet line, not six ✗.
  const waiting = page.locator('#waiting');
  await until('the start checks are folded', async () => (await byId('quiet-branches').count()) === 1, T);
  assert.match(await byId('quiet-branches').textContent(), /^6 other branches end the run; none of their conditions holds/);
  assert.equal(await waiting.locator('> ul li[data-transition^="Refuse_"]').count(), 0, 'no start check among the transitions waited on');
  assert.equal(await waiting.locator('.part.false').count(), 0, 'nothing marked as failing before the start');

  // The drawing keeps its size: no text below 11 px, and no step label cut.
  const small = await page.evaluate(() => [...document.querySelectorAll('svg.grafcet text')]
    .filter((e) => e.textContent && e.getBoundingClientRect().height > 0)
    .filter((e) => parseFloat(getComputedStyle(e).fontSize) * (e.ownerSVGElement.getBoundingClientRect().width / e.ownerSVGElement.viewBox.baseVal.width) < 10.9)
    .map((e) => e.textContent));
  assert.deepEqual(small, [], 'no text of the drawing under 11 px');
  // Every label, its lines put together, is the whole label (nothing cut or dropped).
  const labels = new Map((await api('/library/A-B/drawing')).levels[0].steps.map((s) => [s.id, s.label]));
  const cut = await page.evaluate((want) => [...document.querySelectorAll('svg.grafcet .step')]
    .map((g) => [g.dataset.id, [...g.querySelectorAll('.sname')].map((e) => e.textContent).join(' ')])
    .filter(([id, shown]) => want[id] && shown !== want[id]), Object.fromEntries(labels));
  assert.deepEqual(cut, [], 'step labels are shown whole');

  // The ACK? flag is readable.
  const flag = page.locator('svg.grafcet .transition.pending .tflag').first();
  await flag.waitFor({ timeout: T });
  const fill = await flag.evaluate((e) => getComputedStyle(e).fill);
  const bg = await page.evaluate(() => getComputedStyle(document.getElementById('chart-area')).backgroundColor);
  assert.ok(contrast(fill, bg) >= 4.5, `ACK? contrast ${contrast(fill, bg).toFixed(2)}:1 (${fill} on ${bg})`);
  assert.ok(parseFloat(await flag.evaluate((e) => getComputedStyle(e).fontSize)) >= 12);
  await page.screenshot({ path: path.join(ARTIFACTS, 'change-start-request-1280.png') });

  // Through the change: each request acknowledged as it comes; while the last (Hand_over, at
  // the top level) waits, the drawing shows the top level with it in view.
  await byId('ack-Start').click();
  await until('Hand_over is requested', async () => {
    const ack = page.locator('[data-testid^="ack-"]:not([disabled]):not([data-testid="ack-Hand_over"])').first();
    if (await ack.count()) await ack.click().catch(() => {});
    return (await byId('request-Hand_over').count()) === 1;
  }, 90000);
  const handText = await byId('request-Hand_over').textContent();
  assert.match(handText, /Grade B in production: LC2\.ff \(u1\) stays at 2\.62 V, LC1\.ff \(u2\) stays at 3\.02 V, LC1\.sp stays at 9 cm, LC2\.sp stays at 12 cm/, handText);
  const run = (await api('/runs')).runs.at(-1);
  assert.ok(run.active_steps.some((a) => a.id === 'Change_exit'), 'the exit step inside the macro step is active');
  await until('the top level is shown', async () => (await page.locator('svg.grafcet').getAttribute('data-level')) === '', 5000);
  const inView = await page.evaluate(() => {
    const bar = document.querySelector('svg.grafcet [data-testid="transition-Hand_over"] .tbar').getBoundingClientRect();
    const box = document.getElementById('chart-area').getBoundingClientRect();
    return bar.top >= box.top && bar.bottom <= box.bottom && bar.left >= box.left && bar.right <= box.right;
  });
  assert.ok(inView, 'the transition waiting for an acknowledgement is in view');
  // The start checks (branches that end the run) are folded into one line: the top level fits
  // the panel at 1280 px. Opened, they are drawn.
  const fits = () => page.evaluate(() => { const a = document.getElementById('chart-area'); return a.scrollWidth <= a.clientWidth; });
  assert.ok(await fits(), 'the top level, its start checks folded, fits at 1280 px');
  assert.match(await byId('unfold').textContent(), /\+ 6 branches that end the run here/);
  assert.equal(await page.locator('[data-testid="step-Refused_x1"]').count(), 0);
  await byId('unfold').click();
  await page.locator('[data-testid="step-Refused_x1"]').waitFor({ timeout: T });
  // Scrolled away by the operator, then following again (the drawing is drawn again): it is
  // brought back into view.
  await until('in view after the redraw', async () => page.evaluate(() => {
    const bar = document.querySelector('svg.grafcet [data-testid="transition-Hand_over"] .tbar').getBoundingClientRect();
    const box = document.getElementById('chart-area').getBoundingClientRect();
    return bar.left >= box.left && bar.right <= box.right;
  }), 3000);
  await page.evaluate(() => { const a = document.getElementById('chart-area'); a.scrollLeft = a.scrollWidth; });
  const away = await page.evaluate(() => {
    const bar = document.querySelector('svg.grafcet [data-testid="transition-Hand_over"] .tbar').getBoundingClientRect();
    return bar.right < document.getElementById('chart-area').getBoundingClientRect().left;
  });
  assert.ok(away, 'scrolled away from it (the top level, opened, is wider than the panel at 1280 px)');
  await page.locator('#follow').uncheck();
  await page.locator('#follow').check();
  await until('brought back into view', async () => page.evaluate(() => {
    const bar = document.querySelector('svg.grafcet [data-testid="transition-Hand_over"] .tbar').getBoundingClientRect();
    const box = document.getElementById('chart-area').getBoundingClientRect();
    return bar.left >= box.left && bar.right <= box.right;
  }), 3000);
  await page.screenshot({ path: path.join(ARTIFACTS, 'change-hand-over-1280.png') });

  // The trends: the forecast of every level and pump (dotted, from the change's start), the
  // start marked at the acknowledged start and the planned end 50 s later.
  await until('the forecast is in the trends', async () => page.evaluate(() => {
    const tr = window.gradeflow.trend;
    return tr && ['x1', 'x2', 'x3', 'x4', 'u1', 'u2'].every((tag) => tr.predicted.some((p) => p.tag === tag && p.step === 'forecast'));
  }), T);
  const marks = await page.evaluate(() => window.gradeflow.trend.marks);
  const cs = (await api('/runs')).runs.at(-1).change_started;
  assert.ok(cs > (await api('/runs')).runs.at(-1).started, 'the change started when its start was acknowledged');
  assert.equal(marks.start, cs);
  assert.equal(marks.planned, cs + 50);
  const fx1 = await page.evaluate(() => window.gradeflow.trend.predicted.find((p) => p.tag === 'x1' && p.step === 'forecast').points);
  assert.ok(Math.abs(fx1.at(-1)[1] - 9) < 0.05, `the forecast ends at grade B's x1: ${fx1.at(-1)[1]}`);
  await page.screenshot({ path: path.join(ARTIFACTS, 'change-trends-1280.png'), fullPage: true });

  // The elapsed time says what was waiting.
  const elapsed = await byId('run-elapsed').textContent();
  assert.match(elapsed, /^(\d+ min \d\d|[\d.]+) s: (\d+ min \d\d|[\d.]+) s running of 50 s planned, (\d+ min \d\d|[\d.]+) s waiting for acknowledgement$/, elapsed);
  const rv = (await api('/runs')).runs.at(-1);
  assert.ok(rv.waited > 0 && rv.change_started > rv.started, `waited ${rv.waited}, change started ${rv.change_started} after ${rv.started}`);

  // Done: the final step says how the run ended, not "active 0.0 s" for ever.
  await byId('ack-Hand_over').click();
  await page.waitForFunction(() => document.getElementById('run-state').textContent === 'complete', null, { timeout: T });
  await until('the final step says the run is complete', async () =>
    (await page.locator('svg.grafcet [data-testid="step-Grade_B"] .timer').textContent()) === 'run complete', 5000);

  // Keyboard: a step can be focused, and Enter on the macro step opens its inside.
  await page.locator('#follow').uncheck();
  const macro = page.locator('svg.grafcet [data-testid="step-Change"]');
  await macro.focus();
  assert.equal(await page.evaluate(() => document.activeElement.dataset.testid), 'step-Change');
  await page.keyboard.press('Enter');
  await until('Enter opens the macro step', async () => (await page.locator('svg.grafcet').getAttribute('data-level')) === 'Change', 5000);
  assert.deepEqual(errors, []);
});
