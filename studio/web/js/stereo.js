// Stereo calibration wizard: capture chessboard views from a stereo source (each pair kept
// when both images see the board), watch the coverage map fill, run the calibration
// (geometry::calibrate_stereo, as `handsight calibrate stereo`) and read its RMS and
// epipolar error; the rig is saved as OUT/stereo.yml.
import { Studio, navigation, statsLine, showError } from './studio.js';
navigation('stereo.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));
const state = { pairs: 0, report: null };
window.stereoState = state;

const reset = () => studio.command('stereo_reset', { board: $('board').value, square_mm: Number($('square').value) })
  .then(() => { state.pairs = 0; $('pairs').textContent = 0; $('coverage').removeAttribute('src'); })
  .catch((e) => showError($('msg'), e));
async function capture() {
  const r = await studio.command('stereo_capture');
  state.pairs = r.pairs;
  $('pairs').textContent = r.pairs;
  $('sides').textContent = `left: ${r.left} · right: ${r.right}${r.kept ? ' · kept' : ''}`;
  $('coverage').src = `data:image/jpeg;base64,${r.coverage}`;
}
$('capture').onclick = () => capture().catch((e) => showError($('msg'), e));
let timer = null;
$('auto').onchange = () => {
  clearInterval(timer);
  if ($('auto').checked) timer = setInterval(() => capture().catch((e) => showError($('msg'), e)), 1000);
};
$('reset').onclick = reset;
$('calibrate').onclick = () => {
  $('result').textContent = 'calibrating …';
  studio.command('stereo_calibrate').then((r) => {
    state.report = r;
    $('result').className = 'ok';
    $('result').textContent = `RMS ${r.stereo_rms_px.toFixed(3)} px · epipolar ${r.epipolar_error_px.toFixed(3)} px · ` +
      `baseline ${r.baseline_mm.toFixed(1)} mm · ${r.pairs_used}/${r.pairs_total} pairs → ${r.path}`;
    $('report').querySelector('tbody').innerHTML = '<tr><th>pair</th><th>used</th><th>RMS px</th><th>epipolar px</th></tr>' +
      r.pairs.map((p) => `<tr><td>${p.name}</td><td>${p.used ? 'yes' : p.reason}</td><td>${(p.rms_px ?? 0).toFixed(3)}</td><td>${(p.epipolar_px ?? 0).toFixed(3)}</td></tr>`).join('');
  }).catch((e) => { $('result').textContent = ''; showError($('msg'), e); });
};
// Matcher tuning: the newest pair rectified and matched with these settings (DisparityParams).
const KEYS = ['algorithm', 'num_disparities', 'block_size', 'uniqueness', 'speckle_window'];
async function match() {
  const params = Object.fromEntries(KEYS.map((k) => [k, $(`d-${k}`).value]));
  const r = await studio.command('disparity', { params });
  state.disparity = r;
  $('disparity').src = `data:image/jpeg;base64,${r.jpeg}`;
  $('d-info').className = 'stats';
  $('d-info').textContent = `frame ${r.frame}: ${(100 * r.valid_fraction).toFixed(1)} % matched in ${r.ms.toFixed(1)} ms (rectified with ${r.rectified_with})`;
}
const matchShown = () => match().catch((e) => showError($('d-info'), e));
$('match').onclick = matchShown;
for (const k of KEYS) $(`d-${k}`).onchange = matchShown;
// Saved into the stereo calibration's "disparity" map (what read_stereo_calibration reads).
$('d-save').onclick = async () => {
  const params = Object.fromEntries(KEYS.map((k) => [k, $(`d-${k}`).value]));
  try {
    const r = await studio.command('disparity_save', { params, name: $('d-name').value });
    state.saved = r;
    $('d-saved').className = 'ok';
    $('d-saved').textContent = `range ${r.disparity.num_disparities}, block ${r.disparity.block_size} → ${r.path}`;
  } catch (e) { showError($('d-saved'), e); }
};
let liveTimer = null;
$('live-d').onchange = () => { clearInterval(liveTimer); if ($('live-d').checked) liveTimer = setInterval(matchShown, 500); };
$('use').onclick = () => studio.command('switch', { app: 'view', source: $('source').value }).then(reset).catch((e) => showError($('msg'), e));
studio.ensureApp('view', $('source').value).then(reset).catch((e) => showError($('msg'), e));
