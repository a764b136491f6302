// The operator page: wires the live push, the REST calls and the views together.
// docs/operator-ui.md describes what the operator sees; docs/api.md the server it talks to.

import { Live } from './live.js';
import {
  get, post, put, command, errorText, ownerText, USER, session, loadSession, logout, can, refusal, needsReason,
  needsSignature,
} from './api.js';
import { ChartView, formatSeconds, foldable } from './chart.js';
import { Trend } from './trend.js';
import { evaluate, scopeOf } from './condition.js';
import { $, h } from './dom.js';
import { MpcFaceplates } from './mpc.js';

/// Disables a control the logged-in role may not use and says why (its tooltip); `busy` is
/// another reason to disable it (e.g. the command is not valid now), and so is a lost
/// connection (what the control would act on is not current).
function gate(el, action, busy = false) {
  const why = refusal(action);
  el.disabled = busy || !!why || !live.connected;
  if (why) {
    el.title = why;
    el.dataset.denied = action;
  } else if (el.dataset.denied) {
    delete el.dataset.denied;
    el.title = '';
  }
  return el;
}
const num = (v, d = 2) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(d) : '—');

const live = new Live();
const view = new ChartView($('chart-area'));
// (`ask` and `gate` are function declarations of this module.)
const mpc = new MpcFaceplates($('mpc-faceplates'), $('bode'),
  { live, get, put, user: () => USER, errorText, ask: (...a) => ask(...a), gate, needsReason });
const stats = { updates: 0, lastMs: 0, maxMs: 0, times: [] };
window.gradeflow = { live, stats };

let plant = null;
let library = [];
let grades = { grades: [], current: null };
let loops = [];
let blocks = []; // the DCS's controller blocks (MPC)
let trend = null;
let drawings = new Map(); // chart id → drawing (or {error})
let shownChart = null; // chart id drawn
let shownLevel = null; // macro id drawn
let selectedLevel = ''; // chosen by the operator when not following
let predictedAsked = 0; // number of the latest request for the run's predicted tables
let shownFocus = null; // the element last brought into view in the drawing (following)
let shownFolded = false; // the level drawn has its branches that end the run folded
const unfolded = new Set(); // "chart/level" whose folded branches the operator opened
let lastActiveKey = '';
let lastRunKey = '';
let messageTimer = null;
const startModes = new Map(); // chart id → the start mode the operator chose (kept across refreshes)

/// The grade the plant is at: the push's (every snapshot says it), else the last GET /grades.
function currentGrade() {
  return live.currentGrade !== undefined ? live.currentGrade : grades.current;
}

// ---- Static data (reloaded after every reconnection: the server may have restarted) -------

async function loadStatic() {
  const [p, l, g, lp, bl] = await Promise.all([get('/plant'), get('/library'), get('/grades'), get('/loops'),
    get('/blocks')]);
  if (p.ok) plant = p.body;
  if (l.ok) library = l.body.charts || [];
  if (g.ok) grades = g.body;
  if (lp.ok) loops = lp.body.loops || [];
  blocks = bl.ok ? bl.body.blocks || [] : [];
  mpc.set(blocks);
  drawings = new Map();
  shownChart = null;
  buildTrend();
  renderHeader();
  renderLibrary();
  renderFaceplates(true);
  render(true);
}

async function refreshGrades() {
  const g = await get('/grades');
  if (g.ok) {
    grades = g.body;
    renderHeader();
    renderLibrary();
  }
}

// For tests and the console: what the trends show.
Object.defineProperty(window.gradeflow, 'trend', { get: () => trend });

function buildTrend() {
  if (!plant) return;
  const unitOf = (list, name) => (list.find((x) => x.name === name) || {}).unit || '';
  const states = (plant.states || []).map((s) => s.name);
  const inputs = (plant.inputs || []).map((s) => s.name);
  const levelTags = states.map((t, k) => ({ tag: t, hue: k }));
  const pumpTags = inputs.map((t, k) => ({ tag: t, hue: k }));
  for (const lp of loops) {
    const k = states.indexOf(lp.pv_tag);
    levelTags.push({ tag: `${lp.name}.sp`, label: `${lp.name}.sp`, dashed: true, hue: k < 0 ? 0 : k });
    const j = inputs.indexOf(lp.output_input);
    pumpTags.push({ tag: `${lp.name}.ff`, label: `${lp.name}.ff`, dashed: true, hue: j < 0 ? 0 : j });
  }
  const groups = [
    { title: 'Levels and setpoints', unit: unitOf(plant.states || [], states[0]) || 'cm', tags: levelTags },
    { title: 'Pumps and feedforwards', unit: unitOf(plant.inputs || [], inputs[0]) || 'V', tags: pumpTags },
  ];
  // Per controller block: its controlled outputs, their set points (dashed) and what it
  // predicts at the end of its horizon (thin).
  for (const b of blocks) {
    const tags = [];
    b.controlled.forEach((z, k) => {
      tags.push({ tag: `${b.name}.${z.name}_pv`, label: `${b.name}.${z.name}`, hue: k });
      tags.push({ tag: `${b.name}.${z.name}_sp`, label: `${b.name}.${z.name}_sp`, dashed: true, hue: k });
      tags.push({ tag: `${b.name}.${z.name}_pred`, label: `${b.name}.${z.name}_pred`, dashed: true, hue: k + 2 });
    });
    groups.push({ title: `${b.name}: outputs, set points, predictions`, unit: (b.controlled[0] || {}).unit || '', tags });
  }
  trend = new Trend($('trends'), groups, 300);
  const since = Math.max(0, (plant.time || live.time || 0) - 300);
  get(`/trend?since=${since}`).then((r) => {
    if (r.ok && trend) trend.load(r.body);
  });
}

// ---- Messages and dialogs ----------------------------------------------------------------

function message(text, kind = 'warn') {
  const m = $('run-message');
  m.textContent = text;
  m.className = `message ${kind}`;
  m.hidden = !text;
  clearTimeout(messageTimer);
  if (text) messageTimer = setTimeout(() => (m.hidden = true), 10000);
}

/// Asks for confirmation; `reason` shows the reason field (`reasonRequired`: it must not be
/// empty), `password` the password field (an electronic signature). Resolves to
/// {reason, password} or null when cancelled.
// Cancel is a plain button (not the form's first submit button, which Enter in a field would
// press): it closes the dialog as cancelled; Enter confirms, after the required fields.
$('dialog-cancel').addEventListener('click', () => $('dialog').close('cancel'));

function ask(title, body, { reason = false, reasonRequired = false, password = false, ok = 'Confirm' } = {}) {
  const d = $('dialog');
  $('dialog-title').textContent = title;
  const b = $('dialog-body');
  b.textContent = '';
  if (typeof body === 'string') b.append(h('p', { text: body }));
  else b.append(body);
  $('dialog-reason-label').hidden = !reason && !reasonRequired;
  $('dialog-reason').value = '';
  $('dialog-reason').required = reasonRequired;
  $('dialog-password-label').hidden = !password;
  $('dialog-password').value = '';
  $('dialog-password').required = password;
  $('dialog-ok').textContent = ok;
  return new Promise((resolve) => {
    d.onclose = () => {
      const answer = d.returnValue === 'ok'
        ? { reason: $('dialog-reason').value, password: $('dialog-password').value } : null;
      $('dialog-password').value = '';
      resolve(answer);
    };
    d.returnValue = '';
    d.showModal();
  });
}

async function sendCommand(cmd, extra = {}) {
  const run = live.currentRun();
  if (!run) return null;
  if (!live.connected) {
    message(`${cmd}: not sent, the connection to the server is lost`);
    return null;
  }
  const res = await command(run.id, cmd, extra);
  if (res.ok) {
    message('');
    return res;
  }
  const b = res.body || {};
  if (res.status === 409 && b.needs_confirmation) {
    const list = h('table', { class: 'table' },
      h('thead', {}, h('tr', {}, h('th', { text: 'step' }), h('th', { text: 'tag' }),
        h('th', { text: 'value' }), h('th', { text: 'present' }))),
      h('tbody', {}, ...(b.preview || []).map((p) => h('tr', {},
        h('td', { text: p.step }), h('td', { text: p.tag }), h('td', { text: num(p.value, 3) }),
        h('td', { text: num(p.present, 3) })))));
    const body = (b.preview || []).length
      ? h('div', {}, h('p', { text: 'These values will be written when the chart takes over again:' }), list)
      : h('p', { text: 'The chart takes over again; it writes no value now.' });
    const ok = await ask('Leave manual mode?', body, { ok: 'Leave manual' });
    if (ok) return sendCommand(cmd, { ...extra, confirm: true });
    return null;
  }
  message(`${cmd} refused: ${errorText(res)}`);
  return res;
}

