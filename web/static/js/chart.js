// Draws one macro level of a chart's drawing data (charts/layout.h, GET
// /api/v1/library/{id}/drawing) as SVG, and marks the live state on it: active steps with their
// running time, enabled transitions, transitions waiting for an acknowledgement, supervision
// overruns. The static drawing is built once per level; live updates only change classes and
// texts, so that an update takes well under a millisecond.

const NS = 'http://www.w3.org/2000/svg';

function el(name, attrs = {}, parent = null) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

/// A drawn element acts on a click, and on Enter or Space when it has the keyboard focus.
function activate(g, fn) {
  g.addEventListener('click', fn);
  g.addEventListener('keydown', (e) => {
    if (e.key !== 'Enter' && e.key !== ' ') return;
    e.preventDefault();
    if (!e.repeat) fn(); // a held key acts once
  });
}

function fit(text, max) {
  if (!text) return '';
  return text.length <= max ? text : `${text.slice(0, max - 1)}…`;
}

/// `text` in at most `lines` lines of at most `chars` characters, broken at spaces; the last
/// line ends in … when the text does not fit (the whole text is in the element's title).
function wrap(text, chars, lines) {
  const out = [];
  let rest = (text || '').trim();
  while (rest && out.length < lines) {
    if (rest.length <= chars) {
      out.push(rest);
      rest = '';
      break;
    }
    if (out.length === lines - 1) {
      out.push(fit(rest, chars));
      rest = '';
      break;
    }
    let cut = rest.lastIndexOf(' ', chars);
    if (cut < chars / 2) cut = chars;
    out.push(rest.slice(0, cut).trimEnd());
    rest = rest.slice(cut).trimStart();
  }
  return out;
}

/// Characters of 11-12 px text that fit in `px` (a conservative 6.3 px per character).
const charsIn = (px) => Math.max(8, Math.floor(px / 6.3));
const charsWidth = (text) => 6.3 * [...(text || '')].length + 8;

export function formatSeconds(s) {
  if (s === undefined || s === null || Number.isNaN(s)) return '';
  if (s < 60) return `${s.toFixed(s < 10 ? 1 : 0)} s`;
  const m = Math.floor(s / 60), r = Math.floor(s % 60);
  if (m < 60) return `${m} min ${String(r).padStart(2, '0')} s`;
  return `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, '0')} min`;
}

/// Branches that end the run beside the way on — from one step, two or more transitions to
/// final steps that nothing follows (a chart's start checks: "refuse the start: x1 is not …"),
/// when they are drawn right of everything else — can be folded into one line: what normally
/// does not happen takes no width. Returns {ids: Set of their transitions and steps, count,
/// cut: the x left of them} or null when the level has none.
export function foldable(level) {
  const finals = new Set(level.steps.filter((st) => st.final).map((st) => st.id));
  const out = new Map();
  for (const t of level.transitions) for (const f of t.from) out.set(f, [...(out.get(f) || []), t]);
  const ends = (t) => t.to.length > 0 && t.to.every((id) => finals.has(id) && !out.has(id));
  const ids = new Set();
  let count = 0;
  for (const ts of out.values()) {
    const e = ts.filter(ends);
    if (e.length < 2 || e.length === ts.length) continue;
    for (const t of e) {
      ids.add(t.id);
      for (const id of t.to) ids.add(id);
    }
    count += e.length;
  }
  if (!count) return null;
  let cut = Infinity, kept = -Infinity;
  for (const e of [...level.steps, ...level.transitions]) {
    if (ids.has(e.id)) cut = Math.min(cut, e.x - e.w / 2);
    else kept = Math.max(kept, e.x + e.w / 2);
  }
  return cut > kept ? { ids, count, cut } : null;
}

export class ChartView extends EventTarget {
  constructor(container) {
    super();
    this.container = container;
    this.svg = null;
    this.level = null;
    this.steps = new Map();
    this.transitions = new Map();
  }

