// The records page: the audit trail (filter, verify the chain, export CSV), the run history
// with each run's events, and the approvals of the library's charts (approve and revoke with
// an electronic signature). docs/api.md, "Records", describes the routes it calls.

import * as api from './js/api.js';
import { $, h } from './js/dom.js';

/// Unix seconds → "2026-12-13 05:31:02" (UTC), '—' for none.
export function utc(t) {
  if (typeof t !== 'number' || !Number.isFinite(t) || t === 0) return '—';
  return new Date(t * 1000).toISOString().replace('T', ' ').slice(0, 19);
}
/// A datetime-local value read as UTC → Unix seconds (undefined when empty or bad).
export function fromUtcInput(v) {
  if (!v) return undefined;
  const ms = Date.parse(v.length === 16 ? `${v}:00Z` : `${v}Z`);
  return Number.isFinite(ms) ? ms / 1000 : undefined;
}
const compact = (v) => (v === null || v === undefined ? '' : typeof v === 'string' ? v : JSON.stringify(v));
const short = (s, n = 140) => (s.length > n ? `${s.slice(0, n - 1)}…` : s);

// ---- Requests: reads through the operator page's helper (js/api.js); the signatures carry
// the session's CSRF token (GET /api/v1/session) when the server has access control on. ----

let session = { access_control: false, user: '', role: 'admin', via: 'open', csrf: '' };

async function get(path) {
  return api.get(path);
}

async function post(path, body) {
  const headers = { 'Content-Type': 'application/json' };
  if (session.csrf) headers['X-CSRF-Token'] = session.csrf;
  try {
    const r = await fetch(`/api/v1${path}`, { method: 'POST', headers, body: JSON.stringify(body) });
    const type = r.headers.get('Content-Type') || '';
    const data = type.includes('json') ? await r.json().catch(() => null) : await r.text().catch(() => null);
    return { ok: r.ok, status: r.status, body: data };
  } catch (e) {
    return { ok: false, status: 0, body: { error: `no answer from the server (${e.message})` } };
  }
}

function show(el, text) {
  el.textContent = text || '';
  el.hidden = !text;
}

function recordsOff(res) {
  const text = api.errorText(res);
  if (res.status === 404 && text.startsWith('records are off')) {
    show($('banner'), `${text}. The audit trail, the run history and the approvals are kept only by a server with a records database.`);
    return true;
  }
  if (res.status === 401) {
    show($('banner'), 'Not signed in (or the session ended): sign in on the operator page, then come back.');
    return true;
  }
  return false;
}

// ---- Tabs ---------------------------------------------------------------------------------

const loaded = new Set();

function selectTab(name) {
  for (const b of document.querySelectorAll('[role="tab"]')) {
    const on = b.dataset.tab === name;
    b.setAttribute('aria-selected', on ? 'true' : 'false');
    $(`panel-${b.dataset.tab}`).hidden = !on;
  }
  if (location.hash !== `#${name}`) history.replaceState(null, '', `#${name}`);
  if (!loaded.has(name)) {
    loaded.add(name);
    ({ audit: loadAudit, runs: loadRuns, approvals: loadApprovals })[name]();
  }
}

// ---- Audit trail --------------------------------------------------------------------------

let auditOldest = 0; // seq of the oldest row shown (for "Older entries")

function auditQuery() {
  const f = new FormData($('audit-filter'));
  const q = new URLSearchParams();
  for (const k of ['user', 'action', 'target', 'result']) {
    const v = String(f.get(k) || '').trim();
    if (v) q.set(k, v);
  }
  const since = fromUtcInput(String(f.get('since') || ''));
  const until = fromUtcInput(String(f.get('until') || ''));
  if (since !== undefined) q.set('since', String(since));
  if (until !== undefined) q.set('until', String(until));
  return q;
}

