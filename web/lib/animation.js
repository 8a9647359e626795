// The isorig library's animation entry (`isorig/clips`, built as
// lib/isorig-clips.js): play a clip made for another humanoid skeleton on a
// rig the core made, and write it into the GLB.
//
//   import { readClipFile, retargetOnto, bakeAnimation, nodeIndices } from 'isorig/clips';
//   const { source, clips } = await readClipFile('walk.bvh', bytes);  // .glb .gltf .vrma .bvh .fbx
//   const rig = await new GLTFLoader().parseAsync(glb.buffer, '');    // the core's GLB, any bone names
//   const { clip, report } = retargetOnto(clips[0], source, rig.scene);
//   new THREE.AnimationMixer(rig.scene).clipAction(clip).play();
//   const withClip = bakeAnimation(glb, clip, nodeIndices(rig));       // GLB bytes with the animation
export { CLIP_EXTENSIONS, isClipBlob, isClipFile, readClipFile, retargetOnto } from './clips.js';
export { bonesByRole, jointsUnder, mainChild, matchBones, onRest, restRotations, retargetClip, roleOf } from './retarget.js';
export { namingOf } from './bone-names.js';
export { bakeAnimation, nodeIndices, parseGlb, writeGlb } from './bake.js';
