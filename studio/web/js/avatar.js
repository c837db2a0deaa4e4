// Avatar: the mocap app's IK skeleton (joint positions from its head and hand events, mm in the
// rig's frame) drawn live in 3-D, drag to turn it; BVH recording starts and stops a take
// (the app writes the file when the take's run ends).
import * as THREE from '../vendor/three.module.js';
import { Studio, navigation, statsLine, showError } from './studio.js';
import { createView } from './view3d.js';
navigation('avatar.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));

const CHAINS = [['Hips', 'Spine', 'Neck', 'Head'], ['LeftShoulder', 'LeftArm', 'LeftForeArm', 'LeftHand'],
  ['RightShoulder', 'RightArm', 'RightForeArm', 'RightHand']];
const { renderer, scene } = createView($('avatar'), { background: 0x101216, distance: 2600, fov: 45, ambient: 0.7 });
const body = new THREE.Group();
scene.add(body);
const grid = new THREE.GridHelper(2000, 10, 0x334, 0x223);
grid.position.y = -900;
scene.add(grid);
const joints = {};
const state = { joints, frames: 0, recorded: null };
window.avatarState = state;
const jointMat = new THREE.MeshBasicMaterial({ color: 0xffcc66 });
const boneMat = new THREE.LineBasicMaterial({ color: 0x99ccff });
let centre = null;

function redraw() {
  body.clear();
  const pts = {};
  for (const [name, p] of Object.entries(joints)) pts[name] = new THREE.Vector3(p[0], -p[1], -p[2]);
  if (!pts.Hips) return;
  if (!centre) centre = pts.Hips.clone();
  for (const [name, v] of Object.entries(pts)) {
    const m = new THREE.Mesh(new THREE.SphereGeometry(name === 'Head' ? 70 : 28, 12, 8), jointMat);
    m.position.copy(v).sub(centre); body.add(m);
  }
  const line = (names) => {
    const vs = names.filter((n) => pts[n]).map((n) => pts[n].clone().sub(centre));
    if (vs.length > 1) body.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(vs), boneMat));
  };
  for (const c of CHAINS) line(c);
  line(['LeftShoulder', 'Neck', 'RightShoulder']);
}
studio.on('events', (m) => {
  let any = false;
  for (const e of m.events) {
    if (e.data && e.data.joints) for (const [name, j] of Object.entries(e.data.joints)) { joints[name] = j.position; any = true; }
    if (e.type === 'status' && e.label === 'recorded') {
      state.recorded = e.data;
      $('rec').textContent = `wrote ${e.data.bvh} (${e.data.frames} frames)`;
    }
    if (e.type === 'warning' && e.label === 'nothing_recorded') $('rec').textContent = e.data.reason;
  }
  if (any) { state.frames++; redraw(); }
});
let drag = null;
renderer.domElement.onmousedown = (e) => { drag = e.clientX; };
window.addEventListener('mouseup', () => { drag = null; });
window.addEventListener('mousemove', (e) => { if (drag === null) return; body.rotation.y += (e.clientX - drag) * 0.01; drag = e.clientX; });

let recording = false;
$('record').onclick = () => {
  const start = !recording;
  state.recorded = null;
  studio.command('record', start ? { name: $('take').value } : { stop: true }).then((r) => {
    recording = start;
    $('record').textContent = recording ? 'Stop recording' : 'Start recording';
    // The take's file is written as its run ends, which may be before this reply arrives.
    if (recording) $('rec').textContent = `recording to ${r.path} …`;
    else if (!state.recorded) $('rec').textContent = 'writing the take …';
  }).catch((e) => showError($('msg'), e));
};
studio.ensureApp('mocap').catch((e) => showError($('msg'), e));
