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

function fit(text, max) {
  if (!text) return '';
  return text.length <= max ? text : `${text.slice(0, max - 1)}…`;
}

export function formatSeconds(s) {
  if (s === undefined || s === null || Number.isNaN(s)) return '';
  if (s < 60) return `${s.toFixed(s < 10 ? 1 : 0)} s`;
  const m = Math.floor(s / 60), r = Math.floor(s % 60);
  if (m < 60) return `${m} min ${String(r).padStart(2, '0')} s`;
  return `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, '0')} min`;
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

  /// Draws `level` (one entry of drawing.levels).
  draw(level) {
    this.level = level;
    this.steps.clear();
    this.transitions.clear();
    this.container.textContent = '';
    const svg = el('svg', {
      viewBox: `0 0 ${level.width} ${level.height}`,
      class: 'grafcet',
      role: 'img',
      'aria-label': `chart ${level.label}`,
      'data-level': level.macro,
    });
    svg.style.width = `${level.width}px`;
    // Fit the width of the panel, but never below 80 %: wider charts scroll.
    const avail = this.container.clientWidth || level.width;
    svg.style.maxWidth = level.width * 0.8 > avail ? 'none' : '100%';
    if (level.width * 0.8 > avail) svg.style.width = `${level.width * 0.8}px`;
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
    }
    const tg = el('g', { class: 'transitions' }, svg);
    for (const t of level.transitions) {
      const g = el('g', { class: 'transition', 'data-id': t.id, 'data-testid': `transition-${t.id}` }, tg);
      el('title', {}, g).textContent =
        `${t.id}${t.label ? ` — ${t.label}` : ''}\n${t.text}\n(${t.condition})`;
      el('rect', { x: t.x - 40, y: t.y - 9, width: 80 + 220, height: 18, class: 'hit' }, g);
      el('line', { x1: t.x - t.w / 2, x2: t.x + t.w / 2, y1: t.y, y2: t.y, class: 'tbar' }, g);
      const txt = el('text', { x: t.x + t.w / 2 + 8, y: t.y + 4, class: 'tcond' }, g);
      txt.textContent = fit(t.label && t.text.length > 36 ? t.label : t.text, 40);
      const flag = el('text', { x: t.x - t.w / 2 - 6, y: t.y + 4, class: 'tflag', 'text-anchor': 'end' }, g);
      this.transitions.set(t.id, { g, flag, def: t });
      g.addEventListener('click', () => this.emit('transition', t));
    }
    const sg = el('g', { class: 'steps' }, svg);
    for (const s of level.steps) {
      const x0 = s.x - s.w / 2, y0 = s.y - s.h / 2;
      const g = el('g', { class: `step kind-${s.kind}`, 'data-id': s.id, 'data-testid': `step-${s.id}` }, sg);
      el('title', {}, g).textContent =
        `${s.id}${s.label ? ` — ${s.label}` : ''}${s.text ? `\n${s.text}` : ''}${s.kind === 'macrostep' ? '\n(click to open)' : ''}`;
      el('rect', { x: x0, y: y0, width: s.w, height: s.h, class: 'box' }, g);
      if (s.initial) el('rect', { x: x0 + 3, y: y0 + 3, width: s.w - 6, height: s.h - 6, class: 'inner' }, g);
      if (s.kind === 'macrostep') {
        el('line', { x1: x0, x2: x0 + s.w, y1: y0 + 5, y2: y0 + 5, class: 'inner' }, g);
        el('line', { x1: x0, x2: x0 + s.w, y1: y0 + s.h - 5, y2: y0 + s.h - 5, class: 'inner' }, g);
        g.addEventListener('click', () => this.emit('open', s.id));
      } else {
        g.addEventListener('click', () => this.emit('step', s));
      }
      if (s.enter || s.exit) {
        el('text', { x: x0 + s.w - 5, y: y0 + 12, class: 'corner', 'text-anchor': 'end' }, g)
          .textContent = s.enter && s.exit ? 'in/out' : s.enter ? 'in' : 'out';
      }
      const head = s.label || s.id;
      const chars = Math.floor((s.w - 22) / 6.4);
      el('text', { x: x0 + 8, y: y0 + 17, class: 'sname' }, g).textContent = fit(head, chars - (s.enter || s.exit ? 4 : 0));
      el('text', { x: x0 + 8, y: y0 + 33, class: 'stext' }, g).textContent =
        fit(s.text || (s.label ? s.id : ''), chars + 2);
      el('circle', { cx: x0 + 12, cy: y0 + s.h - 12, r: 4.5, class: 'token' }, g);
      const timer = el('text', { x: x0 + 22, y: y0 + s.h - 8, class: 'timer' }, g);
      this.steps.set(s.id, { g, timer, def: s });
    }
    this.svg = svg;
    this.container.appendChild(svg);
  }

  /// Marks the live state. `info`: {active: Map id→since, pending: Set of transition ids,
  /// enabled: Set, alarmed: Set of step ids, held: bool}.
  mark(info) {
    for (const [id, s] of this.steps) {
      const since = info.active.get(id);
      const on = since !== undefined;
      s.g.classList.toggle('active', on);
      const over = on && s.def.max_time !== undefined && since >= s.def.max_time;
      s.g.classList.toggle('overrun', over);
      s.g.classList.toggle('alarmed', info.alarmed.has(id));
      s.timer.textContent = on ? `active ${formatSeconds(since)}${s.def.max_time !== undefined ? ` / max ${formatSeconds(s.def.max_time)}` : ''}` : '';
    }
    for (const [id, t] of this.transitions) {
      const pending = info.pending.has(id);
      const enabled = info.enabled.has(id);
      t.g.classList.toggle('pending', pending);
      t.g.classList.toggle('enabled', enabled);
      t.flag.textContent = pending ? 'ACK?' : '';
    }
    if (this.svg) this.svg.classList.toggle('held', !!info.held);
  }

  emit(type, detail) {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}
