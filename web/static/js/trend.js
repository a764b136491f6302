// Live trends with uPlot: one plot per group of tags (levels with their setpoints, pump
// voltages with the feedforwards), the optimizer's predicted trajectory overlaid as a dotted
// line, and the start and end of the grade change marked on the time axis. History comes from
// GET /api/v1/trend, then every push message appends a sample.

import uPlot from '../vendor/uplot/uPlot.esm.js';

// Hues told apart at a glance (blue, brown, green, violet, teal, olive), dark enough on the
// grey background, and none of them an alarm or attention colour (red, amber, magenta). A set
// point is dashed in the hue of its measurement, a forecast dotted in the hue of its tag.
const HUES = ['#1f5a9e', '#8a4b1c', '#2e7a3a', '#6a3d9a', '#1f7070', '#6b6b1a'];
const MAX_POINTS = 20000;

export class Trend {
  /// `groups`: [{title, unit, tags: [{tag, label, dashed}]}]
  constructor(container, groups, windowSeconds = 300) {
    this.container = container;
    this.groups = groups;
    this.window = windowSeconds;
    this.t = [];
    this.values = new Map(); // tag → array
    this.plots = [];
    this.predicted = [];
    this.marks = { start: null, end: null, planned: null };
    this.pending = false;
    for (const g of groups) for (const s of g.tags) this.values.set(s.tag, []);
    this.build();
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
  }

  build() {
    this.container.textContent = '';
    for (const g of this.groups) {
      const box = document.createElement('div');
      box.className = 'trend';
      const title = document.createElement('div');
      title.className = 'trend-title';
      title.textContent = `${g.title} (${g.unit})`;
      title.append(Object.assign(document.createElement('span'), {
        className: 'trend-key', textContent: '  — measured   - - set point   ··· forecast',
      }));
      box.appendChild(title);
      const latest = document.createElement('div');
      latest.className = 'trend-latest';
      box.appendChild(latest);
      const plotEl = document.createElement('div');
      box.appendChild(plotEl);
      this.container.appendChild(box);
      const series = [{ label: 't (s)', value: (u, v) => (v == null ? '' : v.toFixed(1)) }];
      g.tags.forEach((s, k) => {
        series.push({
          label: s.label || s.tag,
          stroke: HUES[(s.hue ?? k) % HUES.length],
          width: s.dashed ? 1 : 1.5,
          dash: s.dashed ? [5, 4] : undefined,
          value: (u, v) => (v == null ? '' : v.toFixed(2)),
          spanGaps: true,
          points: { show: false },
        });
      });
      const opts = {
        width: this.plotWidth(),
        height: 190,
        series,
        legend: { show: true, live: true },
        cursor: { drag: { x: false, y: false } },
        scales: {
          x: {
            time: false,
            range: (u, min, max) => {
              const end = Math.max(max ?? 0, this.predictedEnd());
              return [min ?? 0, end > (min ?? 0) ? end : (min ?? 0) + 1];
            },
          },
          y: {
            // The data and the predicted trajectory of this plot's tags, with a margin.
            range: (u, min, max) => {
              let lo = min ?? 0, hi = max ?? 1;
              for (const p of this.predicted) {
                if (!g.tags.some((s) => s.tag === p.tag)) continue;
                for (const pt of p.points || []) {
                  lo = Math.min(lo, pt[1]);
                  hi = Math.max(hi, pt[1]);
                }
              }
              const pad = Math.max((hi - lo) * 0.08, 0.1);
              return [lo - pad, hi + pad];
            },
          },
        },
        axes: [
          { stroke: '#333', grid: { stroke: '#b8b8b8', width: 1 }, ticks: { stroke: '#999' } },
          { stroke: '#333', grid: { stroke: '#b8b8b8', width: 1 }, ticks: { stroke: '#999' }, size: 46 },
        ],
        hooks: { draw: [(u) => this.overlay(u, g)] },
      };
      const plot = new uPlot(opts, this.data(g), plotEl);
      this.plots.push({ g, plot, latest });
    }
  }

  plotWidth() {
    const w = this.container.clientWidth || 600;
    return Math.max(320, Math.floor(w / Math.max(1, this.groups.length)) - 16);
  }

