// Browser test of the MPC faceplate (docs/mpc.md "The MPC block", docs/operator-ui.md) against a
// real `gradeflow serve` running the quadruple tank under MPC (DCS quadtank-mpc, thesis-ch4), in
// Debian's Chromium: the faceplate shows the MPC in auto with its outputs, set points and
// predictions; an operator moves a set point and the level follows; the Bode plots of the
// loop come from the server; manual mode with a confirmation, then an output the pump takes;
// a bad entry is refused on the page.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { freePort, makeStore, startServer, stopServer, apiGet, loginOnPage, launchChromium, sleep, until } from './harness.mjs';

const src = process.env.GRADEFLOW_SOURCE;
const GRADEFLOW = process.env.GRADEFLOW;
const ARTIFACTS = process.env.ARTIFACTS || fs.mkdtempSync(path.join(os.tmpdir(), 'gf-shots-'));

test('the MPC faceplate: auto, set point, Bode plots, manual', { timeout: 150000 }, async (t) => {
  const library = fs.mkdtempSync(path.join(os.tmpdir(), 'gf-library-'));
  fs.copyFileSync(path.join(src, 'examples', 'mpc', 'quadtank-mpc-step.xml'), path.join(library, 'quadtank-mpc-step.xml'));
  const store = makeStore(GRADEFLOW, { otto: 'operator' }, library);
  const port = await freePort();
  const server = await startServer(GRADEFLOW, src, port, library, {
    store: store.db, speed: 10, extra: ['--config', 'thesis-ch4', '--dcs', 'quadtank-mpc', '--grade', 'P0'],
  });
  let browser = null;
  t.after(async () => {
    if (browser) await browser.close().catch(() => {});
    await stopServer(server).catch(() => {});
    fs.rmSync(library, { recursive: true, force: true });
    fs.rmSync(store.dir, { recursive: true, force: true });
  });
  browser = await launchChromium(src);
  const errors = [];
  const page = await browser.newPage({ viewport: { width: 1600, height: 1400 } });
  page.on('pageerror', (e) => errors.push(e.stack || e.message));
  const T = 20000;
  const byId = (id) => page.getByTestId(id);
  const text = async (id) => (await byId(id).textContent()).trim();
  const tag = async (name) => (await apiGet(port, store.key, `/tags/${encodeURIComponent(name)}`)).value;

  await loginOnPage(page, port, 'otto');
  await byId('mpc-faceplate-MPC').waitFor({ timeout: T });
  await until('the faceplate shows AUTO', async () => (await text('mpc-mode-MPC')) === 'AUTO');
  assert.match(await byId('mpc-faceplate-MPC').textContent(), /disturbance observer \(mode 4\), h = 3 s/);
  const y1 = await tag('y1');
  await until('PV y1 shown', async () => Math.abs(Number(await text('mpc-pv-MPC-y1')) - y1) < 0.02);
  assert.ok(Math.abs(Number(await text('mpc-sp-MPC-y1')) - y1) < 0.02, 'the set point starts at the measurement');
  assert.match(await text('mpc-qp-MPC'), /^QP \d+ it\., \d+ µs, \d+ active$/);
  assert.match(await byId('trends').textContent(), /MPC: outputs, set points, predictions/);

  // A set point: the MPC drives level 1 there (0.5 V/cm).
  await byId('mpc-sp-input-MPC-y1').fill(String((y1 + 1).toFixed(3)));
  await byId('mpc-sp-set-MPC-y1').click();
  await until('the set point is written', async () => Math.abs((await tag('MPC.y1_sp')) - (y1 + 1)) < 1e-3);
  await until('y1 rises toward it', async () => (await tag('y1')) > y1 + 0.5, 60000);
  await until('the prediction is at the set point', async () => Math.abs(Number(await text('mpc-pred-MPC-y1')) - (y1 + 1)) < 0.05);

  // The Bode plots of the unconstrained loop.
  await byId('mpc-bode-MPC').click();
  await byId('bode-summary').waitFor({ timeout: T });
  assert.match(await text('bode-summary'), /^stable, largest pole 0\.\d+; S\(1\) = -?0\.000000, -?0\.000000; peak \|S\| \d+\.\d dB/);
  assert.ok(await page.locator('[data-testid="bode-plot"] canvas').count() > 0, 'the plot is drawn');
  await page.screenshot({ path: path.join(ARTIFACTS, 'mpc-faceplate-bode.png'), fullPage: true });
  await byId('bode-close').click();
  assert.equal(await byId('bode').isHidden(), true);

  // A bad entry is refused on the page and nothing is sent.
  await byId('mpc-sp-input-MPC-y2').fill('abc');
  await byId('mpc-sp-set-MPC-y2').click();
  await until('the entry is refused', async () => /enter a number, not 'abc'/.test(await text('mpc-msg-MPC')));

  // Manual, confirmed; the output entry replaces the set point's; the pump takes the output.
  await byId('mpc-toggle-MPC').click();
  await byId('dialog').waitFor({ timeout: T });
  assert.match(await byId('dialog').textContent(), /MPC goes to manual/);
  await page.locator('#dialog-ok').click();
  await until('MAN', async () => (await text('mpc-mode-MPC')) === 'MAN');
  await byId('mpc-out-input-MPC-u1').waitFor({ state: 'visible', timeout: T });
  assert.equal(await byId('mpc-sp-input-MPC-y1').isHidden(), true, 'no set point entry in manual');
  await byId('mpc-out-input-MPC-u1').fill('2.5');
  await byId('mpc-out-set-MPC-u1').click();
  await until('the pump takes the manual output', async () => Math.abs((await tag('u1')) - 2.5) < 1e-9);
  await until('the faceplate shows it', async () => (await text('mpc-out-MPC-u1')) === '2.50');
  await page.screenshot({ path: path.join(ARTIFACTS, 'mpc-faceplate-manual.png'), fullPage: true });

  const audit = (await apiGet(port, store.key, '/audit?limit=1000')).entries || [];
  assert.ok(audit.some((e) => e.user === 'otto' && e.action === 'loop.write' && e.result === 'accepted' &&
    e.new_value && e.new_value['MPC.u1_out'] === 2.5), `otto's manual output is audited: ${JSON.stringify(audit.slice(-3))}`);
  assert.deepEqual(errors, [], 'no script errors on the page');
});