// ---- Commands ------------------------------------------------------------------------------

for (const b of document.querySelectorAll('.commands button[data-cmd]')) {
  b.addEventListener('click', async () => {
    const cmd = b.dataset.cmd;
    if (cmd === 'abort') {
      const run = live.currentRun();
      const ok = await ask('Abort the grade change?',
        `Aborting ${run ? run.name || run.chart : 'the run'} runs the abort actions of every active step and ends the run.`,
        { reason: true, reasonRequired: needsReason('command.abort'), ok: 'Abort' });
      if (!ok) return;
      sendCommand('abort', ok.reason ? { reason: ok.reason } : {});
      return;
    }
    if (cmd === 'stop' && needsReason('command.stop')) {
      const run = live.currentRun();
      const ok = await ask('Stop the grade change?',
        `Stopping ${run ? run.name || run.chart : 'the run'} ends it where it is.`,
        { reasonRequired: true, ok: 'Stop' });
      if (!ok) return;
      sendCommand('stop', { reason: ok.reason });
      return;
    }
    sendCommand(cmd);
  });
}

$('mode-chart').addEventListener('change', (e) => {
  e.target.blur();
  sendCommand('mode', { mode: e.target.value }).then(() => render(true));
});
$('follow').addEventListener('change', () => render(true));

/// Engineers: with "set breakpoints" on, a click on a step or transition sets or clears its
/// breakpoint instead of its usual action.
function breakMode() {
  return $('break-mode').checked && !!live.currentRun();
}
function toggleBreak(kind, id) {
  const run = live.currentRun();
  const bp = (run && run.breakpoints) || { steps: [], transitions: [] };
  const on = !(kind === 'step' ? bp.steps : bp.transitions).includes(id);
  return sendCommand('break', { [kind]: id, on });
}
view.addEventListener('unfold', () => {
  const run = live.currentRun();
  if (run) unfolded.add(`${run.chart}/${shownLevel ?? ''}`);
  render(true);
});
view.addEventListener('step', (e) => {
  if (breakMode()) toggleBreak('step', e.detail.id);
});
view.addEventListener('open', (e) => {
  if (breakMode()) {
    toggleBreak('step', e.detail);
    return;
  }
  selectedLevel = e.detail;
  $('follow').checked = false;
  render(true);
});
view.addEventListener('transition', (e) => {
  if (breakMode()) {
    toggleBreak('transition', e.detail.id);
    return;
  }
  const run = live.currentRun();
  if (run && manualSteps(run) && enabledSet(run).has(e.detail.id)) fire(e.detail.id);
});

/// What-if of a manual action (`POST /runs/{id}/preview`): the plant model's levels and pumps
/// now, in a minute and at the end of the forecast, with the action (and the chart followed in
/// automatic mode from there) and without it (nobody acting). The dialog body, or why there is
/// none.
async function whatIf(body, words) {
  const run = live.currentRun();
  if (!run || !can('run.preview')) return null;
  const res = await post(`/runs/${encodeURIComponent(run.id)}/preview`, body);
  if (!res.ok) return h('p', { class: 'muted', 'data-testid': 'what-if-none', text: `No what-if: ${errorText(res)}` });
  const at = (table, t) => {
    let v = null;
    for (const [tt, vv] of table.points) if (tt <= t + 1e-6) v = vv;
    return v;
  };
  const withT = new Map(res.body.with.map((x) => [x.tag, x]));
  const without = new Map(res.body.without.map((x) => [x.tag, x]));
  const first = res.body.with[0];
  const t0 = first && first.points.length ? first.points[0][0] : live.time;
  const t1 = Math.min(t0 + 60, res.body.end), t2 = res.body.end;
  const cell = (v, tag) => (v == null ? '—' : `${num(v, 2)}${unitOf(tag) ? ` ${unitOf(tag)}` : ''}`);
  const rows = [...withT.keys()].map((tag) => h('tr', { 'data-tag': tag },
    h('td', { text: tag }), h('td', { text: cell(at(withT.get(tag), t0), tag) }),
    h('td', { class: 'with', text: cell(at(withT.get(tag), t1), tag) }),
    h('td', { text: cell(at(without.get(tag), t1), tag) }),
    h('td', { class: 'with', text: cell(at(withT.get(tag), t2), tag) }),
    h('td', { text: cell(at(without.get(tag), t2), tag) })));
  return h('div', { 'data-testid': 'what-if' },
    h('p', { text: `What-if on the plant model: ${words} and the chart is then followed (automatic from the next scan), against nobody acting.` }),
    h('table', { class: 'table what-if' },
      h('thead', {}, h('tr', {}, h('th', { text: '' }), h('th', { text: 'now' }),
        h('th', { colspan: 2, text: `in ${formatSeconds(t1 - t0)}: with · without` }),
        h('th', { colspan: 2, text: `in ${formatSeconds(t2 - t0)}: with · without` }))),
      h('tbody', {}, ...rows)));
}

async function fire(id) {
  const preview = await whatIf({ cmd: 'fire', transition: id }, `${id} fires`);
  if (preview) {
    const ok = await ask(`Fire ${id}?`, preview, { ok: `Fire ${id}` });
    if (!ok) return null;
  }
  return sendCommand('fire', { transition: id });
}

// ---- Chart data ----------------------------------------------------------------------------

async function ensureDrawing(chartId) {
  if (drawings.has(chartId)) return drawings.get(chartId);
  drawings.set(chartId, null);
  const r = await get(`/library/${encodeURIComponent(chartId)}/drawing`);
  const d = r.ok ? r.body : { error: errorText(r) };
  drawings.set(chartId, d);
  render(true);
  return d;
}

function levelsOf(drawing) {
  const byMacro = new Map();
  for (const l of drawing.levels) byMacro.set(l.macro, l);
  const stepLevel = new Map();
  for (const l of drawing.levels) for (const s of l.steps) stepLevel.set(s.id, l.macro);
  const transitionLevel = new Map();
  for (const l of drawing.levels) for (const t of l.transitions) transitionLevel.set(t.id, l.macro);
  return { byMacro, stepLevel, transitionLevel };
}

function depthOf(byMacro, macro) {
  let d = 0;
  for (let m = macro; m; m = (byMacro.get(m) || {}).parent) d++;
  return d;
}

function activeMap(run) {
  const m = new Map();
  for (const a of run.active_steps || []) m.set(a.id, a.since);
  return m;
}

/// Transitions whose preceding steps are all active (a macro step: with its exit step active).
function enabledSet(run) {
  const d = drawings.get(run.chart);
  const out = new Set();
  if (!d || !d.levels) return out;
  const { byMacro } = levelsOf(d);
  const active = activeMap(run);
  const ready = (id) => {
    if (!active.has(id)) return false;
    const inside = byMacro.get(id);
    if (!inside) return true;
    const exit = inside.steps.find((s) => s.exit);
    return exit ? active.has(exit.id) : true;
  };
  for (const l of d.levels)
    for (const t of l.transitions)
      if (t.exception ? t.from.every((f) => active.has(f)) : t.from.every(ready)) out.add(t.id);
  return out;
}

function manualSteps(run) {
  return run.mode === 'manual' || (run.active_steps || []).some((a) => a.mode === 'manual');
}

// ---- Rendering -----------------------------------------------------------------------------

function renderHeader() {
  $('plant').textContent = plant ? `${plant.plant}${plant.config ? ` (${plant.config})` : ''}` : '—';
  $('clock').textContent = `t = ${num(live.time, 1)} s`;
  const g = currentGrade();
  $('grade').textContent = g ? `at grade ${g}` : 'between grades';
  const c = $('connection');
  c.textContent = live.connected ? 'live' : 'connection lost — reconnecting';
  c.classList.toggle('lost', !live.connected);
  const banner = $('banner');
  banner.hidden = live.connected;
  banner.textContent = live.connected ? '' : 'No connection to the server: the values shown are not current. Reconnecting…';
  document.body.classList.toggle('stale', !live.connected);
}

