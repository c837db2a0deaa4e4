// A three.js view in a page element: renderer, scene, a camera looking down -z from `distance`,
// ambient light, and a render loop. The library builder's hand and the avatar use it.
import * as THREE from '../vendor/three.module.js';

export function createView(element, { background = 0x1f2227, distance = 500, fov = 40, ambient = 0.6 } = {}) {
  // preserveDrawingBuffer: screenshots (the browser test) see what was drawn.
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setSize(element.clientWidth, element.clientHeight);
  element.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(background);
  const camera = new THREE.PerspectiveCamera(fov, element.clientWidth / element.clientHeight, distance / 500, distance * 8);
  camera.position.set(0, 0, distance);
  scene.add(new THREE.AmbientLight(0xffffff, ambient));
  (function render() { renderer.render(scene, camera); requestAnimationFrame(render); })();
  return { renderer, scene, camera };
}