function auditRow(e) {
  let change = '';
  if (e.old_value !== null || e.new_value !== null) change = `${compact(e.old_value)} → ${compact(e.new_value)}`;
  else if (e.what !== null && e.what !== undefined) change = compact(e.what);
  const refused = e.result === 'refused';
  return h('tr', { class: refused ? 'refused' : '', 'data-seq': String(e.seq), 'data-result': e.result },
    h('td', { text: String(e.seq) }),
    h('td', { class: 'time', text: utc(e.time), title: `${e.time}` }),
    h('td', { text: e.user || '—' }),
    h('td', { text: e.role || '' }),
    h('td', { text: e.client || '' }),
    h('td', { text: e.action }),
    h('td', { text: e.target || '' }),
    h('td', { class: 'json', text: short(change), title: change.length > 140 ? change : null }),
    h('td', { text: e.reason || '' }),
    h('td', { class: 'result', text: `${e.result}${e.status && e.status !== 200 ? ` (${e.status})` : ''}` }),
    h('td', { text: e.message || '' }));
}

async function loadAudit(older = false) {
  const q = auditQuery();
  $('audit-csv').href = `/api/v1/audit.csv${q.toString() ? `?${q}` : ''}`;
  const limit = Number(new FormData($('audit-filter')).get('limit')) || 500;
  q.set('order', 'desc');
  q.set('limit', String(limit));
  if (older && auditOldest > 1) q.set('before', String(auditOldest));
  const res = await get(`/audit?${q}`);
  const body = $('audit-rows');
  if (!older) body.replaceChildren();
  if (!res.ok) {
    if (!recordsOff(res)) show($('audit-message'), api.errorText(res));
    $('audit-older').hidden = true;
    return;
  }
  show($('audit-message'), '');
  const entries = res.body.entries || [];
  for (const e of entries) body.append(auditRow(e));
  if (entries.length) auditOldest = entries[entries.length - 1].seq;
  if (!older && !entries.length) body.append(h('tr', {}, h('td', { colspan: '11', class: 'empty', text: 'no entries' })));
  $('audit-older').hidden = entries.length < limit || auditOldest <= 1;
}

async function verify() {
  const b = $('verify');
  b.disabled = true;
  const report = $('verify-report');
  report.classList.remove('broken');
  show(report, 'checking the chain…');
  const res = await get('/audit/verify');
  b.disabled = false;
  if (!res.ok) {
    if (!recordsOff(res)) show(report, api.errorText(res));
    return;
  }
  const v = res.body;
  report.classList.toggle('broken', !v.ok);
  report.dataset.ok = v.ok ? 'true' : 'false';
  show(report, v.ok ? `Audit trail verified: ${v.message}` : `CHAIN BROKEN${v.first_bad ? ` at entry ${v.first_bad}` : ''}: ${v.message}`);
}

// ---- Runs ---------------------------------------------------------------------------------

let selectedRun = '';

async function loadRuns() {
  const res = await get('/records/runs?limit=500');
  const body = $('run-rows');
  body.replaceChildren();
  if (!res.ok) {
    if (!recordsOff(res)) show($('runs-message'), api.errorText(res));
    return;
  }
  show($('runs-message'), '');
  const runs = res.body.runs || [];
  if (!runs.length) body.append(h('tr', {}, h('td', { colspan: '8', class: 'empty', text: 'no recorded runs' })));
  for (const r of runs) {
    const tr = h('tr', { 'data-run': r.id, class: r.id === selectedRun ? 'selected' : '', tabindex: '0', onclick: () => openRun(r) },
      h('td', { text: r.id }),
      h('td', { text: r.chart, title: r.chart_hash ? `content hash ${r.chart_hash}` : null }),
      h('td', { text: `${r.from || '?'} → ${r.to || '?'}` }),
      h('td', { text: r.mode }),
      h('td', { text: r.user || '—' }),
      h('td', { class: 'time', text: utc(r.started) }),
      h('td', { class: 'time', text: r.ended === null ? 'unfinished' : utc(r.ended) }),
      h('td', { text: r.final_state || '—' }));
    tr.addEventListener('keydown', (ev) => { if (ev.key === 'Enter') openRun(r); });
    body.append(tr);
  }
}