function render(force = false) {
  const t0 = performance.now();
  renderHeader();
  const run = live.currentRun();
  renderRun(run);
  renderChart(run, force);
  renderDebug(run);
  renderPending(run);
  renderManual(run, force);
  renderMacroModes(run, force);
  renderFaceplates(false);
  mpc.render();
  if (trend && run) {
    // The change starts at its first firing (in semi-automatic mode, the start acknowledged),
    // not when the run was created; it is planned to end a horizon later.
    const info = library.find((c) => c.id === run.chart);
    const start = run.change_started ?? null;
    const planned = start != null && info && info.horizon ? start + info.horizon : null;
    trend.setMarks(start, run.ended ?? null, planned);
  }
  stats.lastMs = performance.now() - t0;
  stats.maxMs = Math.max(stats.maxMs, stats.lastMs);
}

function renderRun(run) {
  const cmds = new Set(run ? run.valid_commands || [] : []);
  for (const b of document.querySelectorAll('.commands button[data-cmd]')) {
    gate(b, `command.${b.dataset.cmd}`, !cmds.has(b.dataset.cmd));
  }
  const sel = $('mode-chart');
  gate(sel, 'command.mode', !cmds.has('mode'));
  if (!run) {
    $('run-title').textContent = 'No grade change';
    $('run-state').textContent = '—';
    $('run-state').className = 'badge state';
    $('run-mode').textContent = '—';
    $('run-elapsed').textContent = '';
    return;
  }
  const info = library.find((c) => c.id === run.chart);
  const change = info && info.from && info.to ? ` (${info.from} → ${info.to})` : '';
  $('run-title').textContent = `${run.name || run.chart}${change}`;
  $('run-state').textContent = run.run_state;
  $('run-state').className = `badge state ${run.run_state}`;
  $('run-mode').textContent = { auto: 'automatic', semi: 'semi-automatic', manual: 'manual' }[run.mode] || run.mode;
  if (document.activeElement !== sel) sel.value = run.mode;
  // Elapsed, and of it what the plan has: the time waiting for acknowledgements and held is
  // said apart ("2 min 04 s: 50 s running of 50 s planned, 1 min 14 s waiting for acknowledgement").
  const end = run.ended ?? run.time;
  let elapsed = '';
  if (run.started != null) {
    const total = Math.max(0, end - run.started);
    const waited = run.waited || 0, held = run.held || 0;
    const running = Math.max(0, total - waited - held);
    const planned = info && info.horizon ? ` of ${formatSeconds(info.horizon)} planned` : '';
    const aside = [waited >= 0.5 ? `${formatSeconds(waited)} waiting for acknowledgement` : '',
      held >= 0.5 ? `${formatSeconds(held)} held` : ''].filter(Boolean);
    elapsed = aside.length
      ? `${formatSeconds(total)}: ${formatSeconds(running)} running${planned}, ${aside.join(', ')}`
      : `${formatSeconds(total)}${planned}`;
  }
  $('run-elapsed').textContent = elapsed;
}

function renderChart(run, force) {
  const crumbs = $('crumbs');
  if (!run) {
    if (shownChart !== null || force) {
      shownChart = null;
      $('chart-area').textContent = '';
      $('chart-area').append(h('p', { class: 'empty', text: 'No chart to show. Start a grade change from the library.' }));
      crumbs.textContent = '';
      $('waiting').textContent = '';
    }
    return;
  }
  const d = drawings.get(run.chart);
  if (d === undefined) {
    ensureDrawing(run.chart);
    return;
  }
  if (d === null) return; // loading
  if (d.error || !d.levels) {
    if (shownChart !== run.chart) {
      shownChart = run.chart;
      $('chart-area').textContent = '';
      $('chart-area').append(h('p', { class: 'empty', text: `The drawing of ${run.chart} is not available: ${d.error || 'no data'}` }));
    }
    renderWaiting(run, null);
    return;
  }
  const { byMacro, stepLevel, transitionLevel } = levelsOf(d);
  const active = activeMap(run);
  const pending = new Set((run.requests || []).filter((r) => !r.acknowledged).map((r) => r.transition));
  const enabled = enabledSet(run);
  let level = selectedLevel;
  // Following, the page shows what the operator must see: the level of the oldest request
  // waiting for an acknowledgement; else the deepest level with an active step. The element
  // it is about (that transition, or the active step) is brought into view in the drawing.
  let focus = null;
  if ($('follow').checked) {
    const req = (run.requests || []).filter((r) => !r.acknowledged && transitionLevel.has(r.transition))
      .sort((a, b) => a.since - b.since)[0];
    if (req) {
      level = transitionLevel.get(req.transition);
      focus = { kind: 'transition', id: req.transition };
    } else {
      let best = '', bestDepth = -1, bestStep = null;
      for (const id of active.keys()) {
        const m = stepLevel.get(id) ?? '';
        const dep = depthOf(byMacro, m);
        if (dep > bestDepth) {
          best = m;
          bestDepth = dep;
          bestStep = id;
        }
      }
      level = best;
      // An enabled transition of that level (the next thing to happen), else its active step.
      const next = byMacro.has(level) && byMacro.get(level).transitions.find((t) => enabled.has(t.id));
      focus = next ? { kind: 'transition', id: next.id } : bestStep && { kind: 'step', id: bestStep };
    }
  }
  if (!byMacro.has(level)) level = '';
  // The branches that end the run are folded unless opened, or unless one of them is active
  // (the run ended there) or what following shows.
  let fold = unfolded.has(`${run.chart}/${level}`) ? null : foldable(byMacro.get(level));
  if (fold && ([...active.keys()].some((id) => fold.ids.has(id)) || (focus && fold.ids.has(focus.id)))) fold = null;
  if (force || shownChart !== run.chart || shownLevel !== level || shownFolded !== !!fold) {
    shownChart = run.chart;
    shownLevel = level;
    shownFocus = null;
    shownFolded = !!fold;
    view.draw(byMacro.get(level), fold);
    crumbs.textContent = '';
    const chain = [];
    for (let m = level; m; m = (byMacro.get(m) || {}).parent) chain.unshift(m);
    chain.unshift('');
    chain.forEach((m, k) => {
      if (k) crumbs.append(' ▸ ');
      const l = byMacro.get(m);
      crumbs.append(h('button', {
        class: `crumb${m === level ? ' here' : ''}`, 'data-level': m,
        text: m ? m : (l && l.label) || run.chart,
        onclick: () => {
          selectedLevel = m;
          $('follow').checked = false;
          render(true);
        },
      }));
    });
  }
  const alarmed = new Set((run.alarms || []).map((a) => a.step));
  const ended = ['complete', 'stopped', 'aborted'].includes(run.run_state) ? run.run_state : null;
  const bp = run.breakpoints || { steps: [], transitions: [] };
  const breaks = new Set([...bp.steps, ...bp.transitions]);
  const paused = run.paused ? run.paused.transition || run.paused.step : null;
  view.mark({ active, pending, enabled, alarmed, held: run.run_state === 'held', ended, breaks, paused });
  // Scrolled only when what to show changes (or the drawing was drawn again), so that the
  // operator may scroll away from it.
  const focusKey = focus && `${run.id}/${level}/${focus.kind}/${focus.id}`;
  if (focus && focusKey !== shownFocus && view.reveal(focus.kind, focus.id)) shownFocus = focusKey;
  renderWaiting(run, d);
}

