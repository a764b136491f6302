// Faceplates of the DCS's controller blocks (the MPC, docs/mpc.md "The MPC block"): per
// controlled output its measurement, set point and prediction at the end of the horizon; per
// input its output; the QP's iterations, time, active constraints and fallback; the mode with
// a confirmation; set point entries in auto and output entries in manual (PUT
// /api/v1/blocks/{name}); and the Bode plots of the unconstrained loop (GET .../bode).

import uPlot from '../vendor/uplot/uPlot.esm.js';
import { h } from './dom.js';
import { ownerText } from './api.js';

const HUES = ['#27405f', '#5b3f6b', '#2f5b3c', '#6a4c2a'];
const num = (v, d = 2) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(d) : '—');

/// ctx: {live, put, get, user() (the logged-in user), errorText, ask, gate, needsReason}
export class MpcFaceplates {
  constructor(box, bodeBox, ctx) {
    this.box = box;
    this.bodeBox = bodeBox;
    this.ctx = ctx;
    this.blocks = [];
    this.bodePlot = null;
  }

  /// The blocks of GET /api/v1/blocks; builds their faceplates again.
  set(blocks) {
    this.blocks = blocks || [];
    this.box.textContent = '';
    this.box.hidden = !this.blocks.length;
    for (const b of this.blocks) this.box.append(this.build(b));
    this.bodeBox.hidden = true;
  }

  message(fp, text, takeover = null) {
    const m = fp.querySelector('.fp-msg');
    m.textContent = '';
    m.hidden = !text;
    if (!text) return;
    m.append(h('span', { text }));
    if (takeover) {
      m.append(' ', h('button', {
        type: 'button', class: 'danger', 'data-testid': `mpc-takeover-${fp.dataset.block}`,
        text: 'Take over…', onclick: takeover,
      }));
    }
  }

  /// One write to the block; a refusal is shown beside the faceplate and changes nothing; a
  /// 409 (a set point a running chart writes) offers to take it over after a confirmation.
  async write(fp, body, what) {
    const { put, user, errorText, ask, needsReason } = this.ctx;
    const name = fp.dataset.block;
    const res = await put(`/blocks/${encodeURIComponent(name)}`, { ...body, user: user() });
    if (res.ok) {
      this.message(fp, '');
      return true;
    }
    let text = `${name} ${what} refused: ${errorText(res)}`;
    if (res.status === 409 && !body.takeover) {
      // The body is {sp: {y1: 3}}: the tag is MPC.y1_sp.
      const kind = Object.keys(body).find((k) => k !== 'takeover' && k !== 'reason');
      const z = kind && body[kind] && typeof body[kind] === 'object' ? Object.keys(body[kind])[0] : '';
      const owner = ownerText((this.ctx.live.tags[`${name}.${z}_${kind}`] || {}).owner || '', this.ctx.live.runs);
      text = `${name} ${what} not changed: ${owner} sets it. Take it over to set it yourself.`;
      this.message(fp, text, async () => {
        const ok = await ask(`Take over ${name} ${what}?`,
          `A running chart writes this set point. If you take it over, ${name} ${what} is set as you ` +
          'entered it and the chart no longer writes it for the rest of the run.',
          { ok: `Take over ${name} ${what}`, reason: true, reasonRequired: needsReason('loop.takeover') });
        if (!ok) return;
        await this.write(fp, { ...body, takeover: true, ...(ok.reason ? { reason: ok.reason } : {}) }, what);
      });
    } else {
      this.message(fp, text);
    }
    return false;
  }

  entry(fp, b, kind, name, unit) {
    const input = h('input', {
      type: 'text', inputmode: 'decimal', class: 'fp-input', size: 6, autocomplete: 'off',
      'aria-label': `${b.name} ${name} ${kind.toUpperCase()}`, 'data-testid': `mpc-${kind}-input-${b.name}-${name}`,
    });
    const form = h('form', { class: `fp-entry fp-entry-${kind}` },
      h('label', {}, h('span', { class: 'fp-elabel', text: `${name} ${kind.toUpperCase()}` }), input,
        h('span', { class: 'fp-unit', text: unit })),
      h('button', { type: 'submit', 'data-testid': `mpc-${kind}-set-${b.name}-${name}`, text: 'Set' }));
    form.addEventListener('submit', async (e) => {
      e.preventDefault();
      const raw = input.value.trim().replace(',', '.');
      const x = raw === '' ? NaN : Number(raw);
      if (!Number.isFinite(x)) {
        this.message(fp, `${b.name} ${name} ${kind.toUpperCase()}: enter a number${raw ? `, not '${input.value}'` : ''}`);
        return;
      }
      if (await this.write(fp, { [kind]: { [name]: x } }, `${name} ${kind.toUpperCase()}`)) input.value = '';
    });
    return form;
  }