  /// Draws `level` (one entry of drawing.levels); with `fold` (foldable(level)), those branches
  /// are one line, "+ 6 branches that end the run (show)", that emits 'unfold' when activated.
  draw(level, fold = null) {
    if (fold) {
      const keep = (id) => !fold.ids.has(id);
      const summary = `+ ${fold.count} branches that end the run here (show them)`;
      let right = fold.cut + charsWidth(summary);
      const transitions = level.transitions.filter((t) => keep(t.id));
      for (const t of transitions) right = Math.max(right, t.x + t.w / 2 + 16 + Math.min(200, charsWidth(t.label || t.text)));
      for (const st of level.steps) if (keep(st.id)) right = Math.max(right, st.x + st.w / 2);
      level = {
        ...level,
        steps: level.steps.filter((st) => keep(st.id)),
        transitions,
        links: level.links.filter((l) => keep(l.from) && keep(l.to)),
        bars: level.bars.map((b) => (b.x2 > fold.cut ? { ...b, x2: Math.max(b.x1, fold.cut - 30), folded: summary } : b)),
        width: Math.ceil(right + 40),
      };
    }
    this.level = level;
    this.steps.clear();
    this.transitions.clear();
    this.container.textContent = '';
    const svg = el('svg', {
      viewBox: `0 0 ${level.width} ${level.height}`,
      class: 'grafcet',
      role: 'group',
      'aria-label': `chart ${level.label}`,
      'data-level': level.macro,
    });
    // Drawn at its size (text at 11-12 px): never shrunk to fit, so that it stays readable; a
    // wider level scrolls in its panel, which brings what is active or waiting into view.
    svg.style.width = `${level.width}px`;
    svg.style.maxWidth = 'none';
    const defs = el('defs', {}, svg);
    const arrow = el('marker', {
      id: 'arrow', viewBox: '0 0 10 10', refX: '9', refY: '5', markerWidth: '7',
      markerHeight: '7', orient: 'auto-start-reverse',
    }, defs);
    el('path', { d: 'M0,0 L10,5 L0,10 z', class: 'arrowhead' }, arrow);

    const links = el('g', { class: 'links' }, svg);
    for (const l of level.links) {
      const pts = l.points.map((p) => p.join(',')).join(' ');
      const pl = el('polyline', { points: pts, class: `link${l.back ? ' back' : ''}${l.exception ? ' exception' : ''}` }, links);
      if (l.back) pl.setAttribute('marker-end', 'url(#arrow)');
    }
    const bars = el('g', { class: 'bars' }, svg);
    for (const b of level.bars) {
      if (b.kind.startsWith('parallel')) {
        el('line', { x1: b.x1, x2: b.x2, y1: b.y - 2, y2: b.y - 2, class: 'bar parallel' }, bars);
        el('line', { x1: b.x1, x2: b.x2, y1: b.y + 2, y2: b.y + 2, class: 'bar parallel' }, bars);
      } else {
        el('line', { x1: b.x1, x2: b.x2, y1: b.y, y2: b.y, class: 'bar alternative' }, bars);
      }
      if (b.folded) {
        const g = el('g', { class: 'folded', 'data-testid': 'unfold', tabindex: '0', role: 'button', 'aria-label': b.folded }, bars);
        el('line', { x1: b.x2, x2: b.x2 + 16, y1: b.y, y2: b.y, class: 'bar alternative folded-stub' }, g);
        el('text', { x: b.x2 + 22, y: b.y + 4, class: 'tcond folded-text' }, g).textContent = b.folded;
        activate(g, () => this.emit('unfold'));
      }
    }
    const tg = el('g', { class: 'transitions' }, svg);
    for (const t of level.transitions) {
      const g = el('g', {
        class: 'transition', 'data-id': t.id, 'data-testid': `transition-${t.id}`, tabindex: '0', role: 'button',
        'aria-label': `transition ${t.id}: ${t.label || t.text}`,
      }, tg);
      el('title', {}, g).textContent =
        `${t.id}${t.label ? ` — ${t.label}` : ''}\n${t.text}\n(${t.condition})`;
      el('rect', { x: t.x - 40, y: t.y - 9, width: 80 + 220, height: 18, class: 'hit' }, g);
      el('line', { x1: t.x - t.w / 2, x2: t.x + t.w / 2, y1: t.y, y2: t.y, class: 'tbar' }, g);
      // The condition's words up to the next transition on the same row (or the edge).
      let room = level.width - (t.x + t.w / 2 + 8) - 8;
      for (const o of level.transitions) {
        if (o !== t && Math.abs(o.y - t.y) < 1 && o.x > t.x) room = Math.min(room, o.x - o.w / 2 - (t.x + t.w / 2 + 8) - 10);
      }
      const txt = el('text', { x: t.x + t.w / 2 + 8, y: t.y + 4, class: 'tcond' }, g);
      const words = t.label && t.text.length > charsIn(room) ? t.label : t.text;
      txt.textContent = fit(words, charsIn(room));
      const flag = el('text', { x: t.x - t.w / 2 - 6, y: t.y + 4, class: 'tflag', 'text-anchor': 'end' }, g);
      el('circle', { cx: t.x, cy: t.y - 10, r: 5, class: 'bp' }, g);
      this.transitions.set(t.id, { g, flag, def: t });
      activate(g, () => this.emit('transition', t));
    }
    const sg = el('g', { class: 'steps' }, svg);
    for (const s of level.steps) {
      const x0 = s.x - s.w / 2, y0 = s.y - s.h / 2;
      const g = el('g', {
        class: `step kind-${s.kind}`, 'data-id': s.id, 'data-testid': `step-${s.id}`, tabindex: '0', role: 'button',
        'aria-label': `${s.kind === 'macrostep' ? 'macro step' : 'step'} ${s.id}${s.label ? `: ${s.label}` : ''}${s.text ? `, ${s.text}` : ''}${s.kind === 'macrostep' ? ' (Enter opens it)' : ''}`,
      }, sg);
      el('title', {}, g).textContent =
        `${s.id}${s.label ? ` — ${s.label}` : ''}${s.text ? `\n${s.text}` : ''}${s.kind === 'macrostep' ? '\n(click to open)' : ''}`;
      el('rect', { x: x0, y: y0, width: s.w, height: s.h, class: 'box' }, g);
      if (s.initial) el('rect', { x: x0 + 3, y: y0 + 3, width: s.w - 6, height: s.h - 6, class: 'inner' }, g);
      if (s.kind === 'macrostep') {
        el('line', { x1: x0, x2: x0 + s.w, y1: y0 + 5, y2: y0 + 5, class: 'inner' }, g);
        el('line', { x1: x0, x2: x0 + s.w, y1: y0 + s.h - 5, y2: y0 + s.h - 5, class: 'inner' }, g);
        activate(g, () => this.emit('open', s.id));
      } else {
        activate(g, () => this.emit('step', s));
      }
      if (s.enter || s.exit) {
        el('text', { x: x0 + s.w - 5, y: y0 + 12, class: 'corner', 'text-anchor': 'end' }, g)
          .textContent = s.enter && s.exit ? 'in/out' : s.enter ? 'in' : 'out';
      }
      // The label in up to two lines (three when the step does nothing else), then what it
      // does; the timer below.
      // Three lines: the label (up to two, or three when only the id would follow), then what
      // the step does in the lines left (the id when it does nothing); the timer below.
      const head = s.label || s.id;
      const chars = charsIn(s.w - 16);
      const full = wrap(head, chars - (s.enter || s.exit ? 4 : 0), 3);
      const headLines = s.text || full.length < 3 ? full.slice(0, 2) : full;
      if (headLines.length < full.length) headLines[1] = fit(`${full.slice(1).join(' ')}`, chars);
      let y = y0 + 15;
      for (const line of headLines) {
        el('text', { x: x0 + 8, y, class: 'sname' }, g).textContent = line;
        y += 13;
      }
      const body = s.text || (s.label && headLines.length < 3 ? s.id : '');
      for (const line of wrap(body, chars + 2, 3 - headLines.length)) {
        el('text', { x: x0 + 8, y: y + 1, class: 'stext' }, g).textContent = line;
        y += 13;
      }
      el('circle', { cx: x0 - 9, cy: y0 + 10, r: 5, class: 'bp' }, g);
      el('circle', { cx: x0 + 12, cy: y0 + s.h - 12, r: 4.5, class: 'token' }, g);
      const timer = el('text', { x: x0 + 22, y: y0 + s.h - 8, class: 'timer' }, g);
      this.steps.set(s.id, { g, timer, def: s });
    }
    this.svg = svg;
    this.container.appendChild(svg);
  }

