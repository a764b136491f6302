// The live state of the plant and its runs, kept current by the WebSocket push
// (docs/api.md, "WebSocket push"). A full snapshot on connect, then updates with a sequence
// number that increases by one per message; on a gap or a lost connection the client
// reconnects with ?since=<last event seq> so that no event is lost, and the snapshot it gets
// replaces everything else.

const MAX_EVENTS = 500;

export class Live extends EventTarget {
  constructor(url = defaultUrl()) {
    super();
    this.url = url;
    this.tags = {};
    this.runs = [];
    this.alarms = [];
    this.events = [];
    this.loop = null;
    this.currentGrade = undefined; // the push's: a grade's name, null between grades, undefined not yet
    this.time = 0;
    this.seq = null;
    this.eventSeq = null;
    this.connected = false;
    this.lastMessageAt = 0;
    this.retry = 0;
    this.ws = null;
    this.stopped = false;
  }

  start() {
    this.stopped = false;
    this.connect();
    // A silent connection (no message for 5 s although updates come every 50 ms when
    // anything changes) is not trusted as stale-free: show it, keep the socket.
    this.watch = setInterval(() => this.emit('tick'), 1000);
  }

  connect() {
    const since = this.eventSeq !== null ? `?since=${this.eventSeq}` : '';
    let ws;
    try {
      ws = new WebSocket(this.url + since);
    } catch {
      this.scheduleReconnect();
      return;
    }
    this.ws = ws;
    ws.onmessage = (m) => this.onMessage(m.data);
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.ws = null;
      if (this.connected) {
        this.connected = false;
        this.emit('connection');
      } else {
        this.emit('retry');  // a failed attempt (the server is down, or refuses the credentials)
      }
      this.scheduleReconnect();
    };
    ws.onerror = () => ws.close();
  }

  scheduleReconnect() {
    if (this.stopped) return;
    const delay = Math.min(2000, 200 * 2 ** Math.min(this.retry, 4));
    this.retry++;
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.connect(), delay);
  }

  reconnectNow() {
    if (this.ws) {
      const ws = this.ws;
      this.ws = null;
      ws.onclose = null;
      ws.onmessage = null;
      ws.close();
    }
    this.connected = false;
    this.emit('connection');
    this.retry = 0;
    this.connect();
  }

  onMessage(text) {
    let m;
    try {
      m = JSON.parse(text);
    } catch {
      return;
    }
    this.lastMessageAt = performance.now();
    if (m.type === 'snapshot') {
      // A restarted server numbers its messages and events from the start again and its
      // plant time starts over: forget what the old one said and resynchronize from scratch.
      const restarted = this.seq !== null &&
        (m.seq < this.seq || (m.event_seq ?? 0) < (this.eventSeq ?? 0) || m.time < this.time - 1);
      if (restarted && this.eventSeq !== null) {
        this.seq = null;
        this.eventSeq = null;
        this.events = [];
        this.time = m.time;
        this.emit('restart');
        this.reconnectNow();
        return;
      }
      this.tags = m.tags || {};
      this.runs = m.runs || [];
      this.alarms = m.alarms || [];
      if (m.loop) this.loop = m.loop;
      if ('current_grade' in m) this.currentGrade = m.current_grade;
      this.mergeEvents(m.events || [], this.eventSeq === null);
      this.seq = m.seq;
      if (m.event_seq !== undefined) this.eventSeq = m.event_seq;
      this.time = m.time;
      const was = this.connected;
      this.connected = true;
      this.retry = 0;
      if (!was) this.emit('connection');
      this.emit('snapshot');
      this.emit('change', { runsChanged: true, alarmsChanged: true, gradeChanged: true, events: m.events || [] });
      return;
    }
    if (m.type !== 'update') return;
    if (this.seq !== null && m.seq !== this.seq + 1) {
      // A message was lost: the state is no longer known to be complete. Start again.
      this.reconnectNow();
      return;
    }
    this.seq = m.seq;
    if (m.event_seq !== undefined) this.eventSeq = m.event_seq;
    this.time = m.time;
    if (m.tags) Object.assign(this.tags, m.tags);
    let runsChanged = false;
    if (m.runs && m.runs.length) {
      runsChanged = true;
      for (const r of m.runs) {
        const k = this.runs.findIndex((o) => o.id === r.id);
        if (k >= 0) this.runs[k] = r;
        else this.runs.push(r);
      }
    }
    const alarmsChanged = Array.isArray(m.alarms);
    if (alarmsChanged) this.alarms = m.alarms;
    if (m.loop) this.loop = m.loop;
    const gradeChanged = 'current_grade' in m;
    if (gradeChanged) this.currentGrade = m.current_grade;
    this.mergeEvents(m.events || [], false);
    this.emit('change', { runsChanged, alarmsChanged, gradeChanged, events: m.events || [] });
  }

  mergeEvents(list, replace) {
    if (replace) this.events = [];
    const known = new Set(this.events.map((e) => e.seq));
    for (const e of list) if (!known.has(e.seq)) this.events.push(e);
    this.events.sort((a, b) => a.seq - b.seq);
    if (this.events.length > MAX_EVENTS) this.events.splice(0, this.events.length - MAX_EVENTS);
  }

  /// The run an operator looks at: the newest one that is not finished, else the newest.
  currentRun() {
    const live = this.runs.filter((r) => ['idle', 'running', 'held'].includes(r.run_state));
    if (live.length) return live[live.length - 1];
    return this.runs.length ? this.runs[this.runs.length - 1] : null;
  }

  value(tag) {
    const t = this.tags[tag];
    return t ? t.value : undefined;
  }

  emit(type, detail) {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}

function defaultUrl() {
  const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${proto}//${location.host}/api/v1/ws`;
}
