// A look at the VRM before it is written: the file the export would write,
// drawn from the front in its own frame (VRM's T-pose, metres, +Y up, facing
// +Z) with its bones, beside what the core said of it (a limb turned far
// enough for its skin to fold).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

/** Draw the VRM file `glb` (Uint8Array) on `canvas`, front view, once. */
export async function drawVrmPreview(canvas, glb) {
  const buffer = glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength);
  const gltf = await new GLTFLoader().parseAsync(buffer, '');
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1d2027);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 2.2));
  const key = new THREE.DirectionalLight(0xffffff, 1.5);
  key.position.set(1, 2, 3);
  scene.add(key);
  scene.add(gltf.scene);
  gltf.scene.updateMatrixWorld(true);
  const bones = new THREE.SkeletonHelper(gltf.scene);
  bones.material.depthTest = false;
  scene.add(bones);
  // Framed from the front (+Z), the whole figure with a margin.
  const box = new THREE.Box3().setFromObject(gltf.scene);
  const size = box.getSize(new THREE.Vector3());
  const centre = box.getCenter(new THREE.Vector3());
  const aspect = canvas.width / canvas.height;
  const half = 0.55 * Math.max(size.y, size.x / aspect);
  const camera = new THREE.OrthographicCamera(-half * aspect, half * aspect, half, -half, 0.01, 100);
  camera.position.set(centre.x, centre.y, box.max.z + 10);
  camera.lookAt(centre.x, centre.y, centre.z);
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setSize(canvas.width, canvas.height, false);
  renderer.render(scene, camera);
  renderer.dispose();
  return { height: size.y, width: size.x };
}
