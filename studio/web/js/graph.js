// Graph drawing (seed 003 §5): the desk app's spring embedder; a touch on a node grabs it and
// the node follows the tracked finger. The layout comes from the app's "graph" status events
// (graph_events=true), drawn here as the screen shows it.
import { Studio, navigation, statsLine, showError } from './studio.js';
navigation('graph.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));
const svg = $('graph');
const state = { nodes: {}, first: {}, drags: 0, finger: null, layouts: 0, lastFrame: -1 };
window.graphState = state;
const NS = 'http://www.w3.org/2000/svg';

function draw(layout) {
  const [w, h] = layout.screen_size;
  svg.setAttribute('viewBox', `0 0 ${w} ${h}`);
  svg.innerHTML = '';
  const at = {};
  for (const n of layout.nodes) at[n.id] = n;
  for (const [a, b] of layout.edges) {
    const l = document.createElementNS(NS, 'line');
    l.setAttribute('x1', at[a].x); l.setAttribute('y1', at[a].y); l.setAttribute('x2', at[b].x); l.setAttribute('y2', at[b].y);
    l.setAttribute('stroke', '#7aa2ff'); l.setAttribute('stroke-width', 4); svg.appendChild(l);
  }
  for (const n of layout.nodes) {
    const c = document.createElementNS(NS, 'circle');
    c.setAttribute('cx', n.x); c.setAttribute('cy', n.y); c.setAttribute('r', 22); c.setAttribute('fill', '#ffd060');
    c.dataset.id = n.id; svg.appendChild(c);
    const t = document.createElementNS(NS, 'text');
    t.setAttribute('x', n.x); t.setAttribute('y', n.y + 7); t.setAttribute('text-anchor', 'middle'); t.setAttribute('font-size', 20);
    t.textContent = n.id; svg.appendChild(t);
  }
  if (state.finger) {
    const f = document.createElementNS(NS, 'circle');
    f.setAttribute('cx', state.finger[0]); f.setAttribute('cy', state.finger[1]); f.setAttribute('r', 12);
    f.setAttribute('fill', state.touching ? '#ff4040' : 'none'); f.setAttribute('stroke', '#ff4040'); f.setAttribute('stroke-width', 4);
    svg.appendChild(f);
  }
}
studio.on('events', (m) => {
  for (const e of m.events) {
    if (e.type === 'fingertip' && e.screen) { state.finger = e.screen; state.touching = e.data.touching; }
    if (e.type === 'status' && e.label === 'graph') {
      state.layouts++;
      if (e.frame < state.lastFrame) state.first = {};  // a new run (switched, or the source started over)
      state.lastFrame = e.frame;
      for (const n of e.data.nodes) {
        state.nodes[n.id] = [n.x, n.y];
        if (!(n.id in state.first)) state.first[n.id] = [n.x, n.y];
      }
      state.drags = e.data.drags;
      $('drags').textContent = `frame ${e.frame} · node grabs so far: ${e.data.drags}`;
      draw(e.data);
    }
  }
});
async function demo() {
  $('msg').textContent = 'calibrating the simulated screen and starting the desk …';
  const r = await studio.command('graph_demo');
  $('msg').className = 'ok';
  $('msg').textContent = `the hand taps node ${r.drag.node} at (${r.drag.from.map(Math.round)}) and drags it to (${r.drag.to.map(Math.round)})`;
  state.drag = r.drag;
}
$('demo').onclick = () => demo().catch((e) => showError($('msg'), e));
studio.ready.then((h) => {
  if (h.app !== 'desk') demo().catch((e) => showError($('msg'), e));
});