function renderWaiting(run, d) {
  const box = $('waiting');
  const active = activeMap(run);
  // Built again when what it shows changes (the engine's evaluation comes with the run; the
  // page's own, without it, four times a second); the holds' countdowns change in place.
  const key = JSON.stringify([run.id, run.run_state, [...active.keys()], run.requests, d ? 1 : 0,
    run.waiting_on, run.waiting_on ? 0 : Math.floor(live.time * 4)]);
  if (key === box.dataset.key) {
    for (const e of box.querySelectorAll('[data-hold]')) {
      e.textContent = `${e.dataset.text}: ${formatSeconds(Math.max(0, Number(e.dataset.hold) - (active.get(e.dataset.from) ?? 0)))} left`;
    }
    return;
  }
  box.dataset.key = key;
  box.textContent = '';
  if (!d || !d.levels || !['running', 'held'].includes(run.run_state)) return;
  const steps = new Map();
  for (const l of d.levels) for (const s of l.steps) steps.set(s.id, { active: active.has(s.id), since: active.get(s.id) });
  const scope = scopeOf(live.tags, run.variables || {}, steps);
  const pending = new Map((run.requests || []).filter((r) => !r.acknowledged).map((r) => [r.transition, r]));
  const enabled = enabledSet(run);
  // The engine's evaluation of each part (the server's `waiting_on`), where the server sends
  // it; else the page's own from the pushed values.
  const engine = new Map((run.waiting_on || []).map((w) => [w.transition, w]));
  const rows = [];
  // Branches to a final step whose condition is false (a chart's start checks: "refuse the
  // start: x1 is not within …") are what normally does not happen: folded into one quiet line
  // instead of one alarming ✗ each.
  // Folded only beside another branch from the same step that is shown: a transition to a
  // final step that is the way on (a hand-over to "done") is never hidden.
  const finalSteps = new Set(d.levels.flatMap((l) => l.steps.filter((s) => s.final).map((s) => s.id)));
  const quiet = [];
  const isQuiet = (t) => {
    const wq = engine.get(t.id);
    const ends = t.to.length > 0 && t.to.every((id) => finalSteps.has(id));
    return ends && !pending.has(t.id) && (wq ? wq.value : evaluate(t.condition, scope)) === false;
  };
  const shownFrom = new Set();
  for (const l of d.levels) {
    for (const t of l.transitions) if (enabled.has(t.id) && !isQuiet(t)) for (const f of t.from) shownFrom.add(f);
  }
  for (const l of d.levels) {
    for (const t of l.transitions) {
      if (!enabled.has(t.id)) continue;
      if (isQuiet(t) && t.from.some((f) => shownFrom.has(f))) {
        quiet.push(h('li', { class: 'wait quiet', 'data-transition': t.id, title: t.condition },
          h('span', { class: 'wfrom', text: `${t.from.join(', ')} → ${t.to.join(', ')}` }),
          h('span', { class: 'wtext', text: t.label || t.text })));
        continue;
      }
      const p = pending.get(t.id);
      const w = engine.get(t.id);
      const partEls = (t.parts.length ? t.parts : [{ source: t.condition, text: t.text }]).map((part, k) => {
        const sv = w && w.parts[k] && w.parts[k].source === part.source ? w.parts[k].value : undefined;
        const v = typeof sv === 'boolean' ? sv : evaluate(part.source, scope);
        const cls = v === true ? 'part true' : v === false ? 'part false' : 'part unknown';
        return h('span', { class: cls, title: part.source, 'data-truth': String(v),
          'data-by': typeof sv === 'boolean' ? 'engine' : 'page' },
          h('span', { class: 'mark', text: v === true ? '✓' : v === false ? '✗' : '?' }), ` ${part.text}`);
      });
      const whoWaits = t.from.join(', ');
      rows.push(h('li', { class: p ? 'wait pending' : 'wait', 'data-transition': t.id },
        h('span', { class: 'wfrom', text: `${whoWaits} → ${t.to.join(', ')}` }),
        t.hold !== undefined
          ? h('span', { class: 'wtext', 'data-hold': t.hold, 'data-from': t.from[0], 'data-text': t.text,
            text: `${t.text}: ${formatSeconds(Math.max(0, t.hold - (active.get(t.from[0]) ?? 0)))} left` })
          : null,
        h('span', { class: 'parts' }, ...partEls.flatMap((e, k) => (k ? [h('span', { class: 'and', text: 'and' }), e] : [e]))),
        p ? h('span', { class: 'wflag', text: 'waiting for acknowledgement' }) : null,
        l.macro ? h('span', { class: 'wlevel', text: `in ${l.macro}` }) : null));
    }
  }
  box.append(h('h3', { text: 'Waiting on' }),
    rows.length ? h('ul', { class: 'list' }, ...rows) : h('p', { class: 'empty', text: 'no enabled transition' }));
  if (quiet.length) {
    const det = h('details', { class: 'quiet-branches', 'data-testid': 'quiet-branches' },
      h('summary', { text: quiet.length === 1 ? '1 other branch ends the run; its condition does not hold'
        : `${quiet.length} other branches end the run; none of their conditions holds` }),
      h('ul', { class: 'list' }, ...quiet));
    if (box.dataset.quietOpen === '1') det.open = true;
    det.addEventListener('toggle', () => { box.dataset.quietOpen = det.open ? '1' : ''; });
    box.append(det);
  }
}

/// Engineers testing a chart: the breakpoints set, where a breakpoint holds the run and what it
/// held back, and what the last single scan did and why (each firing's condition part by part,
/// as the engine evaluated it on that scan's values: the server's `last_scan`).
function renderDebug(run) {
  const box = $('debug');
  const bp = run && run.breakpoints ? run.breakpoints : { steps: [], transitions: [] };
  const any = bp.steps.length + bp.transitions.length > 0;
  const key = JSON.stringify(run ? [run.id, bp, run.paused, run.last_scan, run.run_state] : null);
  if (key === box.dataset.key) return;
  box.dataset.key = key;
  box.textContent = '';
  box.hidden = !run || (!any && !run.paused && !run.last_scan);
  if (box.hidden) return;
  const d = drawings.get(run.chart);
  const defs = new Map();
  if (d && d.levels) for (const l of d.levels) for (const t of l.transitions) defs.set(t.id, t);
  // "x1 ≥ 8 cm ✓ and S.t ≥ 5 s ✗", in the drawing's words where it has them.
  const why = (w) => {
    const t = defs.get(w.transition);
    return h('span', { class: 'parts' }, ...w.parts.flatMap((p, k) => {
      const parts = t ? (t.parts.length ? t.parts : [{ source: t.condition, text: t.text }]) : [];
      const words = (parts.find((q) => q.source === p.source) || {}).text || p.source;
      const cls = p.value === true ? 'part true' : p.value === false ? 'part false' : 'part unknown';
      const part = h('span', { class: cls, title: p.source, 'data-truth': String(p.value) },
        h('span', { class: 'mark', text: p.value === true ? '✓' : p.value === false ? '✗' : '?' }), ` ${words}`);
      return k ? [h('span', { class: 'and', text: ' and ' }), part] : [part];
    }));
  };
  const r = run.last_scan;
  if (run.paused) {
    const at = run.paused.transition
      ? `Held at a breakpoint: ${run.paused.transition} is about to fire`
      : `Held at a breakpoint: step ${run.paused.step} has just become active`;
    box.append(h('h3', { 'data-testid': 'debug-paused', text: at }));
    if (r && r.held_back.length) {
      box.append(h('p', { text: 'It fires at the next scan (Advance 1 scan or Resume) if its condition still holds:' }),
        h('ul', {}, ...r.held_back.map((w) => h('li', { 'data-transition': w.transition },
          h('b', { text: `${w.transition}: ` }), why(w)))));
    }
  }
  if (r && !run.paused) {
    const did = [];
    if (r.fired.length) did.push(h('li', {}, 'fired ', ...r.fired.flatMap((w, k) => [k ? '; ' : '', h('b', { text: w.transition }), ' because ', why(w)])));
    if (r.deactivated.length) did.push(h('li', { text: `left ${r.deactivated.join(', ')}` }));
    if (r.activated.length) did.push(h('li', { text: `activated ${r.activated.join(', ')}` }));
    box.append(h('h3', { 'data-testid': 'debug-scan', text: `Scan ${r.scan} at t = ${num(r.time, 2)} s${did.length ? '' : ': nothing fired'}; held again` }));
    if (did.length) box.append(h('ul', { 'data-testid': 'debug-did' }, ...did));
  }
  if (any) {
    const clear = h('button', { type: 'button', 'data-testid': 'clear-breaks', text: 'Clear all' });
    clear.addEventListener('click', async () => {
      for (const id of bp.steps) await sendCommand('break', { step: id, on: false });
      for (const id of bp.transitions) await sendCommand('break', { transition: id, on: false });
    });
    gate(clear, 'command.break');
    box.append(h('p', { 'data-testid': 'breakpoints' }, `Breakpoints: ${[...bp.transitions, ...bp.steps].join(', ')}`, clear));
  }
}

