// Evaluates a part of a transition condition in the browser, from the values the live push
// carries (tags, chart variables, active steps with their times), to show which part of the
// condition a step waits on is still false. The grammar is the chart expression language
// (docs/expressions.md). Anything that cannot be evaluated here gives `null` (shown as unknown);
// the engine's own evaluation always decides what fires.

const FUNCS = {
  abs: Math.abs, sqrt: Math.sqrt, exp: Math.exp, ln: Math.log, log: Math.log,
  log10: Math.log10, log2: Math.log2, sin: Math.sin, cos: Math.cos, tan: Math.tan,
  asin: Math.asin, acos: Math.acos, atan: Math.atan, atan2: Math.atan2, sinh: Math.sinh,
  cosh: Math.cosh, tanh: Math.tanh, floor: Math.floor, ceil: Math.ceil,
  round: (x) => Math.sign(x) * Math.round(Math.abs(x)), trunc: Math.trunc,
  sign: (x) => (Number.isNaN(x) ? NaN : Math.sign(x)), pow: Math.pow,
  min: (...a) => (a.some(Number.isNaN) ? NaN : Math.min(...a)),
  max: (...a) => (a.some(Number.isNaN) ? NaN : Math.max(...a)),
  sum: (...a) => a.reduce((s, v) => s + v, 0),
  avg: (...a) => a.reduce((s, v) => s + v, 0) / a.length,
  clamp: (x, lo, hi) => Math.min(Math.max(x, lo), hi),
  if: (c, a, b) => (truth(c) ? a : b), hypot: Math.hypot,
  fmod: (x, y) => x % y,
};

const truth = (v) => v !== 0 && !Number.isNaN(v);

function tokenize(src) {
  const out = [];
  const re = /\s*(?:([A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*)|((?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)|(>=|<=|==|!=|&&|\|\||[-+*/%^<>!?:(),]))/y;
  let m;
  re.lastIndex = 0;
  while (re.lastIndex < src.length) {
    const at = re.lastIndex;
    m = re.exec(src);
    if (!m) {
      if (/^\s*$/.test(src.slice(at))) break;
      throw new Error(`cannot read '${src.slice(at)}'`);
    }
    if (m[1]) out.push({ k: 'name', v: m[1] });
    else if (m[2]) out.push({ k: 'num', v: Number(m[2]) });
    else if (m[3]) out.push({ k: 'op', v: m[3] });
  }
  return out;
}

/// Compiles `src` into a function of a scope `(name) => number | undefined`.
export function compile(src) {
  const tk = tokenize(src);
  let i = 0;
  const peek = () => tk[i];
  const isOp = (v) => tk[i] && tk[i].k === 'op' && tk[i].v === v;
  const isWord = (v) => tk[i] && tk[i].k === 'name' && tk[i].v === v;
  const expect = (v) => {
    if (!isOp(v)) throw new Error(`expected '${v}'`);
    i++;
  };
  const cond = () => {
    const c = or();
    if (isOp('?')) {
      i++;
      const a = cond();
      expect(':');
      const b = cond();
      return (s) => (truth(c(s)) ? a(s) : b(s));
    }
    return c;
  };
  const or = () => {
    let l = and();
    while (isOp('||') || isWord('or')) {
      i++;
      const a = l, b = and();
      l = (s) => (truth(a(s)) || truth(b(s)) ? 1 : 0);
    }
    return l;
  };
  const and = () => {
    let l = not();
    while (isOp('&&') || isWord('and')) {
      i++;
      const a = l, b = not();
      l = (s) => (truth(a(s)) && truth(b(s)) ? 1 : 0);
    }
    return l;
  };
  const not = () => {
    if (isOp('!') || isWord('not')) {
      i++;
      const a = not();
      return (s) => (truth(a(s)) ? 0 : 1);
    }
    return cmp();
  };
  const CMP = {
    '<': (a, b) => a < b, '<=': (a, b) => a <= b, '>': (a, b) => a > b,
    '>=': (a, b) => a >= b, '==': (a, b) => a === b, '!=': (a, b) => a !== b,
  };
  const cmp = () => {
    const l = add();
    const t = peek();
    if (t && t.k === 'op' && CMP[t.v]) {
      i++;
      const r = add(), f = CMP[t.v];
      return (s) => (f(l(s), r(s)) ? 1 : 0);
    }
    return l;
  };
  const add = () => {
    let l = mul();
    while (isOp('+') || isOp('-')) {
      const op = tk[i++].v, a = l, b = mul();
      l = op === '+' ? (s) => a(s) + b(s) : (s) => a(s) - b(s);
    }
    return l;
  };
  const mul = () => {
    let l = unary();
    while (isOp('*') || isOp('/') || isOp('%')) {
      const op = tk[i++].v, a = l, b = unary();
      l = op === '*' ? (s) => a(s) * b(s) : op === '/' ? (s) => a(s) / b(s) : (s) => a(s) % b(s);
    }
    return l;
  };
  const unary = () => {
    if (isOp('-')) {
      i++;
      const a = unary();
      return (s) => -a(s);
    }
    if (isOp('+')) {
      i++;
      return unary();
    }
    return pow();
  };
  const pow = () => {
    const base = atom();
    if (isOp('^')) {
      i++;
      const e = unary();
      return (s) => Math.pow(base(s), e(s));
    }
    return base;
  };
  const atom = () => {
    const t = tk[i++];
    if (!t) throw new Error('unexpected end');
    if (t.k === 'num') return () => t.v;
    if (t.k === 'op' && t.v === '(') {
      const e = cond();
      expect(')');
      return e;
    }
    if (t.k === 'name') {
      if (t.v === 'true') return () => 1;
      if (t.v === 'false') return () => 0;
      if (t.v === 'pi') return () => Math.PI;
      if (isOp('(')) {
        const f = Object.hasOwn(FUNCS, t.v) ? FUNCS[t.v] : null;
        if (!f) throw new Error(`unknown function ${t.v}`);
        i++;
        const args = [];
        if (!isOp(')')) {
          args.push(cond());
          while (isOp(',')) {
            i++;
            args.push(cond());
          }
        }
        expect(')');
        return (s) => f(...args.map((a) => a(s)));
      }
      const name = t.v;
      return (s) => {
        const v = s(name);
        if (v === undefined || v === null) throw new Unknown(name);
        return Number(v);
      };
    }
    throw new Error(`unexpected '${t.v}'`);
  };
  const e = cond();
  if (i < tk.length) throw new Error(`unexpected '${tk[i].v}'`);
  return e;
}

class Unknown extends Error {}

const cache = new Map();

/// Truth of `src` in `scope`: true, false, or null when it cannot be evaluated here.
export function evaluate(src, scope) {
  let f = cache.get(src);
  if (f === undefined) {
    try {
      f = compile(src);
    } catch {
      f = null;
    }
    cache.set(src, f);
  }
  if (!f) return null;
  try {
    return truth(f(scope));
  } catch {
    return null;
  }
}

/// A scope over the live values: tags, the run's variables and its steps' attributes.
/// `steps` maps the ids of the run's chart to {active, since}.
export function scopeOf(tags, variables, steps) {
  return (name) => {
    const dot = name.lastIndexOf('.');
    if (dot > 0) {
      const obj = name.slice(0, dot), attr = name.slice(dot + 1);
      if (steps.has(obj)) {
        const st = steps.get(obj);
        if (attr === 'x') return st.active ? 1 : 0;
        if (attr === 't') return st.active ? st.since : undefined;
        return undefined;
      }
    }
    if (variables && name in variables) return variables[name];
    const t = tags[name];
    return t ? t.value : undefined;
  };
}
