// Screen and corners: the pictures the screen calibrations look for, drawn full-screen (the
// desk's 9 circles one after another, the board's four crosshairs), and the calibrations run
// from here on a source (`calibrate_screen` / `calibrate_corners`): progress per circle or
// corner while the studio captures, then the result and the file written under --out. Cancel
// stops a run before its next frame (`cancel_calibration`): nothing is written.
import { Studio, navigation, showError } from './studio.js';
navigation('screen.html');
const studio = new Studio();
const canvas = document.getElementById('target'), ctx = canvas.getContext('2d');
const msg = document.getElementById('msg'), progressList = document.getElementById('progress');
const resultBody = document.querySelector('#result tbody');
let timer = null;
const state = { shown: '', step: 0, running: '', progress: [], screen: null, corners: null, error: '', cancelled: null };
const cancelButton = document.getElementById('cancel');
window.screenState = state;
function clear() { ctx.fillStyle = '#000'; ctx.fillRect(0, 0, canvas.width, canvas.height); }
function circle(i) {
  clear();
  const x = canvas.width * (0.15 + 0.35 * (i % 3)), y = canvas.height * (0.15 + 0.35 * Math.floor(i / 3));
  ctx.fillStyle = '#fff'; ctx.beginPath(); ctx.arc(x, y, 30, 0, 2 * Math.PI); ctx.fill();
  state.shown = 'circle'; state.step = i;
}
function cross(x, y, colour = '#fff') {
  ctx.strokeStyle = colour; ctx.lineWidth = 3;
  ctx.beginPath(); ctx.moveTo(x - 30, y); ctx.lineTo(x + 30, y); ctx.moveTo(x, y - 30); ctx.lineTo(x, y + 30); ctx.stroke();
}
const cornerAt = (k) => [[40, 40], [canvas.width - 40, 40], [canvas.width - 40, canvas.height - 40], [40, canvas.height - 40]][k];
function crosshairs() {
  clear();
  for (let k = 0; k < 4; ++k) cross(...cornerAt(k));
  state.shown = 'crosshairs';
}
function stop() { if (timer) clearInterval(timer); timer = null; }
// Full screen: the targets with the Cancel button over them (a person calibrating must be able
// to stop without leaving the targets); Escape cancels too.
const stage = document.getElementById('stage');
function fullscreen() { if (stage.requestFullscreen && document.fullscreenEnabled) stage.requestFullscreen().catch(() => {}); }
document.getElementById('circles').onclick = () => {
  stop(); let i = 0; circle(0); fullscreen();
  timer = setInterval(() => { i = (i + 1) % 9; circle(i); }, 700);
};
document.getElementById('corners').onclick = () => { stop(); crosshairs(); };
document.getElementById('stop').onclick = () => { stop(); clear(); };
circle(4);

// Progress from the studio: the next target is drawn as the previous one is captured (a real
// screen shows what the camera must see next; the simulator shows its own).
studio.on('calibration', (p) => {
  state.progress.push(p);
  const li = document.createElement('li');
  li.textContent = p.text;
  if (p.kind === 'screen') {
    if (p.slot < 9) circle(p.slot); else clear();
  } else if (p.kind === 'corners') {
    clear();
    for (let k = 0; k < 4; ++k) cross(...cornerAt(k), k < p.corner || (k === p.corner && p.marked) ? '#4c4' : k === p.corner ? '#f44' : '#555');
    state.shown = 'crosshairs'; state.step = p.corner;
  }
  // A corner being held: one line that grows, replaced by the next.
  const prev = state.progress.at(-2);
  if (p.kind === 'corners' && prev && prev.kind === 'corners' && !prev.marked && prev.corner === p.corner && progressList.lastChild)
    progressList.lastChild.remove();
  progressList.appendChild(li);
});

function row(cells, head = false) {
  const tr = document.createElement('tr');
  for (const c of cells) { const td = document.createElement(head ? 'th' : 'td'); td.textContent = c; tr.appendChild(td); }
  resultBody.appendChild(tr);
}
const fmt = (v, d = 2) => (typeof v === 'number' ? v.toFixed(d) : '—');

async function run(kind, cmd, args) {
  if (state.running) return;
  stop();
  state.running = kind; state.progress = []; state.error = ''; state[kind] = null; state.cancelled = null;
  cancelButton.disabled = false;
  progressList.textContent = ''; resultBody.textContent = '';
  msg.className = 'stats'; msg.textContent = `${kind} calibration on ${args.source}…`;
  if (kind === 'screen') clear(); else crosshairs();
  fullscreen();
  try {
    const r = await studio.command(cmd, args);
    if (r.status === 'cancelled') {
      state.cancelled = r;
      msg.className = 'stats';
      msg.textContent = `${kind} calibration cancelled: nothing written (${r.message})`;
      clear();
      return;
    }
    state[kind] = r;
    msg.className = 'ok';
    if (kind === 'screen') {
      msg.textContent = `screen: ${r.found} of ${r.circles.length} circles, RMS screen residual ${fmt(r.residual_px, 3)} px, plane RMS ${fmt(r.plane_rms_mm, 3)} mm; wrote ${r.path}`;
      row(['circle', 'screen', 'found', 'screen px', 'plane mm'], true);
      for (const c of r.circles)
        row([c.index + 1, `${c.screen[0].toFixed(0)}, ${c.screen[1].toFixed(0)}`, c.found ? 'yes' : `no: ${c.why}`, fmt(c.screen_residual_px, 3), fmt(c.plane_residual_mm, 3)]);
    } else {
      msg.textContent = `corners: homography corner error ${fmt(r.residual_px, 3)} px, screen ${r.screen_size[0]}x${r.screen_size[1]}${r.plane ? ', plane from both views' : ''}${r.simulated ? ' (marked by the simulator)' : ''}; wrote ${r.path}`;
      row(['corner', 'image px', 'screen px', 'error px'], true);
      r.marks.forEach((m, i) => row([i + 1, `${fmt(m.image[0], 1)}, ${fmt(m.image[1], 1)}`, `${m.screen[0]}, ${m.screen[1]}`, fmt(m.error_px, 3)]));
    }
  } catch (e) {
    state.error = String(e.message || e);
    showError(msg, e);
  } finally {
    state.running = '';
    cancelButton.disabled = true;
    if (document.fullscreenElement) document.exitFullscreen().catch(() => {});
  }
}
document.getElementById('run-screen').onclick = () => run('screen', 'calibrate_screen', {
  source: document.getElementById('screen-source').value, name: document.getElementById('screen-name').value });
document.getElementById('run-corners').onclick = () => run('corners', 'calibrate_corners', {
  source: document.getElementById('corners-source').value, name: document.getElementById('corners-name').value,
  mode: document.getElementById('corners-mode').value });
function cancel() {
  if (!state.running) return;
  cancelButton.disabled = true;
  studio.command('cancel_calibration')
    .then((r) => { if (state.running) { msg.className = 'stats'; msg.textContent = `cancelling the ${r.cancelling} calibration…`; } })
    .catch((e) => showError(msg, e));
}
cancelButton.onclick = cancel;
document.addEventListener('keydown', (e) => { if (e.key === 'Escape') cancel(); });
