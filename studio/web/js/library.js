// Glove library builder (seed 000): a 3-D hand shows a preset pose (the simulator's hand model,
// keypoints from the server); arrow keys flip through the presets, dragging rotates the hand;
// the user holds the glove the same way and Capture adds a library entry (the glove's live
// identifier labelled with the shown pose and rotation). Match mode mirrors the glove: the
// hand shows the pose the glove app matched, at its rotation.
import * as THREE from '../vendor/three.module.js';
import { Studio, navigation, showError } from './studio.js';
import { createView } from './view3d.js';
navigation('library.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));

const { renderer, scene } = createView($('hand'), { distance: 520 });
const sun = new THREE.DirectionalLight(0xffffff, 1.2); sun.position.set(200, 300, 500); scene.add(sun);
const hand = new THREE.Group();
scene.add(hand);
const joint = new THREE.MeshStandardMaterial({ color: 0xf0f0f0 });
const tipColors = [0xff3030, 0x30c030, 0x3060ff, 0xffd020, 0xd040d0];

let poses = [], bones = [], index = 0;
const rotation = [0, 0, 0];
const state = { pose: '', index: 0, rotation, captures: 0 };
window.libraryState = state;

function build(p) {
  hand.clear();
  const pts = p.keypoints.map(([x, y, z]) => new THREE.Vector3(x, -y, -z));
  pts.forEach((v, i) => {
    const isTip = i > 0 && i % 4 === 0;
    const m = new THREE.Mesh(new THREE.SphereGeometry(isTip ? 9 : 7, 16, 12),
      isTip ? new THREE.MeshStandardMaterial({ color: tipColors[i / 4 - 1] }) : joint);
    m.position.copy(v); hand.add(m);
  });
  for (const [a, b] of bones) {
    const d = new THREE.Vector3().subVectors(pts[b], pts[a]);
    const c = new THREE.Mesh(new THREE.CylinderGeometry(5, 5, d.length(), 10), joint);
    c.position.copy(pts[a]).addScaledVector(d, 0.5);
    c.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), d.clone().normalize());
    hand.add(c);
  }
}
function show(i) {
  if (!poses.length) return;
  index = (i + poses.length) % poses.length;
  state.pose = poses[index].name; state.index = index;
  build(poses[index]);
  $('pose').textContent = state.pose;
  $('pose-index').textContent = `${index + 1} of ${poses.length}`;
}
function applyRotation() {
  hand.rotation.set(THREE.MathUtils.degToRad(rotation[0]), THREE.MathUtils.degToRad(rotation[1]), THREE.MathUtils.degToRad(rotation[2]));
  $('rotation').textContent = rotation.map((r) => r.toFixed(0)).join(', ');
}

document.addEventListener('keydown', (e) => {
  if (e.target.tagName === 'INPUT' && e.target.type === 'text') return;
  if (e.key === 'ArrowRight' || e.key === 'ArrowDown') { show(index + 1); e.preventDefault(); }
  if (e.key === 'ArrowLeft' || e.key === 'ArrowUp') { show(index - 1); e.preventDefault(); }
});
let dragFrom = null;
renderer.domElement.onmousedown = (e) => { dragFrom = [e.clientX, e.clientY]; };
window.addEventListener('mouseup', () => { dragFrom = null; });
window.addEventListener('mousemove', (e) => {
  if (!dragFrom) return;
  rotation[1] = Math.round(rotation[1] + (e.clientX - dragFrom[0]) * 0.5);
  rotation[0] = Math.round(rotation[0] + (e.clientY - dragFrom[1]) * 0.5);
  dragFrom = [e.clientX, e.clientY];
  applyRotation();
});
studio.on('events', (m) => {
  for (const e of m.events) {
    if (e.type !== 'pose') continue;
    $('matched').textContent = `glove matched: ${e.label} (distance ${e.score.toFixed(3)}, ${e.data.colors} colours)`;
    if ($('match').checked) {
      const i = poses.findIndex((p) => p.name === e.label);
      if (i >= 0 && i !== index) show(i);
      [rotation[0], rotation[1], rotation[2]] = e.data.rotation; applyRotation();
    }
  }
});
$('capture').onclick = () => studio.command('library_capture', { library: $('library').value, pose: state.pose, rotation })
  .then((r) => { state.captures++; state.lastCapture = r; $('msg').className = 'ok'; $('msg').textContent = `${r.pose}: entry ${r.entries} in ${r.path} (${r.colors_seen} colours seen)`; })
  .catch((e) => showError($('msg'), e));
studio.ensureApp('glove').then(() => studio.command('poses')).then((r) => { poses = r.poses; bones = r.bones; show(0); applyRotation(); })
  .catch((e) => showError($('msg'), e));
