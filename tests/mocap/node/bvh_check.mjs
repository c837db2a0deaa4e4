// Parses a BVH file with three.js's BVHLoader (an independent parser, as a web avatar or a
// game engine would load it) and prints what it found as one JSON line:
//   {"joints": N (bones that are not end sites), "bones": N, "names": [...],
//    "frames": N, "frame_time": s, "duration": s, "tracks": N}
// Usage: node bvh_check.mjs FILE.bvh   (run from the folder holding node_modules/three)
import { readFileSync } from 'node:fs';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';

const file = process.argv[2];
if (!file) {
  console.error('usage: node bvh_check.mjs FILE.bvh');
  process.exit(2);
}
const text = readFileSync(file, 'utf8');
const result = new BVHLoader().parse(text);
const bones = result.skeleton.bones;
const joints = bones.filter((b) => b.name !== 'ENDSITE');
const times = result.clip.tracks.length ? result.clip.tracks[0].times : [];
const frameTime = times.length > 1 ? times[1] - times[0] : 0;
// Every bone's track must have one key per frame and finite values.
let finite = true;
for (const t of result.clip.tracks) for (const v of t.values) finite = finite && Number.isFinite(v);
console.log(JSON.stringify({
  joints: joints.length,
  bones: bones.length,
  names: joints.map((b) => b.name),
  frames: times.length,
  frame_time: frameTime,
  duration: result.clip.duration,
  tracks: result.clip.tracks.length,
  finite,
}));