function renderPending(run) {
  const ul = $('pending');
  const reqs = run ? (run.requests || []).filter((r) => !r.acknowledged) : [];
  const key = JSON.stringify([run && run.id, reqs.map((r) => r.request), run && run.valid_commands]);
  if (ul.dataset.key === key) {
    for (const li of ul.querySelectorAll('li[data-since]')) {
      li.querySelector('.age').textContent = formatSeconds(live.time - Number(li.dataset.since));
    }
    return;
  }
  ul.dataset.key = key;
  ul.textContent = '';
  if (!reqs.length) {
    ul.append(h('li', { class: 'empty', text: 'none' }));
    return;
  }
  const canAck = (run.valid_commands || []).includes('acknowledge');
  for (const r of reqs) {
    ul.append(h('li', { class: 'request', 'data-request': r.request, 'data-since': r.since, 'data-testid': `request-${r.transition}` },
      h('div', { class: 'rtext' },
        h('strong', { text: r.transition }), ' ',
        h('span', { text: r.description || '' })),
      h('div', { class: 'rmeta', 'aria-hidden': 'true' }, 'waiting ', h('span', { class: 'age', text: formatSeconds(live.time - r.since) })),
      gate(h('button', {
        class: 'ack', text: 'Acknowledge', 'data-testid': `ack-${r.transition}`,
        onclick: (e) => {
          e.target.disabled = true;
          sendCommand('acknowledge', { request: r.request });
        },
      }), 'command.acknowledge', !canAck)));
  }
}

function renderManual(run, force) {
  const box = $('manual');
  const d = run && drawings.get(run.chart);
  const manual = run && manualSteps(run) && ['running', 'held'].includes(run.run_state);
  const enabled = run ? [...enabledSet(run)] : [];
  const sug = run ? run.suggestions || [] : [];
  const key = JSON.stringify([run && run.id, manual, enabled, sug.map((x) => `${x.step}/${x.tag}`),
    run && run.active_steps.map((a) => a.id)]);
  if (!force && box.dataset.key === key) {
    // Same structure: only the suggested and present values change.
    const rows = box.querySelectorAll('[data-testid="suggestions"] tbody tr');
    sug.forEach((x, k) => {
      const r = rows[k];
      if (!r) return;
      r.children[2].textContent = num(x.value, 3);
      r.children[3].textContent = num(x.present, 3);
      r.children[4].textContent = num(x.distance, 3);
    });
    return;
  }
  box.dataset.key = key;
  box.textContent = '';
  $('manual-panel').classList.toggle('on', !!manual);
  if (!manual) {
    box.append(h('p', { class: 'empty', text: 'Manual controls appear in manual mode.' }));
    return;
  }
  box.append(h('h3', { text: 'Suggested values' }));
  if (sug.length) {
    box.append(h('table', { class: 'table', 'data-testid': 'suggestions' },
      h('thead', {}, h('tr', {}, h('th', { text: 'step' }), h('th', { text: 'tag' }), h('th', { text: 'suggested' }),
        h('th', { text: 'present' }), h('th', { text: 'difference' }))),
      h('tbody', {}, ...sug.map((s) => h('tr', {}, h('td', { text: s.step }), h('td', { text: s.tag }),
        h('td', { text: num(s.value, 3) }), h('td', { text: num(s.present, 3) }), h('td', { text: num(s.distance, 3) }))))));
  } else {
    box.append(h('p', { class: 'empty', text: 'none' }));
  }
  box.append(h('h3', { text: 'Fire a transition' }));
  const tdefs = new Map();
  if (d && d.levels) for (const l of d.levels) for (const t of l.transitions) tdefs.set(t.id, t);
  const fireList = h('ul', { class: 'list' });
  for (const id of enabled) {
    const t = tdefs.get(id);
    fireList.append(h('li', {},
      gate(h('button', { text: `Fire ${id}`, 'data-testid': `fire-${id}`, onclick: () => fire(id) }), 'command.fire'),
      ' ', h('span', { class: 'muted', text: t ? t.text : '' })));
  }
  box.append(enabled.length ? fireList : h('p', { class: 'empty', text: 'no enabled transition' }));
  box.append(h('h3', { text: 'Switch a step' }));
  const sel = h('select', { 'data-testid': 'step-select', 'aria-label': 'step to switch on or off' });
  if (d && d.levels) for (const l of d.levels) for (const s of l.steps)
    sel.append(h('option', { value: s.id, text: `${s.id}${l.macro ? ` (in ${l.macro})` : ''}` }));
  const forceStep = async (on) => {
    const preview = await whatIf({ cmd: 'step', step: sel.value, on }, `step ${sel.value} is switched ${on ? 'on' : 'off'}`);
    const signed = needsSignature('command.step');
    if (!signed && !preview) return sendCommand('step', { step: sel.value, on });
    const body = h('div', {}, preview || '',
      signed ? h('p', { text: 'Forcing a step is signed with your password (electronic signature).' }) : '');
    const ok = await ask(`Force step ${sel.value} ${on ? 'on' : 'off'}?`, body,
      { password: signed, reason: signed, ok: on ? 'Force on' : 'Force off' });
    if (!ok) return null;
    if (!signed) return sendCommand('step', { step: sel.value, on });
    if (!ok) return null;
    return sendCommand('step', { step: sel.value, on, password: ok.password, ...(ok.reason ? { reason: ok.reason } : {}) });
  };
  box.append(h('div', { class: 'row' }, sel,
    gate(h('button', { text: 'On', 'data-testid': 'step-on', onclick: () => forceStep(true) }), 'command.step'),
    gate(h('button', { text: 'Off', 'data-testid': 'step-off', onclick: () => forceStep(false) }), 'command.step')));
}

function renderMacroModes(run, force) {
  const box = $('macro-modes');
  const d = run && drawings.get(run.chart);
  const macros = [];
  if (d && d.levels) for (const l of d.levels) for (const s of l.steps) if (s.kind === 'macrostep') macros.push(s);
  const can = run && (run.valid_commands || []).includes('mode');
  const key = JSON.stringify([run && run.id, macros.map((m) => m.id), run && run.macro_modes, can]);
  if (!force && box.dataset.key === key) return;
  box.dataset.key = key;
  box.textContent = '';
  if (!macros.length) {
    box.append(h('p', { class: 'empty', text: '—' }));
    return;
  }
  for (const m of macros) {
    const cur = (run.macro_modes || {})[m.id] || '';
    const sel = gate(h('select', { 'data-testid': `mode-${m.id}`, 'aria-label': `mode of macro step ${m.label || m.id}` }), 'command.mode', !can);
    sel.append(
      h('option', { value: '', text: `as the chart (${run.mode})` }),
      h('option', { value: 'auto', text: 'automatic' }),
      h('option', { value: 'semi', text: 'semi-automatic' }),
      h('option', { value: 'manual', text: 'manual' }));
    sel.value = cur;
    sel.addEventListener('change', () => {
      const v = sel.value;
      sendCommand('mode', v ? { mode: v, macro: m.id } : { mode: run.mode, macro: m.id, clear: true });
    });
    box.append(h('label', { class: 'row' }, h('span', { class: 'mname', text: m.label || m.id }), sel));
  }
}

const PRIORITY = { critical: 0, high: 1, medium: 2, low: 3 };
const byPriorityThenTime = (a, b) =>
  (PRIORITY[a.priority] ?? 9) - (PRIORITY[b.priority] ?? 9) || (b.raised ?? 0) - (a.raised ?? 0);

/// The header's alarm summary (ISA-18.2): active alarms by priority, and how long the oldest
/// unacknowledged one has waited; highlighted while any is unacknowledged.
function renderAlarmSummary() {
  const el = $('alarm-summary');
  const list = live.alarms || [];
  const active = list.filter((a) => a.active && a.state !== 'shelved');
  const counts = {};
  for (const a of active) counts[a.priority] = (counts[a.priority] || 0) + 1;
  const unack = list.filter((a) => a.state === 'unack' || a.state === 'rtn-unack');
  const parts = Object.keys(counts).sort((x, y) => (PRIORITY[x] ?? 9) - (PRIORITY[y] ?? 9))
    .map((p) => `${counts[p]} ${p}`);
  // The counts are the live region (read out when they change); the age, which moves every
  // second, is not.
  const text = (parts.length ? `alarms: ${parts.join(', ')}` : 'no active alarms') +
    (unack.length ? ` · ${unack.length} unacknowledged` : '');
  const counts$ = $('alarm-counts');
  if (counts$.textContent !== text) counts$.textContent = text;
  const oldest = unack.length ? Math.min(...unack.map((a) => a.raised ?? live.time)) : null;
  $('alarm-age').textContent = oldest === null ? '' : `, oldest ${formatSeconds(Math.max(0, live.time - oldest))} ago`;
  el.classList.toggle('unack', unack.length > 0);
  el.classList.toggle('high', unack.some((a) => (PRIORITY[a.priority] ?? 9) <= 1));
}