function eventDetail(e) {
  const rest = {};
  for (const [k, v] of Object.entries(e)) if (!['seq', 'run', 'wall', 't', 'type'].includes(k)) rest[k] = v;
  return Object.entries(rest).map(([k, v]) => `${k}=${compact(v)}`).join(' ');
}

async function openRun(r) {
  selectedRun = r.id;
  for (const tr of $('run-rows').children) tr.classList.toggle('selected', tr.dataset.run === r.id);
  const id = encodeURIComponent(r.id);
  $('run-detail').hidden = false;
  $('run-detail-title').textContent = `Run ${r.id}: ${r.chart} (${r.from || '?'} → ${r.to || '?'}), ${r.final_state || 'unfinished'}`;
  $('run-events-csv').href = `/api/v1/records/runs/${id}/events.csv`;
  $('run-events-csv').setAttribute('download', `run-${r.id}-events.csv`);
  $('run-trend-csv').href = `/api/v1/records/runs/${id}/trend.csv`;
  $('run-trend-csv').setAttribute('download', `run-${r.id}-trend.csv`);
  const body = $('run-event-rows');
  body.replaceChildren(h('tr', {}, h('td', { colspan: '5', class: 'empty', text: 'loading…' })));
  const res = await get(`/records/runs/${id}/events?limit=10000`);
  body.replaceChildren();
  if (!res.ok) {
    body.append(h('tr', {}, h('td', { colspan: '5', text: api.errorText(res) })));
    return;
  }
  const events = res.body.events || [];
  if (!events.length) body.append(h('tr', {}, h('td', { colspan: '5', class: 'empty', text: 'no events recorded' })));
  for (const e of events) {
    const detail = eventDetail(e);
    body.append(h('tr', {},
      h('td', { text: String(e.seq) }),
      h('td', { class: 'time', text: utc(e.wall) }),
      h('td', { text: typeof e.t === 'number' ? e.t.toFixed(2) : '' }),
      h('td', { text: e.type || '' }),
      h('td', { class: 'json', text: short(detail, 200), title: detail.length > 200 ? detail : null })));
  }
}

// ---- Approvals ----------------------------------------------------------------------------

const canSign = () => session.via !== 'api-key' && ['engineer', 'admin'].includes(session.role);

function approvalText(a) {
  return `approved by ${a.user}, ${utc(a.time)} UTC: “${a.meaning}”`;
}

async function loadApprovals() {
  const res = await get('/library/approvals');
  const body = $('approval-rows');
  const hist = $('approval-history-rows');
  body.replaceChildren();
  hist.replaceChildren();
  if (!res.ok) {
    if (!recordsOff(res)) show($('approvals-message'), api.errorText(res));
    return;
  }
  const signHint = session.access_control
    ? (canSign() ? null : `signing needs the engineer role; you are ${session.role}`)
    : 'signing needs a signed-in user (the server runs without access control)';
  for (const c of res.body.charts || []) {
    const a = c.approval;
    const state = a
      ? h('span', { class: 'approval-state approved', text: approvalText(a) })
      : h('span', { class: 'approval-state none', text: 'not approved' });
    const action = a
      ? h('button', { type: 'button', 'data-action': 'revoke', disabled: !!signHint, title: signHint, onclick: () => sign(c, false) }, 'Revoke…')
      : h('button', { type: 'button', 'data-action': 'approve', class: 'danger', disabled: !!signHint, title: signHint, onclick: () => sign(c, true) }, 'Approve…');
    body.append(h('tr', { 'data-chart': c.id, 'data-approved': a ? 'true' : 'false' },
      h('td', { text: c.id }),
      h('td', { text: c.name || '' }),
      h('td', { text: `${c.from || '?'} → ${c.to || '?'}` }),
      h('td', { class: 'hash', text: c.hash.slice(0, 16), title: c.hash }),
      h('td', {}, state),
      h('td', {}, action)));
  }
  const all = [...(res.body.approvals || [])].reverse();
  if (!all.length) hist.append(h('tr', {}, h('td', { colspan: '6', class: 'empty', text: 'none yet' })));
  for (const a of all) {
    hist.append(h('tr', {},
      h('td', { text: a.chart }),
      h('td', { class: 'hash', text: a.chart_hash.slice(0, 16), title: a.chart_hash }),
      h('td', { text: a.user }),
      h('td', { class: 'time', text: utc(a.time) }),
      h('td', { text: a.meaning }),
      h('td', { text: a.revoked ? 'revoked' : a.in_library ? 'in force' : 'in force (content no longer in the library)' })));
  }
}

