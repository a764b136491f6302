// Browser test of the records page (web/static/records.html) against a real `gradeflow serve
// --store` (quadruple tank, a library holding the A-to-B chart of examples/, users made with
// `gradeflow users add`), driven by playwright-core in Debian's Chromium, headless:
//   an engineer signs in → the audit trail shows rows (the login) → Verify chain says intact →
//   the approvals list shows A-B not approved → Approve with a wrong password is refused in
//   words and audited (the refused row is highlighted) → with the right one A-B is approved →
//   the approved chart starts, and its run shows in the run history with its events.
//   An operator sees the audit trail refused, naming the engineer role, and cannot sign.
// Screenshots go to $ARTIFACTS. Run by tests/browser/run.sh (ctest browser_operator_ui).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { freePort, sleep, makeStore, startServer, stopServer, launchChromium } from './harness.mjs';

const src = process.env.GRADEFLOW_SOURCE;
const GRADEFLOW = process.env.GRADEFLOW;
const ARTIFACTS = process.env.ARTIFACTS || fs.mkdtempSync(path.join(os.tmpdir(), 'gf-shots-'));
const ENG_PASSWORD = 'eng-password';  // makeStore's `${name}-password`
const OP_PASSWORD = 'op-password';

/// Signs a browser context in (the session cookie lands in the context) and returns the CSRF token.
async function signIn(context, base, user, password) {
  const r = await context.request.post(`${base}/api/v1/session`, { data: { user, password } });
  assert.equal(r.status(), 200, `login of ${user}: ${await r.text()}`);
  return (await r.json()).csrf;
}