function renderAlarms() {
  const tb = $('alarms');
  tb.textContent = '';
  renderAlarmSummary();
  const list = [...(live.alarms || [])].sort(byPriorityThenTime);
  if (!list.length) {
    tb.append(h('tr', {}, h('td', { colspan: 4, class: 'empty', text: 'no alarms' })));
    return;
  }
  for (const a of list) {
    const act = (what, body) => gate(h('button', {
      text: what, 'data-testid': `alarm-${what.toLowerCase()}-${a.id}`, onclick: async () => {
        const action = `alarm.${what.toLowerCase()}`;
        let extra = {};
        if (needsReason(action)) {
          const ok = await ask(`${what} alarm ${a.id}?`, `${a.source}: ${a.message}`, { reasonRequired: true, ok: what });
          if (!ok) return;
          extra = { reason: ok.reason };
        }
        const r = await post(`/alarms/${a.id}/${what.toLowerCase()}`, { user: USER, ...body, ...extra });
        if (!r.ok) message(`alarm ${a.id}: ${errorText(r)}`);
      },
    }), `alarm.${what.toLowerCase()}`);
    tb.append(h('tr', { class: `alarm ${a.state} prio-${a.priority}${a.active ? ' active' : ''}`, 'data-alarm': a.id },
      h('td', { text: num(a.raised, 1) }),
      h('td', {}, h('div', { class: 'alarm-source', text: `${a.priority} · ${a.kind} · ${a.source}` }),
        h('div', { class: 'alarm-message', text: a.message })),
      h('td', { text: { unack: 'unacknowledged', ack: 'acknowledged', 'rtn-unack': 'normal, unacknowledged', shelved: 'shelved' }[a.state] || a.state }),
      h('td', {},
        a.state === 'unack' || a.state === 'rtn-unack' ? act('Acknowledge') : null,
        a.state === 'shelved' ? act('Unshelve') : act('Shelve', { duration: 600 }))));
  }
}

// ---- DCS faceplates: display and operator writes (PUT /api/v1/loops/{name}) --------------

/// The engineering unit of a plant variable (state or input) by name, '' if unknown.
function unitOf(name) {
  if (!plant) return '';
  const all = [...(plant.states || []), ...(plant.inputs || []), ...(plant.outputs || [])];
  return (all.find((v) => v.name === name) || {}).unit || '';
}

/// Shows `text` in the faceplate's message line (empty hides it); `takeover` adds a button
/// that repeats `body` with "takeover": true after an explicit confirmation.
function faceplateMessage(fp, text, takeover = null) {
  const m = fp.querySelector('.fp-msg');
  m.textContent = '';
  m.hidden = !text;
  if (!text) return;
  m.append(h('span', { text }));
  if (takeover) {
    m.append(' ', h('button', {
      type: 'button', class: 'danger', 'data-testid': `fp-takeover-${fp.dataset.loop}`,
      text: 'Take over…', onclick: takeover,
    }));
  }
}

/// Sends one write to a loop. A refusal shows the server's message next to the faceplate and
/// changes nothing; a 409 (owned by a running chart) offers to take the value over.
async function writeLoop(fp, body, what) {
  const name = fp.dataset.loop;
  if (!live.connected) {
    faceplateMessage(fp, `${name} ${what}: not sent, the connection to the server is lost`);
    return false;
  }
  const res = await put(`/loops/${encodeURIComponent(name)}`, { ...body, user: USER });
  if (res.ok) {
    faceplateMessage(fp, '');
    return true;
  }
  let text = `${name} ${what} refused: ${errorText(res)}`;
  if (res.status === 409 && !body.takeover) {
    const field = Object.keys(body).find((k) => k !== 'takeover') || 'sp';
    const known = (live.tags[`${name}.${field}`] || {}).owner || '';
    const owner = ownerText(known, live.runs);
    // In the operator's words (the server's message speaks to REST clients).
    text = `${name} ${what} not changed: ${owner} sets ${name}.${field}. Take it over to set it yourself.`;
    const unit = { sp: fp.dataset.pvUnit, out: fp.dataset.outUnit, ff: fp.dataset.outUnit }[field] || '';
    faceplateMessage(fp, text, async () => {
      // The value typed may be stale by now: the owner that refused it must still hold the tag.
      const holder = (live.tags[`${name}.${field}`] || {}).owner || '';
      if (known && holder !== known) {
        faceplateMessage(fp, `${name}.${field} is no longer held by ${owner}: nothing was written; enter the value again`);
        return;
      }
      const ok = await ask(`Take over ${name} ${what}?`,
        `${owner} writes ${name}.${field}. If you take it over, ${name} ${what} is set to ` +
        `${body[field]}${unit ? ` ${unit}` : ''} and the chart no longer writes it for the rest of the run.`,
        { ok: `Take over ${name} ${what}`, reason: true, reasonRequired: needsReason('loop.takeover') });
      if (!ok) return;
      const extra = ok.reason ? { reason: ok.reason } : {};
      await writeLoop(fp, { ...body, takeover: true, ...extra }, what);
    });
  } else {
    faceplateMessage(fp, text);
  }
  return false;
}

/// Reads a number from a faceplate entry field; shows what is wrong and returns null if it is
/// not one.
function entryValue(fp, input, what) {
  const raw = input.value.trim().replace(',', '.');
  const x = raw === '' ? NaN : Number(raw);
  if (!Number.isFinite(x)) {
    faceplateMessage(fp, `${fp.dataset.loop} ${what}: enter a number${raw ? `, not '${input.value}'` : ''}`);
    return null;
  }
  return x;
}

async function toggleMode(fp) {
  const name = fp.dataset.loop;
  const auto = live.value(`${name}.mode`) === 1;
  const to = auto ? 'manual' : 'auto';
  const desc = fp.dataset.description ? ` (${fp.dataset.description})` : '';
  const out = `${num(live.value(`${name}.out`))} ${fp.dataset.outUnit}`.trim();
  const text = auto
    ? `${name}${desc} goes to manual: its output stays at ${out} until you enter another; ` +
      'the controller no longer follows the setpoint.'
    : `${name}${desc} goes to automatic: the controller takes over from the present output ` +
      `${out} and drives the level to the setpoint ${num(live.value(`${name}.sp`))} ${fp.dataset.pvUnit}.`;
  const ok = await ask(`Switch ${name} to ${auto ? 'MAN' : 'AUTO'}?`, text,
    { ok: `${name} to ${auto ? 'manual' : 'automatic'}` });
  if (!ok) return;
  await writeLoop(fp, { mode: to }, 'mode');
}

function entry(lp, field, label, unit, onset) {
  const input = h('input', {
    type: 'text', inputmode: 'decimal', class: 'fp-input', size: 6, autocomplete: 'off',
    'aria-label': `${lp.name} ${label}`, 'data-testid': `fp-${field}-input-${lp.name}`,
  });
  const form = h('form', { class: `fp-entry fp-entry-${field}` },
    h('label', {}, h('span', { class: 'fp-elabel', text: label }), input,
      h('span', { class: 'fp-unit', text: unit })),
    h('button', { type: 'submit', 'data-testid': `fp-${field}-set-${lp.name}`, text: 'Set' }));
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    onset(input);
  });
  return form;
}