  resize() {
    const w = this.plotWidth();
    for (const p of this.plots) p.plot.setSize({ width: w, height: 190 });
  }

  data(g) {
    return [this.t, ...g.tags.map((s) => this.values.get(s.tag))];
  }

  /// Replaces the history with a columnar trend {t, series}.
  load(trend) {
    if (!trend || !Array.isArray(trend.t)) return;
    this.t = trend.t.slice();
    for (const [tag, arr] of this.values) {
      const src = trend.series && trend.series[tag];
      arr.length = 0;
      for (let i = 0; i < this.t.length; i++) arr.push(src ? src[i] ?? null : null);
    }
    this.schedule();
  }

  /// Appends the values of `tags` ({name: {value}}) at plant time `time`.
  push(time, tags) {
    const n = this.t.length;
    if (n && time <= this.t[n - 1]) {
      if (time < this.t[n - 1] - 1) this.clear(); // the plant time went back: a new server
      else return;
    }
    this.t.push(time);
    for (const [tag, arr] of this.values) {
      const v = tags[tag];
      arr.push(v && typeof v.value === 'number' ? v.value : null);
    }
    const cut = this.t.findIndex((x) => x >= time - this.window);
    const drop = Math.max(cut > 0 ? cut : 0, this.t.length - MAX_POINTS);
    if (drop > 0) {
      this.t.splice(0, drop);
      for (const arr of this.values.values()) arr.splice(0, drop);
    }
    this.schedule();
  }

  clear() {
    this.t.length = 0;
    for (const arr of this.values.values()) arr.length = 0;
  }

  predictedEnd() {
    let end = -Infinity;
    for (const p of this.predicted)
      for (const pt of p.points || []) end = Math.max(end, pt[0]);
    return end;
  }

  setPredicted(list) {
    this.predicted = Array.isArray(list) ? list : [];
    this.schedule();
  }

  /// The change's start (its first firing), its planned end (start + horizon) and its end.
  setMarks(start, end, planned = null) {
    if (this.marks.start === start && this.marks.end === end && this.marks.planned === planned) return;
    this.marks = { start, end, planned };
    this.schedule();
  }

  schedule() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      for (const p of this.plots) {
        p.plot.setData(this.data(p.g));
        p.latest.textContent = p.g.tags
          .filter((s) => !s.dashed)
          .map((s) => {
            const arr = this.values.get(s.tag);
            const v = arr.length ? arr[arr.length - 1] : null;
            return `${s.label || s.tag} ${v == null ? '—' : v.toFixed(2)}`;
          })
          .join('   ');
        p.latest.dataset.points = String(this.t.length);
      }
    });
  }

  overlay(u, g) {
    const ctx = u.ctx;
    ctx.save();
    const { left, top, width, height } = u.bbox;
    ctx.beginPath();
    ctx.rect(left, top, width, height);
    ctx.clip();
    // Predicted trajectories of the tags of this plot.
    ctx.setLineDash([2, 3]);
    ctx.lineWidth = 1.5 * devicePixelRatio;
    g.tags.forEach((s, k) => {
      for (const p of this.predicted) {
        if (p.tag !== s.tag || !Array.isArray(p.points)) continue;
        ctx.strokeStyle = HUES[(s.hue ?? k) % HUES.length];
        ctx.beginPath();
        p.points.forEach(([t, v], i) => {
          const x = u.valToPos(t, 'x', true), y = u.valToPos(v, 'y', true);
          if (i === 0) ctx.moveTo(x, y);
          else ctx.lineTo(x, y);
        });
        ctx.stroke();
      }
    });
    // Grade-change start and end.
    ctx.setLineDash([]);
    ctx.strokeStyle = '#222';
    ctx.fillStyle = '#222';
    ctx.lineWidth = 1 * devicePixelRatio;
    ctx.font = `${11 * devicePixelRatio}px sans-serif`;
    for (const [name, t] of [['start', this.marks.start], ['planned end', this.marks.planned], ['end', this.marks.end]]) {
      if (t == null) continue;
      const x = u.valToPos(t, 'x', true);
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + height);
      ctx.stroke();
      ctx.fillText(name, x + 3 * devicePixelRatio, top + 12 * devicePixelRatio);
    }
    ctx.restore();
  }
}