  build(b) {
    const fp = h('div', { class: 'faceplate mpc', 'data-block': b.name, 'data-testid': `mpc-faceplate-${b.name}` },
      h('div', { class: 'fp-head' }, h('strong', { text: b.name }), ' ',
        h('span', { class: 'fp-mode', 'data-testid': `mpc-mode-${b.name}` })),
      h('div', { class: 'fp-kind', text: `MPC, ${b.control_mode}, h = ${b.sample} s` }),
      h('div', { class: 'fp-desc', text: b.description || '' }));
    const rows = h('tbody', {});
    for (const z of b.controlled) {
      rows.append(h('tr', {},
        h('th', { text: z.name }),
        h('td', { class: 'mpc-pv', 'data-testid': `mpc-pv-${b.name}-${z.name}` }),
        h('td', { class: 'mpc-sp', 'data-testid': `mpc-sp-${b.name}-${z.name}` }),
        h('td', { class: 'mpc-pred', 'data-testid': `mpc-pred-${b.name}-${z.name}` }),
        h('td', { class: 'fp-unit', text: z.unit })));
    }
    for (const u of b.inputs) {
      rows.append(h('tr', {},
        h('th', { text: u.name }),
        h('td', { class: 'mpc-out', colspan: 3, 'data-testid': `mpc-out-${b.name}-${u.name}` }),
        h('td', { class: 'fp-unit', text: u.unit })));
    }
    fp.append(
      h('table', { class: 'mpc-values' },
        h('thead', {}, h('tr', {}, h('th', {}), h('th', { text: 'PV' }), h('th', { text: 'SP' }),
          h('th', { text: 'PRED', title: 'predicted at the end of the horizon' }), h('th', {}))),
        rows),
      h('div', { class: 'mpc-qp', 'data-testid': `mpc-qp-${b.name}` }),
      h('div', { class: 'fp-owner' }),
      h('div', { class: 'fp-ops' },
        h('button', { type: 'button', class: 'fp-toggle', 'data-testid': `mpc-toggle-${b.name}` }),
        h('button', { type: 'button', class: 'mpc-bode-button', 'data-testid': `mpc-bode-${b.name}`, text: 'Bode…' })),
      h('div', { class: 'fp-msg', role: 'alert', 'data-testid': `mpc-msg-${b.name}`, hidden: true }));
    const ops = fp.querySelector('.fp-ops');
    for (const z of b.controlled) ops.append(this.entry(fp, b, 'sp', z.name, z.unit));
    for (const u of b.inputs) ops.append(this.entry(fp, b, 'out', u.name, u.unit));
    ops.querySelector('.fp-toggle').addEventListener('click', () => this.toggle(fp, b));
    ops.querySelector('.mpc-bode-button').addEventListener('click', () => this.showBode(b));
    return fp;
  }

  async toggle(fp, b) {
    const { live, ask } = this.ctx;
    const auto = live.value(`${b.name}.mode`) === 1;
    const outs = b.inputs.map((u) => `${u.name} = ${num(live.value(`${b.name}.${u.name}_out`))} ${u.unit}`).join(', ');
    const text = auto
      ? `${b.name} goes to manual: the pumps stay at ${outs} until you enter others; the set points ` +
        'follow the measurements, and the MPC no longer acts on the plant.'
      : `${b.name} goes to automatic: the MPC takes over from ${outs} and drives the outputs to ` +
        'their set points (which are where the outputs are now), within its constraints.';
    const ok = await ask(`Switch ${b.name} to ${auto ? 'MAN' : 'AUTO'}?`, text,
      { ok: `${b.name} to ${auto ? 'manual' : 'automatic'}` });
    if (!ok) return;
    await this.write(fp, { mode: auto ? 'manual' : 'auto' }, 'mode');
  }

