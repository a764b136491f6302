// Browser test of the access control (docs/security.md) against a real `gradeflow serve` with
// a records store, in Debian's Chromium: a wrong password shows the server's error on the
// login page; a viewer sees every control it may not use disabled, with the reason; an
// operator acknowledges a request, and the audit trail names the operator.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { freePort, makeStore, startServer, stopServer, apiGet, loginOnPage, launchChromium, startOnPage } from './harness.mjs';

const src = process.env.GRADEFLOW_SOURCE;
const GRADEFLOW = process.env.GRADEFLOW;
const ARTIFACTS = process.env.ARTIFACTS || fs.mkdtempSync(path.join(os.tmpdir(), 'gf-shots-'));

test('roles in the browser: login, viewer, operator', { timeout: 120000 }, async (t) => {
  const library = fs.mkdtempSync(path.join(os.tmpdir(), 'gf-library-'));
  fs.copyFileSync(path.join(src, 'examples', 'quadtank-a-to-b.xml'), path.join(library, 'A-B.xml'));
  const store = makeStore(GRADEFLOW, { vera: 'viewer', otto: 'operator' }, library);
  const port = await freePort();
  const server = await startServer(GRADEFLOW, src, port, library, { store: store.db, speed: 4 });
  let browser = null;
  t.after(async () => {
    if (browser) await browser.close().catch(() => {});
    await stopServer(server).catch(() => {});
    fs.rmSync(library, { recursive: true, force: true });
    fs.rmSync(store.dir, { recursive: true, force: true });
  });
  assert.match(server.output(), /access control on/);
  browser = await launchChromium(src);
  const errors = [];
  const page = await browser.newPage({ viewport: { width: 1600, height: 1200 } });
  page.on('pageerror', (e) => errors.push(e.stack || e.message));
  const T = 20000;
  const byId = (id) => page.getByTestId(id);
  const shot = (name) => page.screenshot({ path: path.join(ARTIFACTS, `access-${name}.png`), fullPage: true });

  // Not logged in: the page sends the browser to the login page; a wrong password is refused
  // with the server's words.
  await page.goto(`http://127.0.0.1:${port}/`);
  await page.waitForURL(/\/login\.html/, { timeout: T });
  await byId('login-user').fill('vera');
  await byId('login-password').fill('not-her-password');
  await byId('login-submit').click();
  await byId('login-error').waitFor({ state: 'visible', timeout: T });
  assert.match(await byId('login-error').textContent(), /wrong user name or password/);
  assert.match(page.url(), /login\.html/);
  await shot('bad-login');

  // The viewer: everything shows, no control works, and each says why.
  await loginOnPage(page, port, 'vera');
  assert.equal(await byId('user').textContent(), 'vera (viewer)');
  const start = byId('start-A-B');
  await start.waitFor({ timeout: T });
  assert.equal(await start.isDisabled(), true, 'a viewer cannot start a grade change');
  assert.equal(await start.getAttribute('title'), 'starting a grade change needs the operator role; you are viewer');
  assert.equal(await page.locator('button[data-cmd="hold"]').getAttribute('title'),
    'holding a run needs the operator role; you are viewer');
  assert.equal(await byId('fp-toggle-LC1').isDisabled(), true, 'a viewer cannot switch a loop');
  assert.match(await byId('fp-toggle-LC1').getAttribute('title'), /changing a loop needs the operator role/);
  assert.equal(await byId('role-note').isVisible(), true);
  assert.match(await byId('role-note').textContent(), /Signed in as vera \(role viewer\)/);
  assert.match(await byId('faceplates').textContent(), /LC1/);
  await shot('viewer');
  // Even a request made by hand from the page is refused by the server.
  const forced = await page.evaluate(async () => {
    const { post } = await import('/js/api.js');
    return post('/runs', { chart: 'A-B', mode: 'semi' });
  });
  assert.equal(forced.status, 403);
  await byId('logout').click();
  await page.waitForURL(/\/login\.html/, { timeout: T });

  // The operator starts A→B semi-automatic and acknowledges the first request.
  await loginOnPage(page, port, 'otto');
  await page.waitForSelector('[data-testid="start-A-B"]:not([disabled])', { timeout: T });
  assert.equal(await byId('role-note').isVisible(), true, 'an operator may not force steps');
  assert.match(await byId('role-note').textContent(), /forcing a step needs the engineer role; you are operator/);
  await startOnPage(page, 'A-B', { mode: 'semi' });
  await page.waitForFunction(() => document.getElementById('run-state').textContent === 'running', null, { timeout: T });
  const ack = byId('ack-start_change');
  await ack.waitFor({ timeout: T });
  assert.equal(await ack.isDisabled(), false);
  await ack.click();
  await page.waitForSelector('svg.grafcet [data-testid="step-Change_enter"].active', { timeout: T });
  await shot('operator-acknowledged');

  // The audit trail: the refused start by vera, the acknowledgement by otto.
  const audit = await apiGet(port, store.key, '/audit?limit=1000');
  const entries = audit.entries || [];
  assert.ok(entries.some((e) => e.user === 'vera' && e.action === 'run.start' && e.result === 'refused' && e.status === 403),
    `vera's refused start is audited: ${JSON.stringify(entries.slice(-10))}`);
  assert.ok(entries.some((e) => e.user === 'otto' && e.action === 'command' && e.what && e.what.cmd === 'acknowledge' &&
    e.result === 'accepted'), 'otto\'s acknowledgement is audited');
  assert.ok(entries.some((e) => e.action === 'login' && e.result === 'refused' && e.target === 'vera'),
    'the wrong password is audited');
  assert.deepEqual(errors, [], 'no script errors on the page');
});
