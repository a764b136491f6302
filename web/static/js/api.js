// REST calls (docs/api.md). Every call resolves to {ok, status, body}; it never throws, so a
// refused command shows its message instead of breaking the page.
//
// Access control (docs/security.md): the session cookie goes with every request by itself;
// every state-changing request also carries the session's CSRF token (X-CSRF-Token). When the
// server answers 401 (no session, or it has ended) the page goes to the login page.

/// Who is logged in (GET /api/v1/session); `permissions` is the role matrix for this user.
export const session = {
  access_control: false, user: '', role: 'admin', via: 'open', csrf: '', permissions: {},
};

/// The user name sent with commands (informational: with access control the server uses the
/// logged-in user).
export let USER = 'operator';

let leaving = false;
function toLogin() {
  if (leaving || typeof location === 'undefined') return;
  leaving = true;
  location.assign('/login.html');
}

export async function call(method, path, body) {
  const init = { method, headers: {}, credentials: 'same-origin' };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  if (method !== 'GET' && method !== 'HEAD' && session.csrf) init.headers['X-CSRF-Token'] = session.csrf;
  try {
    const r = await fetch(`/api/v1${path}`, init);
    let data = null;
    const type = r.headers.get('Content-Type') || '';
    if (type.includes('json')) data = await r.json().catch(() => null);
    else data = await r.text().catch(() => null);
    if (r.status === 401 && session.access_control && path !== '/session') toLogin();
    return { ok: r.ok, status: r.status, body: data };
  } catch (e) {
    return { ok: false, status: 0, body: { error: `no answer from the server (${e.message})` } };
  }
}

export const get = (path) => call('GET', path);
export const post = (path, body) => call('POST', path, body);
export const put = (path, body) => call('PUT', path, body);
export const del = (path, body) => call('DELETE', path, body);

/// Reads who is logged in. Without a session (401) the page goes to the login page and this
/// resolves to false.
export async function loadSession() {
  const r = await get('/session');
  if (r.status === 401) {
    session.access_control = true;
    toLogin();
    return false;
  }
  if (r.ok && r.body) {
    Object.assign(session, r.body);
    USER = session.user || 'operator';
  }
  return true;
}

/// Logs out and goes to the login page.
export async function logout() {
  await call('DELETE', '/session');
  session.csrf = '';
  toLogin();
}

/// Whether the logged-in role may perform an action of the role matrix ("command.hold", ...).
export function can(action) {
  const p = session.permissions && session.permissions[action];
  return !p || p.allowed !== false;
}

/// Why not, in words ("forcing a step needs the engineer role; you are operator"), or ''.
export function refusal(action) {
  const p = session.permissions && session.permissions[action];
  return p && p.allowed === false ? p.refusal || `${action} is not allowed for your role` : '';
}

/// Whether an action needs a reason / the password re-entered (with access control).
export function needsReason(action) {
  const p = session.permissions && session.permissions[action];
  return !!(session.access_control && p && p.reason);
}
export function needsSignature(action) {
  const p = session.permissions && session.permissions[action];
  return !!(session.access_control && p && p.signature);
}

/// Sends a run command; `extra` are the command's fields (docs/commands.md).
export function command(runId, cmd, extra = {}) {
  return post(`/runs/${encodeURIComponent(runId)}/commands`, { cmd, user: USER, ...extra });
}

/// Who holds a tag, as an operator reads it: a claimant "chart:r1" is "grade change r1 (its
/// chart's name)", a user is named as such. `runs`: the runs the page knows.
export function ownerText(owner, runs = []) {
  if (!owner) return 'a running grade change';
  const m = /^chart:(.+)$/.exec(owner);
  if (m) {
    const r = runs.find((x) => x.id === m[1]);
    return r ? `grade change ${m[1]} (${r.name || r.chart})` : `grade change ${m[1]}`;
  }
  return owner.startsWith('operator:') || owner.startsWith('user:') ? owner.replace(/^[^:]+:/, '') : owner;
}

export function errorText(res) {
  if (!res) return '';
  const b = res.body;
  if (b && typeof b === 'object' && b.error) return `${b.error}`;
  if (typeof b === 'string' && b) return `${res.status}: ${b.slice(0, 200)}`;
  return `request failed (${res.status})`;
}