  /// Updates every faceplate from the live tag values.
  render() {
    const { live, gate } = this.ctx;
    for (const fp of this.box.children) {
      const b = this.blocks.find((x) => x.name === fp.dataset.block);
      if (!b) continue;
      const v = (t) => live.value(`${b.name}.${t}`);
      const mode = v('mode');
      const known = mode !== undefined && live.connected;
      const auto = mode === 1;
      fp.querySelector('.fp-mode').textContent = mode === undefined ? '' : auto ? 'AUTO' : 'MAN';
      for (const z of b.controlled) {
        fp.querySelector(`[data-testid="mpc-pv-${b.name}-${z.name}"]`).textContent = num(v(`${z.name}_pv`));
        fp.querySelector(`[data-testid="mpc-sp-${b.name}-${z.name}"]`).textContent = num(v(`${z.name}_sp`));
        fp.querySelector(`[data-testid="mpc-pred-${b.name}-${z.name}"]`).textContent = num(v(`${z.name}_pred`));
      }
      for (const u of b.inputs)
        fp.querySelector(`[data-testid="mpc-out-${b.name}-${u.name}"]`).textContent = num(v(`${u.name}_out`));
      const fallback = ['', 'output constraints softened', 'input held'][v('fallback')] || '';
      fp.querySelector('.mpc-qp').textContent =
        `QP ${num(v('iterations'), 0)} it., ${num(v('solve_us'), 0)} µs, ${num(v('active'), 0)} active` +
        (fallback ? ` — ${fallback}` : '');
      fp.classList.toggle('alarm', !!v('alarm'));
      const owners = b.controlled.map((z) => [z.name, (live.tags[`${b.name}.${z.name}_sp`] || {}).owner])
        .filter(([, o]) => o).map(([n, o]) => `${n} SP set by ${ownerText(o, live.runs)}`);
      fp.querySelector('.fp-owner').textContent = owners.join('; ');
      const toggle = fp.querySelector('.fp-toggle');
      toggle.textContent = auto ? 'to MAN…' : 'to AUTO…';
      gate(toggle, 'loop.write', !known);
      for (const e of fp.querySelectorAll('.fp-entry-sp')) e.hidden = known && !auto;
      for (const e of fp.querySelectorAll('.fp-entry-out')) e.hidden = known && auto;
      for (const el of fp.querySelectorAll('.fp-entry input, .fp-entry button')) gate(el, 'loop.write', !known);
    }
  }

  /// Bode plots of |S| and |T| (dB) per measured output, on a logarithmic frequency axis.
  async showBode(b) {
    const r = await this.ctx.get(`/blocks/${encodeURIComponent(b.name)}/bode`);
    const box = this.bodeBox;
    box.textContent = '';
    box.hidden = false;
    if (!r.ok) {
      box.append(h('p', { class: 'message warn', text: `Bode plots of ${b.name}: ${this.ctx.errorText(r)}` }));
      return;
    }
    const d = r.body;
    const peak = d.sensitivity_peak || {};
    box.append(
      h('div', { class: 'bode-head' },
        h('strong', { text: `${b.name}: the loop while no constraint is active, on the design model` }), ' ',
        h('button', { type: 'button', 'data-testid': 'bode-close', text: 'Close', onclick: () => this.closeBode() })),
      h('div', { class: 'bode-summary', 'data-testid': 'bode-summary',
        text: `${d.stable ? 'stable' : 'UNSTABLE'}, largest pole ${num(d.largest_pole, 3)}; ` +
          `S(1) = ${(d.static_sensitivity || []).map((x) => num(x, 6)).join(', ')}; ` +
          `peak |S| ${num(peak.db, 1)} dB at ${num(peak.w, 3)} rad/s` }));
    const plotEl = h('div', { 'data-testid': 'bode-plot' });
    box.append(plotEl);
    const series = [{ label: 'ω (rad/s)', value: (u, v) => (v == null ? '' : v.toPrecision(3)) }];
    const data = [d.w];
    d.measured.forEach((y, k) => {
      series.push({ label: `|S| ${y}`, stroke: HUES[k % HUES.length], width: 1.5, points: { show: false },
        value: (u, v) => (v == null ? '' : `${v.toFixed(1)} dB`) });
      data.push(d.S_db[y]);
      series.push({ label: `|T| ${y}`, stroke: HUES[k % HUES.length], width: 1, dash: [5, 4], points: { show: false },
        value: (u, v) => (v == null ? '' : `${v.toFixed(1)} dB`) });
      data.push(d.T_db[y]);
    });
    if (this.bodePlot) this.bodePlot.destroy();
    this.bodePlot = new uPlot({
      width: Math.max(320, Math.min(720, box.clientWidth || 600)),
      height: 240,
      series,
      scales: { x: { time: false, distr: 3 } },
      axes: [{ label: 'ω (rad/s)' }, { label: 'dB' }],
      legend: { show: true, live: true },
    }, data, plotEl);
  }

  closeBode() {
    if (this.bodePlot) this.bodePlot.destroy();
    this.bodePlot = null;
    this.bodeBox.textContent = '';
    this.bodeBox.hidden = true;
  }
}