/// The signature dialog; resolves once the server accepted it, or the user cancelled.
function sign(chart, approve) {
  const d = $('sign');
  $('sign-title').textContent = approve ? `Approve chart ${chart.id}` : `Revoke the approval of chart ${chart.id}`;
  $('sign-body').textContent = approve
    ? `You sign that the present content of “${chart.name || chart.id}” (${chart.from || '?'} → ${chart.to || '?'}, content hash ${chart.hash.slice(0, 16)}…) may run. A changed file needs a new approval.`
    : `After this, ${chart.id} cannot be started until it is approved again. Runs in progress continue.`;
  $('sign-meaning-label').hidden = !approve;
  $('sign-user').textContent = session.user || '(no user)';
  $('sign-reason').value = '';
  $('sign-reason').placeholder = approve ? 'optional' : 'required';
  $('sign-password').value = '';
  show($('sign-error'), '');
  $('sign-ok').disabled = false;
  $('sign-ok').textContent = approve ? 'Sign and approve' : 'Sign and revoke';
  const form = $('sign-form');
  form.onsubmit = async (ev) => {
    ev.preventDefault();
    const body = { password: $('sign-password').value, reason: $('sign-reason').value };
    if (approve) body.meaning = $('sign-meaning').value;
    if (!body.password) return show($('sign-error'), 'Enter your password: it is your signature.');
    if (!approve && !body.reason.trim()) return show($('sign-error'), 'Give a reason for revoking.');
    if (!body.reason) delete body.reason;
    $('sign-ok').disabled = true;
    show($('sign-error'), 'signing…');
    const res = await post(`/library/${encodeURIComponent(chart.id)}/${approve ? 'approve' : 'revoke'}`, body);
    $('sign-password').value = '';
    $('sign-ok').disabled = false;
    if (!res.ok) return show($('sign-error'), api.errorText(res));
    d.close('ok');
    show($('approvals-message'), '');
    loaded.delete('audit');
    await loadApprovals();
  };
  $('sign-cancel').onclick = () => d.close('cancel');
  d.showModal();
  $('sign-password').focus();
}

// ---- Start --------------------------------------------------------------------------------

async function start() {
  const s = await get('/session');
  if (s.ok && s.body) session = { ...session, ...s.body };
  else if (s.status === 401) recordsOff(s);
  $('who').textContent = session.access_control
    ? `${session.user || session.via} (${session.role})`
    : 'no access control (every request acts as admin)';
  for (const b of document.querySelectorAll('[role="tab"]')) b.addEventListener('click', () => selectTab(b.dataset.tab));
  $('audit-filter').addEventListener('submit', (ev) => {
    ev.preventDefault();
    loadAudit();
  });
  $('audit-clear').addEventListener('click', () => {
    $('audit-filter').reset();
    loadAudit();
  });
  $('audit-older').addEventListener('click', () => loadAudit(true));
  $('verify').addEventListener('click', verify);
  const tab = location.hash.slice(1);
  selectTab(['audit', 'runs', 'approvals'].includes(tab) ? tab : 'audit');
}

window.gradeflowRecords = { reload: () => { loaded.clear(); selectTab(location.hash.slice(1) || 'audit'); } };
start();
