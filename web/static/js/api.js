// REST calls (docs/api.md). Every call resolves to {ok, status, body}; it never throws, so a
// refused command shows its message instead of breaking the page.

export const USER = 'operator';

export async function call(method, path, body) {
  const init = { method, headers: {} };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  try {
    const r = await fetch(`/api/v1${path}`, init);
    let data = null;
    const type = r.headers.get('Content-Type') || '';
    if (type.includes('json')) data = await r.json().catch(() => null);
    else data = await r.text().catch(() => null);
    return { ok: r.ok, status: r.status, body: data };
  } catch (e) {
    return { ok: false, status: 0, body: { error: `no answer from the server (${e.message})` } };
  }
}

export const get = (path) => call('GET', path);
export const post = (path, body) => call('POST', path, body);
export const put = (path, body) => call('PUT', path, body);

/// Sends a run command; `extra` are the command's fields (docs/commands.md).
export function command(runId, cmd, extra = {}) {
  return post(`/runs/${encodeURIComponent(runId)}/commands`, { cmd, user: USER, ...extra });
}

export function errorText(res) {
  if (!res) return '';
  const b = res.body;
  if (b && typeof b === 'object' && b.error) return `${b.error}`;
  if (typeof b === 'string' && b) return `${res.status}: ${b.slice(0, 200)}`;
  return `request failed (${res.status})`;
}
