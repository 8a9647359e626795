// Export: the skeleton file as it came from the core, and a GLB of the mesh with
// the skeleton as a node hierarchy (one bone node per joint, named after it,
// parents as in the skeleton). Overlays are not exported.
import * as THREE from 'three';
import { GLTFExporter } from 'three/addons/exporters/GLTFExporter.js';

/** `foo.obj` → `foo`; anything without an extension stays as it is. */
export function baseName(fileName) {
  const name = fileName.split(/[\\/]/).pop() || 'model';
  const dot = name.lastIndexOf('.');
  return dot > 0 ? name.slice(0, dot) : name;
}

export function download(data, fileName, type) {
  const blob = data instanceof Blob ? data : new Blob([data], { type });
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = fileName;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** The scene to export: the mesh and a bone hierarchy under one root named `name`. */
export function exportScene(mesh, result, name) {
  const root = new THREE.Group();
  root.name = name;
  const geometry = mesh.geometry.clone();
  geometry.deleteAttribute('normal');
  geometry.computeVertexNormals();
  const out = new THREE.Mesh(
    geometry,
    new THREE.MeshStandardMaterial({ color: 0xc9b8a6, roughness: 0.75, metalness: 0 }),
  );
  out.name = `${name}_mesh`;
  root.add(out);

  const bones = result.names.map((jointName) => {
    const bone = new THREE.Bone();
    bone.name = jointName;
    return bone;
  });
  const world = (j) => new THREE.Vector3().fromArray(result.joints, 3 * j);
  result.names.forEach((_, j) => {
    const parent = result.parents[j];
    if (parent < 0) {
      bones[j].position.copy(world(j));
      root.add(bones[j]);
    } else {
      bones[j].position.copy(world(j).sub(world(parent)));
      bones[parent].add(bones[j]);
    }
  });
  return root;
}

/** GLB bytes (ArrayBuffer). */
export async function exportGlb(mesh, result, name) {
  const scene = exportScene(mesh, result, name);
  return new GLTFExporter().parseAsync(scene, { binary: true });
}
