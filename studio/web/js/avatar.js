// Avatar: the mocap app's head and hands (3-D, mm) drawn as a front view of the upper body.
import { Studio, navigation, statsLine, showError } from './studio.js';
navigation('avatar.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));
const ctx = $('skeleton').getContext('2d');
const parts = {};
window.avatarState = parts;
function px([x, y]) { return [210 + x * 0.35, 150 + y * 0.35]; }
studio.on('events', (m) => {
  for (const e of m.events) if (e.world && (e.type === 'head' || e.type === 'hand')) parts[e.type === 'head' ? 'head' : `hand${e.id}`] = [e.world[0], e.world[1]];
  ctx.fillStyle = '#101216'; ctx.fillRect(0, 0, 420, 420);
  if (!parts.head) return;
  const [hx, hy] = px(parts.head);
  ctx.strokeStyle = '#9cf'; ctx.lineWidth = 6;
  ctx.beginPath(); ctx.arc(hx, hy, 28, 0, 2 * Math.PI); ctx.stroke();
  const neck = [hx, hy + 40], shoulders = [[hx - 60, hy + 60], [hx + 60, hy + 60]];
  ctx.beginPath(); ctx.moveTo(...neck); ctx.lineTo(hx, hy + 180); ctx.moveTo(...shoulders[0]); ctx.lineTo(...shoulders[1]); ctx.stroke();
  for (const k of Object.keys(parts).filter((k) => k.startsWith('hand'))) {
    const h = px(parts[k]);
    const s = shoulders[h[0] < hx ? 0 : 1];
    ctx.beginPath(); ctx.moveTo(...s); ctx.lineTo(...h); ctx.stroke();
    ctx.fillStyle = '#fc6'; ctx.beginPath(); ctx.arc(h[0], h[1], 12, 0, 2 * Math.PI); ctx.fill();
  }
});
studio.ensureApp('mocap').catch((e) => showError($('msg'), e));
