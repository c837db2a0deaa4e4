// Palette calibration (seed 000 §3.4): freeze a frame, drag a box over a patch, name it; the
// server measures the box (Palette::from_region), returns the colour and the segmentation
// preview of the whole frozen frame; Save writes the palette YAML.
import { Studio, navigation, showError } from './studio.js';
navigation('palette.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
const canvas = $('frozen'), ctx = canvas.getContext('2d');
let frozen = null, drag = null;
window.paletteState = { frozen: false, lastSample: null, saved: null };

function draw() {
  if (frozen) ctx.drawImage(frozen, 0, 0);
  if (drag) {
    ctx.strokeStyle = '#fff'; ctx.lineWidth = 2; ctx.setLineDash([5, 3]);
    ctx.strokeRect(drag.x0, drag.y0, drag.x1 - drag.x0, drag.y1 - drag.y0);
  }
}
function showPalette(p) {
  const body = $('colors').querySelector('tbody');
  body.innerHTML = '';
  for (const c of p.colors) {
    const tr = document.createElement('tr');
    tr.innerHTML = `<td><span style="display:inline-block;width:1em;height:1em;background:hsl(${c.hue_mean},100%,50%)"></span> ${c.name}</td>` +
      `<td>${c.hue_mean.toFixed(1)}°</td><td>${c.hue_std.toFixed(1)}°</td><td>${c.sat_min.toFixed(2)}–${c.sat_max.toFixed(2)}</td>` +
      `<td>${c.val_min.toFixed(2)}–${c.val_max.toFixed(2)}</td><td><button>remove</button></td>`;
    tr.querySelector('button').onclick = () => studio.command('palette_remove', { name: c.name }).then(shown).catch((e) => showError($('msg'), e));
    body.appendChild(tr);
  }
}
function shown(r) {
  if (r.palette) showPalette(r.palette);
  if (r.preview) $('preview').src = `data:image/jpeg;base64,${r.preview}`;
}
async function freeze() {
  await studio.ensureApp('glove');
  const r = await studio.command('freeze');
  const img = new Image();
  img.onload = () => { canvas.width = r.width; canvas.height = r.height; frozen = img; draw(); window.paletteState.frozen = r.frame; };
  img.src = `data:image/jpeg;base64,${r.jpeg}`;
  $('msg').textContent = `frozen frame ${r.frame} (${r.width}×${r.height})`;
  shown(r);
}
function point(e) {
  const b = canvas.getBoundingClientRect();
  return [Math.round((e.clientX - b.left) * canvas.width / b.width), Math.round((e.clientY - b.top) * canvas.height / b.height)];
}
canvas.onmousedown = (e) => { if (!frozen) return; const [x, y] = point(e); drag = { x0: x, y0: y, x1: x, y1: y }; };
canvas.onmousemove = (e) => { if (!drag) return; [drag.x1, drag.y1] = point(e); draw(); };
canvas.onmouseup = () => {
  if (!drag) return;
  const box = [Math.min(drag.x0, drag.x1), Math.min(drag.y0, drag.y1), Math.abs(drag.x1 - drag.x0), Math.abs(drag.y1 - drag.y0)];
  drag = null; draw();
  if (box[2] < 2 || box[3] < 2) return;
  studio.command('palette_sample', { box, name: $('name').value }).then((r) => {
    window.paletteState.lastSample = r;
    $('msg').className = 'ok';
    $('msg').textContent = `${r.color.name}: hue ${r.color.hue_mean.toFixed(1)}° ± ${r.color.hue_std.toFixed(1)}° from box ${box.join(',')}`;
    shown(r);
  }).catch((e) => showError($('msg'), e));
};
$('freeze').onclick = () => freeze().catch((e) => showError($('msg'), e));
$('start-current').onclick = () => studio.command('palette_load', { from: 'current' }).then(shown).catch((e) => showError($('msg'), e));
$('start-empty').onclick = () => studio.command('palette_load', { from: '' }).then(shown).catch((e) => showError($('msg'), e));
$('save').onclick = () => studio.command('palette_save', { name: $('save-name').value, apply: $('apply').checked })
  .then((r) => { window.paletteState.saved = r; $('msg').className = 'ok'; $('msg').textContent = `saved ${r.path}${r.applied ? ' (the glove uses it now)' : ''}`; shown(r); })
  .catch((e) => showError($('msg'), e));
