// The studio's connection: one WebSocket per page (/ws), commands answered by id, frames as
// JPEG blobs, events / stats / status as JSON. Every page imports this module.
const token = new URLSearchParams(location.search).get('token') || sessionStorage.getItem('handsight_token') || '';
if (token) sessionStorage.setItem('handsight_token', token);

export const PAGES = [
  ['index.html', 'Studio'], ['live.html', 'Live'], ['settings.html', 'Settings'], ['palette.html', 'Palette'],
  ['library.html', 'Glove library'], ['graph.html', 'Graph drawing'], ['stereo.html', 'Stereo'],
  ['screen.html', 'Screen & corners'], ['avatar.html', 'Avatar'], ['gestures.html', 'Gestures'],
];

/** The navigation bar at the top of every page (links keep the token). */
export function navigation(current) {
  const nav = document.createElement('nav');
  for (const [href, label] of PAGES) {
    const a = document.createElement('a');
    a.href = href + (token ? `?token=${encodeURIComponent(token)}` : '');
    a.textContent = label;
    if (href === current) a.className = 'current';
    nav.appendChild(a);
  }
  document.body.prepend(nav);
}

export class Studio {
  constructor() {
    this.handlers = { events: [], stats: [], status: [], hello: [], frame: [], calibration: [] };
    this.pending = new Map();
    this.nextId = 1;
    this.frames = 0;
    this.ready = new Promise((resolve) => { this._resolveReady = resolve; });
    this.recent = [];  // the last two frames (the browser test checks that they change)
    window.studio = this;
    this.connect();
  }
  connect() {
    const url = `ws://${location.host}/ws${token ? `?token=${encodeURIComponent(token)}` : ''}`;
    this.ws = new WebSocket(url);
    this.ws.binaryType = 'blob';
    this.ws.onmessage = (m) => this.receive(m);
    this.ws.onclose = () => setTimeout(() => this.connect(), 1000);  // the studio restarted: reconnect
  }
  receive(m) {
    if (typeof m.data !== 'string') {
      this.frames++;
      this.recent = [this.recent[this.recent.length - 1], m.data].filter(Boolean);
      for (const h of this.handlers.frame) h(m.data);
      return;
    }
    let msg;
    try { msg = JSON.parse(m.data); } catch { return; }
    if (msg.type === 'reply' && this.pending.has(msg.id)) {
      const { resolve, reject } = this.pending.get(msg.id);
      this.pending.delete(msg.id);
      (msg.ok ? resolve : reject)(msg.ok ? msg : new Error(msg.error));
      return;
    }
    if (msg.type === 'hello') { this.hello = msg; this._resolveReady(msg); }
    for (const h of this.handlers[msg.type] || []) h(msg);
  }
  on(type, handler) { this.handlers[type].push(handler); }
  /** Sends {"cmd": name, ...args}; resolves with the reply, rejects with its error. */
  async command(name, args = {}) {
    await this.ready;
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.ws.send(JSON.stringify({ cmd: name, id, ...args }));
    });
  }
  /** Shows every frame in `img` (the newest; the server drops what the page cannot take). */
  showFrames(img) {
    let url = null;
    this.on('frame', (blob) => {
      const next = URL.createObjectURL(blob);
      img.onload = () => { if (url) URL.revokeObjectURL(url); url = next; };
      img.src = next;
    });
  }
  /** Makes sure `app` runs (on `source` when given); resolves when it does. */
  async ensureApp(app, source) {
    const hello = await this.ready;
    if (hello.app === app && (source === undefined || hello.source === source)) return hello;
    return this.command('switch', source === undefined ? { app } : { app, source });
  }
}

/** A small status line: fps and per-stage ms from the stats messages. */
export function statsLine(studio, el) {
  studio.on('stats', (s) => {
    el.textContent = `${s.fps.toFixed(1)} fps (source ${s.source_fps}) · frame ${s.frame} · ` +
      s.stages.map((st) => `${st.name} ${st.last_ms.toFixed(2)} ms`).join(' · ');
  });
}

export function showError(el, e) { el.textContent = String(e.message || e); el.className = 'error'; }
