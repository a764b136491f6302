// What the browser tests share: a real `gradeflow serve` with a records store (access control
// on), users made with `gradeflow users add`, an API key for the test's own REST reads, and
// logging in on the page.

import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import net from 'node:net';
import { createRequire } from 'node:module';

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/// Waits until `pred()` (async) holds, polling every 100 ms for up to `ms`; fails the test
/// naming `what` otherwise.
export async function until(what, pred, ms = 30000) {
  const end = Date.now() + ms;
  while (Date.now() < end) {
    if (await pred()) return;
    await sleep(100);
  }
  throw new Error(`timed out: ${what}`);
}

export function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.on('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

/// A records store in a fresh folder with the given users ({name: role}); each user's password
/// is `${name}-password`. With `library`, its charts are approved (signed by an engineer made
/// for it), so that they may be started. Returns {db, dir, key} (key: an admin API key for the
/// test's reads).
export function makeStore(gradeflow, users, library = null) {
  if (library) users = { ...users, approver: 'engineer' };
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'gf-store-'));
  const db = path.join(dir, 'records.db');
  for (const [name, role] of Object.entries(users)) {
    const pw = path.join(dir, `${name}.pw`);
    fs.writeFileSync(pw, `${name}-password\n`, { mode: 0o600 });
    execFileSync(gradeflow, ['users', 'add', name, '--role', role, '--store', db, '--password-file', pw],
      { stdio: ['ignore', 'pipe', 'pipe'] });
  }
  if (library) {
    execFileSync(gradeflow, ['approve', '--library', library, '--user', 'approver', '--password-file',
      path.join(dir, 'approver.pw'), '--store', db], { stdio: ['ignore', 'pipe', 'pipe'] });
  }
  const key = execFileSync(gradeflow, ['users', 'key', 'add', '--name', 'browser-test', '--role', 'admin', '--store', db],
    { stdio: ['ignore', 'pipe', 'pipe'] }).toString().trim().split('\n').pop().trim();
  return { db, dir, key };
}

/// Starts `gradeflow serve` (with `--store` when given) and waits until it answers.
/// `extra`: more `serve` options (e.g. another plant configuration and DCS).
export async function startServer(gradeflow, src, port, library, { store = null, speed = 4, extra = [] } = {}) {
  const args = ['serve', '--plant', 'quadtank', '--library', library, '--bind', '127.0.0.1',
    '--port', String(port), '--speed', String(speed), '--static', path.join(src, 'web', 'static'), ...extra];
  if (store) args.push('--store', store);
  const proc = spawn(gradeflow, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  proc.stdout.on('data', (d) => (out += d));
  proc.stderr.on('data', (d) => (out += d));
  proc.exited = new Promise((r) => proc.on('exit', (code) => r(code)));
  const deadline = Date.now() + 20000;
  for (;;) {
    if (proc.exitCode !== null) throw new Error(`gradeflow serve exited (${proc.exitCode}):\n${out}`);
    try {
      const r = await fetch(`http://127.0.0.1:${port}/api/v1/openapi.json`);
      if (r.ok) break;
    } catch {
      // not up yet
    }
    if (Date.now() > deadline) {
      proc.kill('SIGKILL');
      throw new Error(`gradeflow serve did not answer on port ${port}:\n${out}`);
    }
    await sleep(100);
  }
  proc.output = () => out;
  return proc;
}

export async function stopServer(proc) {
  if (!proc || proc.exitCode !== null) return;
  proc.kill('SIGTERM');
  const code = await Promise.race([proc.exited, sleep(5000).then(() => 'timeout')]);
  if (code === 'timeout') {
    proc.kill('SIGKILL');
    await proc.exited;
  }
}

/// Debian's Chromium, headless, through playwright-core (resolved from web/package.json).
export async function launchChromium(src) {
  const require = createRequire(path.join(src, 'web', 'package.json'));
  const { chromium } = require('playwright-core');
  return chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true, args: ['--no-sandbox', '--disable-gpu'],
  });
}

/// GET of the REST API with an API key; resolves to the parsed JSON.
export async function apiGet(port, key, p) {
  const r = await fetch(`http://127.0.0.1:${port}/api/v1${p}`, { headers: { Authorization: `Bearer ${key}` } });
  return r.json();
}

/// Logs in on the page (it is sent to the login page first) and waits for the live page.
export async function loginOnPage(page, port, user, { password = `${user}-password`, timeout = 20000 } = {}) {
  if (!/\/login\.html/.test(page.url())) await page.goto(`http://127.0.0.1:${port}/`);
  await page.waitForURL(/\/login\.html/, { timeout });
  await page.getByTestId('login-user').fill(user);
  await page.getByTestId('login-password').fill(password);
  await page.getByTestId('login-submit').click();
  await page.waitForURL((u) => !/login\.html/.test(u.pathname), { timeout });
  await page.waitForFunction(() => document.getElementById('connection').textContent === 'live', null, { timeout });
}

/// Starts a library chart from the page: the mode chosen (when given), Start, and the start
/// confirmed in its dialog. Returns the dialog's text (what it said before the start).
export async function startOnPage(page, chart, { mode = null, timeout = 20000 } = {}) {
  if (mode) await page.getByTestId(`start-mode-${chart}`).selectOption(mode);
  await page.getByTestId(`start-${chart}`).click();
  await page.getByTestId('start-confirm').waitFor({ timeout });
  const said = await page.getByTestId('dialog').textContent();
  await page.locator('#dialog-ok').click();
  return said;
}

/// What most browser tests begin with: a records store with `users` and the library approved, a
/// `gradeflow serve` at grade A (`speed`, `extra` options), Chromium with one page of
/// `viewport` that collects page errors, all torn down after the test `t`. `restart()` starts
/// the server again on the same port and store. Returns {library, store, port, server, browser,
/// page, errors, api, restart}; `server` is the running one.
export async function openSession(t, src, gradeflow, { users = { otto: 'operator' }, speed = 10, extra = ['--grade', 'A'],
  viewport = { width: 1600, height: 1200 } } = {}) {
  const library = path.join(src, 'library', 'quadtank');
  const store = makeStore(gradeflow, users, library);
  const port = await freePort();
  const s = { library, store, port, server: null, browser: null, page: null, errors: [] };
  s.restart = async () => {
    s.server = await startServer(gradeflow, src, port, library, { store: store.db, speed, extra });
    return s.server;
  };
  t.after(async () => {
    if (s.browser) await s.browser.close().catch(() => {});
    await stopServer(s.server).catch(() => {});
    fs.rmSync(store.dir, { recursive: true, force: true });
  });
  await s.restart();
  s.browser = await launchChromium(src);
  s.page = await s.browser.newPage({ viewport });
  s.page.on('pageerror', (e) => s.errors.push(e.stack || e.message));
  s.api = (p) => apiGet(port, store.key, p);
  return s;
}
