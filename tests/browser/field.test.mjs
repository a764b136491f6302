// Browser test of the operator page with the plant behind Modbus TCP (docs/io.md, "The live
// server"): `gradeflow simulate --modbus-listen` is the device, `gradeflow serve --io modbus` the
// server, in Debian's Chromium. The page shows the plant at grade A and the loops read from the
// device; an operator starts A-B; the device stops answering (SIGSTOP): the page lists the one
// connection alarm; the device comes back and the change completes at grade B.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { freePort, makeStore, startServer, stopServer, apiGet, loginOnPage, launchChromium, sleep, until, startOnPage } from './harness.mjs';

const src = process.env.GRADEFLOW_SOURCE;
const GRADEFLOW = process.env.GRADEFLOW;
const ARTIFACTS = process.env.ARTIFACTS || fs.mkdtempSync(path.join(os.tmpdir(), 'gf-shots-'));

/// The simulated quadruple tank as a Modbus device; resolves to {proc, port}.
async function startDevice(speed) {
  const proc = spawn(GRADEFLOW, ['simulate', '--plant', 'quadtank', '--grade', 'A', '--until', '100000',
    '--speedup', String(speed), '--modbus-listen', '127.0.0.1:0', '--map', path.join(src, 'examples', 'io', 'quadtank-device.json')],
  { stdio: ['ignore', 'ignore', 'pipe'] });
  let err = '';
  proc.stderr.on('data', (d) => (err += d));
  proc.exited = new Promise((r) => proc.on('exit', (code) => r(code)));
  const deadline = Date.now() + 20000;
  for (;;) {
    const m = /Modbus TCP device on 127\.0\.0\.1:(\d+)/.exec(err);
    if (m) return { proc, port: Number(m[1]) };
    if (proc.exitCode !== null || Date.now() > deadline) throw new Error(`the device did not start:\n${err}`);
    await sleep(50);
  }
}

test('the operator page with the plant behind Modbus TCP', { timeout: 180000 }, async (t) => {
  const speed = 10;
  const device = await startDevice(speed);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'gf-field-'));
  const map = JSON.parse(fs.readFileSync(path.join(src, 'examples', 'io', 'quadtank-client.json'), 'utf8'));
  map.device.port = device.port;
  const mapFile = path.join(dir, 'client.json');
  fs.writeFileSync(mapFile, JSON.stringify(map));
  const library = path.join(src, 'library', 'quadtank');
  const store = makeStore(GRADEFLOW, { otto: 'operator' }, library);
  const port = await freePort();
  const server = await startServer(GRADEFLOW, src, port, library, {
    store: store.db, speed, extra: ['--io', 'modbus', '--map', mapFile],
  });
  let browser = null;
  t.after(async () => {
    if (browser) await browser.close().catch(() => {});
    await stopServer(server).catch(() => {});
    device.proc.kill('SIGCONT');
    device.proc.kill('SIGTERM');
    await device.proc.exited;
    fs.rmSync(dir, { recursive: true, force: true });
    fs.rmSync(store.dir, { recursive: true, force: true });
  });
  browser = await launchChromium(src);
  const errors = [];
  const page = await browser.newPage({ viewport: { width: 1600, height: 1200 } });
  page.on('pageerror', (e) => errors.push(e.stack || e.message));
  const T = 20000;
  const byId = (id) => page.getByTestId(id);
  const text = async (id) => (await byId(id).textContent()).trim();

  await loginOnPage(page, port, 'otto');
  // The plant as the device has it: grade A, the loops' set points and levels.
  await page.waitForSelector('[data-testid="start-A-B"]:not([disabled])', { timeout: T });
  assert.match(await byId('grade').textContent(), /at grade A/);
  await byId('faceplate-LC1').waitFor({ timeout: T });
  await byId('faceplate-LC2').waitFor({ timeout: T });
  await until('LC1 SP 7 and PV 7 from the device', async () =>
    Math.abs(Number(await text('fp-sp-LC1')) - 7) < 1e-6 && Math.abs(Number(await text('fp-pv-LC1')) - 7) < 0.05);
  const plant = await apiGet(port, store.key, '/plant');
  assert.equal(plant.field.connected, true);

  // A-B from the page.
  await startOnPage(page, 'A-B');
  await page.waitForFunction(() => document.getElementById('run-state').textContent === 'running', null, { timeout: T });

  // The device stops answering: one alarm says so.
  device.proc.kill('SIGSTOP');
  await until('the connection alarm on the page', async () =>
    /no connection to the device \(modbus 127\.0\.0\.1:\d+\)/.test(await byId('alarms').textContent()), 20000);
  await sleep(1500);
  const active = (await apiGet(port, store.key, '/alarms')).alarms.filter((a) => a.active);
  assert.deepEqual(active.map((a) => a.kind), ['io'], 'one connection alarm: no alarm per tag, no deviation of a bad level');
  await page.screenshot({ path: path.join(ARTIFACTS, 'field-device-lost.png'), fullPage: true });
  device.proc.kill('SIGCONT');

  // Back: the change completes and the plant is at grade B.
  await page.waitForFunction(() => document.getElementById('run-state').textContent === 'complete', null, { timeout: 90000 });
  await until('at grade B', async () => /at grade B/.test(await byId('grade').textContent()), 90000);
  const after = await apiGet(port, store.key, '/plant');
  assert.equal(after.field.connected, true);
  assert.equal(after.field.refused_writes, 0);
  await page.screenshot({ path: path.join(ARTIFACTS, 'field-complete.png'), fullPage: true });
  assert.deepEqual(errors, [], 'no script errors on the page');
});
