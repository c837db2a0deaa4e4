// Screen and corners: the pictures the screen calibrations look for, drawn full-screen (the
// desk's 9 circles one after another, the board's four crosshairs).
import { navigation } from './studio.js';
navigation('screen.html');
const canvas = document.getElementById('target'), ctx = canvas.getContext('2d');
let timer = null;
const state = { shown: '', step: 0 };
window.screenState = state;
function clear() { ctx.fillStyle = '#000'; ctx.fillRect(0, 0, canvas.width, canvas.height); }
function circle(i) {
  clear();
  const x = canvas.width * (0.15 + 0.35 * (i % 3)), y = canvas.height * (0.15 + 0.35 * Math.floor(i / 3));
  ctx.fillStyle = '#fff'; ctx.beginPath(); ctx.arc(x, y, 30, 0, 2 * Math.PI); ctx.fill();
  state.shown = 'circle'; state.step = i;
}
function crosshairs() {
  clear();
  ctx.strokeStyle = '#fff'; ctx.lineWidth = 3;
  for (const [x, y] of [[40, 40], [canvas.width - 40, 40], [canvas.width - 40, canvas.height - 40], [40, canvas.height - 40]]) {
    ctx.beginPath(); ctx.moveTo(x - 30, y); ctx.lineTo(x + 30, y); ctx.moveTo(x, y - 30); ctx.lineTo(x, y + 30); ctx.stroke();
  }
  state.shown = 'crosshairs';
}
function stop() { if (timer) clearInterval(timer); timer = null; }
document.getElementById('circles').onclick = () => {
  stop(); let i = 0; circle(0);
  if (canvas.requestFullscreen && document.fullscreenEnabled) canvas.requestFullscreen().catch(() => {});
  timer = setInterval(() => { i = (i + 1) % 9; circle(i); }, 700);
};
document.getElementById('corners').onclick = () => { stop(); crosshairs(); };
document.getElementById('stop').onclick = () => { stop(); clear(); };
circle(4);