  /// Marks the live state. `info`: {active: Map id→since, pending: Set of transition ids,
  /// enabled: Set, alarmed: Set of step ids, held: bool, ended: how the run ended ('complete',
  /// 'stopped', 'aborted') or null, breaks: Set of step and transition ids with a breakpoint,
  /// paused: the id whose breakpoint holds the run, or null}.
  mark(info) {
    for (const [id, s] of this.steps) {
      const since = info.active.get(id);
      const on = since !== undefined;
      s.g.classList.toggle('active', on);
      const over = on && s.def.max_time !== undefined && since >= s.def.max_time;
      s.g.classList.toggle('overrun', over);
      s.g.classList.toggle('alarmed', info.alarmed.has(id));
      s.g.classList.toggle('break', !!info.breaks && info.breaks.has(id));
      s.g.classList.toggle('paused', info.paused === id);
      // After the run has ended its steps no longer age: the step says how the run ended.
      if (on && info.ended) s.timer.textContent = `run ${info.ended}`;
      else s.timer.textContent = on ? `active ${formatSeconds(since)}${s.def.max_time !== undefined ? ` / max ${formatSeconds(s.def.max_time)}` : ''}` : '';
    }
    for (const [id, t] of this.transitions) {
      const pending = info.pending.has(id);
      const enabled = info.enabled.has(id);
      t.g.classList.toggle('pending', pending);
      t.g.classList.toggle('enabled', enabled);
      t.g.classList.toggle('break', !!info.breaks && info.breaks.has(id));
      t.g.classList.toggle('paused', info.paused === id);
      t.flag.textContent = pending ? 'ACK?' : '';
    }
    if (this.svg) this.svg.classList.toggle('held', !!info.held);
  }

  /// Scrolls the drawing's panel (not the page) so that a step or transition is in view, with
  /// some room around it.
  reveal(kind, id) {
    const e = (kind === 'step' ? this.steps : this.transitions).get(id);
    if (!e || !this.svg) return false;
    const box = this.container, r = e.g.getBoundingClientRect(), c = box.getBoundingClientRect();
    if (!r.width && !r.height) return false; // not laid out yet (hidden)
    const margin = 40;
    if (r.top < c.top + margin || r.bottom > c.bottom - margin)
      box.scrollTop += r.top - c.top - Math.max(margin, (c.height - r.height) / 3);
    if (r.left < c.left + margin || r.right > c.right - margin)
      box.scrollLeft += r.left - c.left - margin;
    return true;
  }

  emit(type, detail) {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}