function buildFaceplate(lp) {
  const range = (plant && (plant.states || []).find((s) => s.name === lp.pv_tag)) || { min: 0, max: 20 };
  const pvUnit = unitOf(lp.pv_tag);
  const outUnit = unitOf(lp.output_input);
  const fp = h('div', { class: 'faceplate', 'data-loop': lp.name, 'data-testid': `faceplate-${lp.name}` },
    h('div', { class: 'fp-head' }, h('strong', { text: lp.name }), ' ',
      h('span', { class: 'fp-mode', 'data-testid': `fp-mode-${lp.name}` })),
    h('div', { class: 'fp-desc', text: lp.description || '' }),
    h('div', { class: 'fp-body' },
      h('div', { class: 'fp-bar', title: `${lp.pv_tag}: ${range.min ?? 0} … ${range.max ?? 20} ${pvUnit}` },
        h('div', { class: 'fp-fill' }), h('div', { class: 'fp-sp' })),
      h('dl', {},
        h('dt', { text: 'PV' }), h('dd', { class: 'fp-pv', 'data-testid': `fp-pv-${lp.name}` }),
        h('dt', { text: 'SP' }), h('dd', { class: 'fp-spv', 'data-testid': `fp-sp-${lp.name}` }),
        h('dt', { text: 'OUT' }), h('dd', { class: 'fp-out', 'data-testid': `fp-out-${lp.name}` }),
        h('dt', { text: 'FF' }), h('dd', { class: 'fp-ff', 'data-testid': `fp-ff-${lp.name}` }))),
    h('div', { class: 'fp-owner' }),
    h('div', { class: 'fp-ops' },
      h('button', { type: 'button', class: 'fp-toggle', 'data-testid': `fp-toggle-${lp.name}` })),
    h('div', { class: 'fp-msg', role: 'alert', 'data-testid': `fp-msg-${lp.name}`, hidden: true }));
  fp.dataset.min = range.min ?? 0;
  fp.dataset.max = range.max ?? 20;
  fp.dataset.pvUnit = pvUnit;
  fp.dataset.outUnit = outUnit;
  fp.dataset.description = lp.description || '';
  const ops = fp.querySelector('.fp-ops');
  ops.querySelector('.fp-toggle').addEventListener('click', () => toggleMode(fp));
  ops.append(
    entry(lp, 'sp', 'SP', pvUnit, async (input) => {
      const x = entryValue(fp, input, 'SP');
      if (x !== null && await writeLoop(fp, { sp: x }, 'SP')) input.value = '';
    }),
    entry(lp, 'out', 'OUT', outUnit, async (input) => {
      const x = entryValue(fp, input, 'OUT');
      if (x !== null && await writeLoop(fp, { out: x }, 'OUT')) input.value = '';
    }),
    // The feedforward adds to the controller's output in both modes (unit of the output).
    entry(lp, 'ff', 'FF', outUnit, async (input) => {
      const x = entryValue(fp, input, 'FF');
      if (x !== null && await writeLoop(fp, { ff: x }, 'FF')) input.value = '';
    }));
  return fp;
}

function renderFaceplates(rebuild) {
  const box = $('faceplates');
  if (rebuild || box.childElementCount !== loops.length) {
    box.textContent = '';
    for (const lp of loops) box.append(buildFaceplate(lp));
  }
  for (const fp of box.children) {
    const n = fp.dataset.loop;
    const v = (s) => live.value(`${n}.${s}`);
    const min = Number(fp.dataset.min), max = Number(fp.dataset.max);
    const pct = (x) => `${Math.max(0, Math.min(100, ((x - min) / (max - min || 1)) * 100))}%`;
    const mode = v('mode');
    const known = mode !== undefined && live.connected;
    const auto = mode === 1;
    fp.querySelector('.fp-mode').textContent = mode === undefined ? '' : auto ? 'AUTO' : 'MAN';
    fp.querySelector('.fp-pv').textContent = num(v('pv'));
    fp.querySelector('.fp-spv').textContent = num(v('sp'));
    fp.querySelector('.fp-out').textContent = num(v('out'));
    fp.querySelector('.fp-ff').textContent = num(v('ff'));
    if (typeof v('pv') === 'number') fp.querySelector('.fp-fill').style.height = pct(v('pv'));
    if (typeof v('sp') === 'number') fp.querySelector('.fp-sp').style.bottom = pct(v('sp'));
    fp.classList.toggle('alarm', !!v('alarm'));
    const owner = (live.tags[`${n}.sp`] || {}).owner;
    const ffOwner = (live.tags[`${n}.ff`] || {}).owner;
    // When who holds the loop's tags changes (a run takes them, or ends), what the operator typed
    // and was told before no longer applies: both are cleared.
    const ownerKey = ['sp', 'ff', 'out', 'mode'].map((f) => (live.tags[`${n}.${f}`] || {}).owner || '').join('|');
    if (fp.dataset.ownerKey !== undefined && fp.dataset.ownerKey !== ownerKey) {
      faceplateMessage(fp, '');
      for (const i of fp.querySelectorAll('.fp-entry input')) i.value = '';
    }
    fp.dataset.ownerKey = ownerKey;
    fp.querySelector('.fp-owner').textContent = owner && owner === ffOwner
      ? `SP and FF set by ${ownerText(owner, live.runs)}`
      : [owner ? `SP set by ${ownerText(owner, live.runs)}` : '',
        ffOwner ? `FF set by ${ownerText(ffOwner, live.runs)}` : ''].filter(Boolean).join('; ');
    // The operator enters SP in automatic and OUT in manual; the other entry is locked.
    const toggle = fp.querySelector('.fp-toggle');
    toggle.textContent = auto ? 'to MAN…' : 'to AUTO…';
    toggle.title = auto ? `switch ${n} to manual` : `switch ${n} to automatic`;
    gate(toggle, 'loop.write', !known);
    const sp = fp.querySelector('.fp-entry-sp'), out = fp.querySelector('.fp-entry-out');
    sp.hidden = known && !auto;
    out.hidden = known && auto;
    for (const b of fp.querySelectorAll('.fp-entry input, .fp-entry button')) gate(b, 'loop.write', !known);
    fp.querySelector('.fp-entry-sp input').placeholder = num(v('sp'));
    fp.querySelector('.fp-entry-out input').placeholder = num(v('out'));
    fp.querySelector('.fp-entry-ff input').placeholder = num(v('ff'));
  }
}

function renderLibrary() {
  const tb = $('library');
  tb.textContent = '';
  const run = live.currentRun();
  const busy = run && ['idle', 'running', 'held'].includes(run.run_state);
  if (!library.length) {
    tb.append(h('tr', {}, h('td', { colspan: 7, class: 'empty', text: 'the library is empty' })));
    return;
  }
  const at = currentGrade();
  for (const c of library) {
    // A change starts only from its own grade (the server refuses it otherwise).
    const fromHere = !c.from || c.from === at;
    const sel = h('select', { 'data-testid': `start-mode-${c.id}`, 'aria-label': `start mode of ${c.id}` },
      h('option', { value: 'auto', text: 'automatic' }),
      h('option', { value: 'semi', text: 'semi-automatic' }),
      h('option', { value: 'manual', text: 'manual' }));
    sel.value = startModes.get(c.id) || 'auto';
    sel.addEventListener('change', () => startModes.set(c.id, sel.value));
    const why = refusal('run.start') ||
      (busy ? 'a grade change is running' : fromHere ? ''
        : at ? `the plant is at grade ${at}, not ${c.from}` : `the plant is between grades, not at grade ${c.from}`);
    tb.append(h('tr', { class: fromHere ? '' : 'muted', 'data-chart': c.id },
      h('td', { text: c.from && c.to ? `${c.from} → ${c.to}` : c.id }),
      h('td', { text: c.name || '' }),
      h('td', { text: c.parameterization ?? '—' }),
      h('td', { text: c.cost == null ? '—' : num(c.cost, 4) }),
      h('td', { text: c.horizon == null ? '—' : `${c.horizon} s` }),
      h('td', {}, sel),
      h('td', {}, h('button', {
        text: 'Start', disabled: !!why || !live.connected, title: why || `start ${c.id}`, 'data-testid': `start-${c.id}`,
        onclick: async (e) => {
          if (!live.connected) return;
          const button = e.target;
          button.disabled = true;
          // Confirmed first: what will run, how, for how long, and what it does first.
          const ok = await confirmStart(c, sel.value);
          if (!ok || !live.connected) {
            renderLibrary();
            return;
          }
          const r = await post('/runs', { chart: c.id, mode: sel.value, start: true, user: USER });
          if (!r.ok) message(`start ${c.id} refused: ${errorText(r)}`);
          renderLibrary();
        },
      }))));
  }
}

/// The drawing of a chart: the one shown, or fetched for the occasion.
async function drawingOf(chartId) {
  const d = drawings.get(chartId);
  if (d && d.levels) return d;
  const r = await get(`/library/${encodeURIComponent(chartId)}/drawing`);
  return r.ok && r.body && r.body.levels ? r.body : null;
}