test('records page: audit trail, chain check, approvals, run history', { timeout: 150000 }, async (t) => {
  assert.ok(GRADEFLOW && fs.existsSync(GRADEFLOW), `gradeflow binary: ${GRADEFLOW}`);
  const work = fs.mkdtempSync(path.join(os.tmpdir(), 'gf-records-'));
  const library = path.join(work, 'library');
  fs.mkdirSync(library);
  fs.copyFileSync(path.join(src, 'examples', 'quadtank-a-to-b.xml'), path.join(library, 'A-B.xml'));
  const store = makeStore(GRADEFLOW, { eng: 'engineer', op: 'operator' });  // A-B not approved
  const port = await freePort();
  const base = `http://127.0.0.1:${port}`;
  const server = await startServer(GRADEFLOW, src, port, library, { store: store.db, speed: 10 });
  let browser = null;
  t.after(async () => {
    if (browser) await browser.close().catch(() => {});
    await stopServer(server).catch(() => {});
    fs.rmSync(work, { recursive: true, force: true });
    fs.rmSync(store.dir, { recursive: true, force: true });
  });
  browser = await launchChromium(src);
  const T = 20000;
  const errors = [];
  const context = await browser.newContext({ viewport: { width: 1500, height: 1000 } });
  const page = await context.newPage();
  page.on('pageerror', (e) => errors.push(e.stack || e.message));
  let shot = 0;
  const snap = async (p, name) => p.screenshot({ path: path.join(ARTIFACTS, `records-${String(++shot).padStart(2, '0')}-${name}.png`), fullPage: true });
  const byId = (id, p = page) => p.getByTestId(id);

  // The operator page links here.
  const csrf = await signIn(context, base, 'eng', ENG_PASSWORD);
  await page.goto(`${base}/`);
  const link = page.locator('a[href="records.html"], a[href="/records.html"]');
  await link.first().waitFor({ timeout: T });
  assert.equal(await link.first().textContent(), 'Records');

  // Audit trail: the login is in it, newest first.
  await page.goto(`${base}/records.html`);
  await page.waitForSelector('#audit-rows tr[data-seq]', { timeout: T });
  const firstAction = await page.locator('#audit-rows tr[data-seq] td:nth-child(6)').allTextContents();
  assert.ok(firstAction.includes('login'), `audit actions: ${firstAction.join(', ')}`);
  const seqs = (await page.locator('#audit-rows tr[data-seq]').evaluateAll((rows) => rows.map((r) => Number(r.dataset.seq))));
  assert.deepEqual(seqs, [...seqs].sort((a, b) => b - a), 'newest first');
  assert.match(await byId('who').textContent(), /eng \(engineer\)/);

  // Verify chain.
  await byId('verify').click();
  await page.waitForFunction(() => document.getElementById('verify-report').dataset.ok !== undefined, null, { timeout: T });
  assert.match(await byId('verify-report').textContent(), /^Audit trail verified: \d+ entries, chain intact$/);
  assert.equal(await byId('verify-report').getAttribute('data-ok'), 'true');
  await snap(page, 'audit-verified');

  // Export CSV: the link carries the filters and the server answers RFC 4180 CSV.
  await page.locator('#audit-filter input[name="action"]').fill('login');
  await byId('audit-apply').click();
  await page.waitForFunction(() => document.getElementById('audit-csv').href.includes('action=login'), null, { timeout: T });
  const csvUrl = await byId('audit-csv').getAttribute('href');
  const csv = await context.request.get(`${base}${csvUrl}`);
  assert.equal(csv.status(), 200);
  assert.match(csv.headers()['content-disposition'], /attachment; filename="audit.csv"/);
  const csvText = await csv.text();
  assert.ok(csvText.startsWith('seq,time_utc,time,user,role,client,action,target,'), csvText.slice(0, 100));
  assert.match(csvText, /,login,eng,/);
  await byId('audit-filter').evaluate((f) => f.reset());

  // Approvals: A-B is not approved, and so cannot be started yet.
  await byId('tab-approvals').click();
  const row = page.locator('#approval-rows tr[data-chart="A-B"]');
  await row.waitFor({ timeout: T });
  assert.equal(await row.getAttribute('data-approved'), 'false');
  assert.match(await row.textContent(), /not approved/);
  const refusedStart = await context.request.post(`${base}/api/v1/runs`, {
    data: { chart: 'A-B', mode: 'auto' }, headers: { 'X-CSRF-Token': csrf } });
  assert.equal(refusedStart.status(), 403, `an unapproved chart must not start: ${await refusedStart.text()}`);

  // A wrong password is refused in words; the dialog stays open.
  await row.locator('button[data-action="approve"]').click();
  await byId('sign-dialog').waitFor({ state: 'visible', timeout: T });
  await byId('sign-password').fill('not the password');
  await byId('sign-reason').fill('commissioning');
  await byId('sign-ok').click();
  await page.waitForFunction(() => /refused|wrong/.test(document.getElementById('sign-error').textContent), null, { timeout: T });
  assert.match(await byId('sign-error').textContent(), /password/);
  await snap(page, 'signature-refused');

  // The right one approves A-B.
  await byId('sign-meaning').selectOption('approved for operation');
  await byId('sign-password').fill(ENG_PASSWORD);
  await byId('sign-ok').click();
  await byId('sign-dialog').waitFor({ state: 'hidden', timeout: T });
  await page.waitForSelector('#approval-rows tr[data-chart="A-B"][data-approved="true"]', { timeout: T });
  assert.match(await row.textContent(), /approved by eng, .* UTC: “approved for operation”/);
  assert.match(await byId('approval-history').textContent(), /eng.*approved for operation.*in force/);
  await snap(page, 'approved');

  // The audit trail holds both attempts; the refused one is highlighted.
  await byId('tab-audit').click();
  await page.locator('#audit-filter input[name="action"]').fill('approve');
  await byId('audit-apply').click();
  await page.waitForFunction(() => document.querySelectorAll('#audit-rows tr[data-seq]').length === 2, null, { timeout: T });
  const refusedRow = page.locator('#audit-rows tr[data-result="refused"]');
  assert.equal(await refusedRow.count(), 1);
  assert.equal(await refusedRow.getAttribute('class'), 'refused');
  const bg = await refusedRow.locator('td').first().evaluate((td) => getComputedStyle(td).backgroundColor);
  assert.notEqual(bg, 'rgba(0, 0, 0, 0)', 'a refused entry is highlighted');
  assert.match(await page.locator('#audit-rows tr[data-result="accepted"]').textContent(), /approve.*A-B.*accepted/);
  await snap(page, 'audit-approvals');

  // The approved chart starts; its run is in the history, with its events.
  const started = await context.request.post(`${base}/api/v1/runs`, {
    data: { chart: 'A-B', mode: 'auto' }, headers: { 'X-CSRF-Token': csrf } });
  assert.equal(started.status(), 201, await started.text());
  const runId = (await started.json()).id;
  await byId('tab-runs').click();
  const deadline = Date.now() + T;
  let runRow = page.locator(`#run-rows tr[data-run="${runId}"]`);
  while ((await runRow.count()) === 0) {
    assert.ok(Date.now() < deadline, `run ${runId} did not appear in the run history`);
    await sleep(300);
    await page.evaluate(() => window.gradeflowRecords.reload());
    await byId('tab-runs').click();
    runRow = page.locator(`#run-rows tr[data-run="${runId}"]`);
  }
  assert.match(await runRow.textContent(), /A-B.*A → B.*auto.*eng/);
  await runRow.click();
  await page.waitForSelector('#run-event-rows tr td:nth-child(4)', { timeout: T });
  assert.match(await byId('run-detail').textContent(), new RegExp(`Run ${runId}: A-B`));
  assert.match(await byId('run-events-csv').getAttribute('href'), new RegExp(`/api/v1/records/runs/${runId}/events.csv`));
  await snap(page, 'run-history');

  // An operator: the audit trail is refused, naming the role; signing is not offered.
  const opContext = await browser.newContext({ viewport: { width: 1500, height: 1000 } });
  await signIn(opContext, base, 'op', OP_PASSWORD);
  const op = await opContext.newPage();
  op.on('pageerror', (e) => errors.push(e.stack || e.message));
  await op.goto(`${base}/records.html`);
  await byId('audit-message', op).waitFor({ state: 'visible', timeout: T });
  assert.match(await byId('audit-message', op).textContent(), /needs the engineer role/);
  await byId('tab-approvals', op).click();
  await op.waitForSelector('#approval-rows tr[data-chart="A-B"] button', { timeout: T });
  assert.equal(await op.locator('#approval-rows tr[data-chart="A-B"] button').isDisabled(), true);
  await snap(op, 'operator');

  assert.deepEqual(errors, [], `page errors:\n${errors.join('\n')}`);
});