/// What a chart does first once started, from its drawing: from the initial steps, through
/// the first transition to a step that does not end the run, into macro steps (their enter
/// step) and past steps that do nothing and are left at once.
function firstMoves(d) {
  if (!d || !d.levels) return [];
  const { byMacro } = levelsOf(d);
  const steps = new Map();
  for (const l of d.levels) for (const s of l.steps) steps.set(s.id, { s, level: l });
  const out = [];
  const seen = new Set();
  const visit = (id, depth) => {
    const e = steps.get(id);
    if (!e || depth > 5 || seen.has(id)) return;
    seen.add(id);
    const { s, level } = e;
    if (s.kind === 'macrostep') {
      const inner = byMacro.get(s.id);
      const enter = inner && inner.steps.find((x) => x.enter);
      if (enter) visit(enter.id, depth + 1);
      return;
    }
    if (s.text) {
      out.push(s.text);
      return;
    }
    for (const t of level.transitions) {
      if (t.from.includes(id) && t.condition.trim() === 'true') for (const to of t.to) visit(to, depth + 1);
    }
  };
  const top = byMacro.get('');
  for (const s of (top ? top.steps : []).filter((x) => x.initial)) {
    // What the initial step does at the start itself, then what the change does first.
    if (s.kind === 'macrostep') {
      visit(s.id, 0);
      continue;
    }
    if (s.text) out.push(s.text);
    for (const t of top.transitions.filter((x) => x.from.includes(s.id))) {
      for (const to of t.to) if (steps.has(to) && !steps.get(to).s.final) visit(to, 0);
    }
  }
  return out;
}

async function confirmStart(c, mode) {
  const d = await drawingOf(c.id);
  const moves = firstMoves(d);
  const modeText = { auto: 'automatic', semi: 'semi-automatic', manual: 'manual' }[mode] || mode;
  const how = {
    auto: 'It runs by itself; you can hold, stop or abort it at any time.',
    semi: 'Each transition that asks for it waits for your acknowledgement, the start first.',
    manual: 'The chart only suggests: nothing is written until you fire transitions or switch steps.',
  }[mode] || '';
  const body = h('div', { 'data-testid': 'start-confirm' },
    h('p', {}, h('strong', { text: c.name || c.id }),
      c.from && c.to ? ` — from grade ${c.from} to grade ${c.to}` : ''),
    h('p', { 'data-testid': 'start-confirm-plan',
      text: `Mode: ${modeText}. Planned duration: ${c.horizon == null ? 'not given' : formatSeconds(c.horizon)}.` }),
    h('p', { class: 'muted', text: how }),
    moves.length
      ? h('div', {}, h('p', { text: 'First it will:' }),
        h('ul', { class: 'moves', 'data-testid': 'start-confirm-moves' }, ...moves.map((m) => h('li', { text: m }))))
      : h('p', { class: 'muted', text: d ? 'The chart\'s first steps write nothing.' : 'The chart\'s drawing could not be read.' }));
  return ask(`Start ${c.from && c.to ? `${c.from} → ${c.to}` : c.id}?`, body, { ok: `Start in ${modeText} mode` });
}

function eventRow(e) {
  const { seq, t, run, type, scan, ...rest } = e;
  void scan;
  const detail = Object.entries(rest).map(([k, v]) => `${k}: ${typeof v === 'object' ? JSON.stringify(v) : v}`).join(', ');
  return h('tr', { class: `ev ${type}`, 'data-seq': seq },
    h('td', { text: seq }), h('td', { text: num(t, 1) }), h('td', { text: run || '' }),
    h('td', { text: type }), h('td', { text: detail }));
}

/// Newest first, at most 200 rows; only new events are added (a full rebuild after a restart).
function renderEvents() {
  const tb = $('events');
  const list = live.events;
  const top = tb.firstElementChild ? Number(tb.firstElementChild.dataset.seq) : -1;
  const newest = list.length ? list[list.length - 1].seq : -1;
  if (top > newest || (top >= 0 && !list.some((e) => e.seq === top))) tb.textContent = '';
  const shown = tb.firstElementChild ? Number(tb.firstElementChild.dataset.seq) : -1;
  const fresh = [];
  for (let k = list.length - 1; k >= 0 && list[k].seq > shown && fresh.length < 200; k--) fresh.push(list[k]);
  const frag = document.createDocumentFragment();
  for (const e of fresh) frag.append(eventRow(e));
  tb.prepend(frag);
  while (tb.childElementCount > 200) tb.lastElementChild.remove();
}

// ---- Live wiring ---------------------------------------------------------------------------

/// While the connection is lost, every control that acts on the plant or a run is disabled:
/// what it would act on is not current. Those this disabled are enabled again on reconnection,
/// before the page renders afresh (which gates them as usual). Viewing stays possible.
const ACTING = ['.commands', '#mode-chart', '#pending', '#manual', '#macro-modes', '#alarms', '#faceplates',
  '#mpc-faceplates', '#library', '#dialog'].map((s) => `${s} button, ${s} input, ${s} select`).join(', ')
  .replace('#mode-chart button, #mode-chart input, #mode-chart select', '#mode-chart');
function setOffline(off) {
  for (const el of document.querySelectorAll(ACTING)) {
    if (el.id === 'dialog-cancel') continue;  // (a dialog can always be cancelled)
    if (off && !el.disabled) {
      el.disabled = true;
      el.dataset.offline = '1';
    } else if (!off && el.dataset.offline) {
      el.disabled = false;
      delete el.dataset.offline;
    }
  }
}

live.addEventListener('connection', () => {
  renderHeader();
  setOffline(!live.connected);
  if (live.connected) loadStatic();
  else if (session.access_control) get('/session');  // an ended session goes to the login page
});
live.addEventListener('retry', () => {
  if (session.access_control) get('/session');  // refused for its credentials: to the login page
});

live.addEventListener('change', (e) => {
  const t0 = performance.now();
  stats.updates++;
  if (trend) trend.push(live.time, live.tags);
  const run = live.currentRun();
  const activeKey = run ? JSON.stringify([run.id, run.active_steps.map((a) => a.id), run.predicted_tables]) : '';
  const runKey = run ? `${run.id}:${run.run_state}` : '';
  render(false);
  if (e.detail.gradeChanged) renderLibrary();
  if (e.detail.alarmsChanged) renderAlarms();
  if (e.detail.events.length || e.detail.runsChanged) renderEvents();
  if (runKey !== lastRunKey) {
    lastRunKey = runKey;
    renderLibrary();
    refreshGrades();
  }
  if (activeKey !== lastActiveKey) {
    lastActiveKey = activeKey;
    if (run && trend) {
      // Only the answer to the latest request counts (answers may come out of order); a failed
      // one is asked again at the next push.
      const ask = ++predictedAsked;
      get(`/runs/${encodeURIComponent(run.id)}/trend?since=${live.time}`).then((r) => {
        if (ask !== predictedAsked) return;
        if (r.ok && trend) trend.setPredicted(r.body.predicted);
        else lastActiveKey = '';
      });
    }
  }
  stats.lastMs = performance.now() - t0;
  stats.maxMs = Math.max(stats.maxMs, stats.lastMs);
  if (stats.times.length < 5000) stats.times.push(stats.lastMs);
});

live.addEventListener('tick', () => {
  renderAlarmSummary();  // (the oldest unacknowledged alarm's age moves on)
  if (live.connected && performance.now() - live.lastMessageAt > 5000) {
    $('connection').textContent = 'live (no change for 5 s)';
  }
});

// ---- Who is logged in -----------------------------------------------------------------------

function renderUser() {
  const u = $('user');
  if (!session.access_control) {
    u.textContent = 'access control off';
    u.title = 'the server runs without a store: no users, every request acts as admin';
    $('logout').hidden = true;
  } else {
    u.textContent = `${session.user} (${session.role})`;
    u.title = session.via === 'session' ? 'logged in' : session.via;
    $('logout').hidden = session.via !== 'session';
  }
  // Breakpoints and single scans are for engineers: shown only to those who may use them.
  for (const e of document.querySelectorAll('.engineer')) e.hidden = !can('command.break');
  const note = $('role-note');
  const denied = ['command.hold', 'command.step', 'loop.write'].map(refusal).filter(Boolean);
  note.hidden = !denied.length;
  note.textContent = denied.length ? `Signed in as ${session.user} (role ${session.role}): ${denied[0]}.` : '';
}
$('logout').addEventListener('click', () => logout());

setInterval(refreshGrades, 10000);
loadSession().then((ok) => {
  if (!ok) return;
  renderUser();
  live.start();
});
