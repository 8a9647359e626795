// The 3D view: the model (what gets exported) and, in their own group, the
// overlays drawn from an extraction (joints, bones, feature points, centrelines,
// isolines, the working surface coloured by distance from the head). Renders
// only when something changed. Shared by the page (main.js) and the
// <isorig-viewer> element (lib/element.js); `dispose()` releases everything.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { CSS2DObject, CSS2DRenderer } from 'three/addons/renderers/CSS2DRenderer.js';
import { onRest, restRotations } from './retarget.js';
import { colourOf, tierOf } from './lib/confidence.js';
import { twinOf } from './lib/sides.js';

const FEATURES = [
  ['head', 'head', 0xffd400],
  ['hand_l', 'hand L', 0xff5a5a],
  ['hand_r', 'hand R', 0x4aa8ff],
  ['foot_l', 'foot L', 0xff5a5a],
  ['foot_r', 'foot R', 0x4aa8ff],
];
const SIDE_COLOUR = { l: 0xff6b6b, r: 0x57a9ff, c: 0xf2f2f2 };

function side(name) {
  if (name.endsWith('_l')) return 'l';
  if (name.endsWith('_r')) return 'r';
  return 'c';
}

/** Viridis at nine evenly spaced points (dark purple → blue → teal → green → yellow):
 * perceptually uniform and readable without colour vision. */
const VIRIDIS = [
  [0x44, 0x01, 0x54], [0x47, 0x2d, 0x7b], [0x3b, 0x52, 0x8b], [0x2c, 0x72, 0x8e], [0x21, 0x91, 0x8c],
  [0x28, 0xae, 0x80], [0x5e, 0xc9, 0x62], [0xad, 0xdc, 0x30], [0xfd, 0xe7, 0x25],
];
/** The colour for unreached vertices (infinite distance). */
const UNREACHED = new THREE.Color(0x6b6f76);

/** Perceptual ramp for t in [0, 1] (viridis, linear between its sampled points), in sRGB. */
export function viridis(t, target = new THREE.Color()) {
  const x = Math.min(Math.max(t, 0), 1) * (VIRIDIS.length - 1);
  const i = Math.min(Math.floor(x), VIRIDIS.length - 2);
  const f = x - i;
  const [a, b] = [VIRIDIS[i], VIRIDIS[i + 1]];
  return target.setRGB(
    (a[0] + (b[0] - a[0]) * f) / 255,
    (a[1] + (b[1] - a[1]) * f) / 255,
    (a[2] + (b[2] - a[2]) * f) / 255,
    THREE.SRGBColorSpace,
  );
}

/** A colour ramp for level t in [0, 1] (dark blue → teal → yellow). */
export function ramp(t, target = new THREE.Color()) {
  const h = 0.66 - 0.5 * t;
  return target.setHSL(h, 0.85, 0.35 + 0.25 * t);
}

/** A joint marker's tooltip: its name, and the core's confidence in it when there is one. */
function jointLabel(name, tier, confidence) {
  return tier ? `joint ${name} (confidence ${confidence.toFixed(2)})` : `joint ${name}`;
}

/** A three-quarter view of a body facing `front`, its left `across`: turned 0.45 rad towards its left, a little from above. */
function threeQuarter(front, across, up) {
  return front.clone().multiplyScalar(Math.cos(0.45))
    .addScaledVector(across, Math.sin(0.45))
    .addScaledVector(up, 0.18)
    .normalize();
}

export class Viewer {
  constructor(container) {
    this.container = container;
    /** Frames drawn so far (a still view draws none). */
    this.frames = 0;
    this.listeners = new AbortController();
    const signal = this.listeners.signal;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setClearColor(0x1d2127);
    this.canvas = this.renderer.domElement;
    this.canvas.id = 'view';
    container.appendChild(this.canvas);
    this.labels = new CSS2DRenderer();
    this.labels.domElement.className = 'labels';
    container.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
    this.camera.position.set(0, 1, 4);
    this.scene.add(new THREE.HemisphereLight(0xf0f4ff, 0x404048, 1.6));
    this.light = new THREE.DirectionalLight(0xffffff, 1.8);
    this.camera.add(this.light);
    this.light.position.set(1, 2, 1);
    this.scene.add(this.camera);

    /** What export writes: the mesh only. */
    this.model = new THREE.Group();
    this.model.name = 'model';
    /** Everything drawn from the extraction; never exported. */
    this.overlays = new THREE.Group();
    this.overlays.name = 'overlays';
    this.scene.add(this.model, this.overlays);
    this.layers = {};
    this.pickable = [];
    this.xray = true;
    this.material = new THREE.MeshStandardMaterial({
      color: 0xc9b8a6,
      roughness: 0.75,
      metalness: 0,
      side: THREE.DoubleSide,
    });
    this.setXray(true);
    this.distanceView = false;
    this.legend = document.createElement('div');
    this.legend.className = 'distance-legend';
    this.legend.hidden = true;
    container.appendChild(this.legend);

    this.makeControls(new THREE.Vector3(0, 1, 0));
    this.tooltip = document.createElement('div');
    this.tooltip.className = 'tooltip';
    this.tooltip.hidden = true;
    container.appendChild(this.tooltip);
    this.raycaster = new THREE.Raycaster();
    this.canvas.addEventListener('pointermove', (e) => this.hover(e), { signal });
    this.canvas.addEventListener('pointerleave', () => { this.tooltip.hidden = true; }, { signal });
    // Keep the context restorable (preventDefault); three.js re-creates its GPU
    // state on restore, so drawing again is all that is needed.
    this.contextLost = false;
    this.canvas.addEventListener('webglcontextlost', (e) => {
      e.preventDefault();
      this.contextLost = true;
    }, { signal });
    this.canvas.addEventListener('webglcontextrestored', () => {
      this.contextLost = false;
      this.requestRender();
    }, { signal });

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  makeControls(up) {
    this.controls?.dispose();
    this.camera.up.copy(up);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = false;
    this.controls.addEventListener('change', () => this.requestRender());
  }

  resize() {
    const { clientWidth: w, clientHeight: h } = this.container;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h, false);
    this.labels.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    if (this.pending || this.disposed) return;
    this.pending = requestAnimationFrame(() => {
      this.pending = 0;
      this.renderNow();
    });
  }

  renderNow() {
    if (this.disposed || this.contextLost) return;
    this.frames += 1;
    this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
  }

  /** Replace the model with an indexed triangle mesh. */
  setMesh(positions, indices) {
    this.clearRig();
    for (const child of [...this.model.children]) {
      child.geometry?.dispose();
      this.model.remove(child);
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setIndex(new THREE.BufferAttribute(indices, 1));
    geometry.computeVertexNormals();
    geometry.computeBoundingSphere();
    const mesh = new THREE.Mesh(geometry, this.material);
    mesh.name = 'mesh';
    this.model.add(mesh);
    this.mesh = mesh;
    this.requestRender();
  }

  setXray(on) {
    this.xray = on;
    for (const m of [this.material, ...(this.lookMaterials ?? [])]) {
      m.transparent = on || m.userData.opacity < 1;
      m.opacity = (on ? 0.28 : 1) * (m.userData.opacity ?? 1);
      m.depthWrite = !on;
      m.needsUpdate = true;
    }
    // In x-ray mode the skeleton shows through the surface.
    for (const m of this.boneMaterials ?? []) {
      m.depthTest = !on;
      m.needsUpdate = true;
    }
    this.requestRender();
  }

  /** Show or hide one overlay layer: skeleton, features, centrelines, headIsolines, limbIsolines. */
  setLayer(name, visible) {
    this.visibility = { ...this.visibility, [name]: visible };
    this.applyLayerVisibility();
    this.requestRender();
  }

  /** Layers as the toggles say, except that only the skeleton is drawn while posed
   * (the others are measured on the bind pose and would not follow). */
  applyLayerVisibility() {
    for (const [name, group] of Object.entries(this.layers)) {
      group.visible = (this.visibility?.[name] ?? true) && (name === 'skeleton' || !this.posed);
    }
    const features = (this.visibility?.features ?? true) && !this.posed;
    for (const label of this.featureLabels ?? []) label.element.hidden = !features;
  }

  clearOverlays() {
    this.overlays.traverse((o) => {
      o.geometry?.dispose();
      if (o.material && o.material !== this.material) o.material.dispose();
      if (o.isCSS2DObject) o.element.remove();
    });
    this.overlays.clear();
    this.distanceGroup = null;
    this.headIsolineMaterial = null;
    this.layers = {};
    this.pickable = [];
    this.featureLabels = [];
  }

  /** Draw an extraction (see worker.js `pack`). */
  setResult(result, { frame = true } = {}) {
    this.clearOverlays();
    const radius = this.mesh?.geometry.boundingSphere.radius ?? 1;
    const at = (array, i) => new THREE.Vector3(array[3 * i], array[3 * i + 1], array[3 * i + 2]);

    // Skeleton: joints as spheres, bones as cylinders from parent to child.
    const skeleton = this.layer('skeleton');
    const jointGeometry = new THREE.SphereGeometry(radius * 0.016, 16, 12);
    const boneGeometry = new THREE.CylinderGeometry(1, 1, 1, 10, 1);
    boneGeometry.translate(0, 0.5, 0);
    const materials = {};
    const material = (key, colour) => {
      materials[key] ??= new THREE.MeshStandardMaterial({
        color: colour,
        roughness: 0.4,
        emissive: colour,
        emissiveIntensity: 0.35,
        depthTest: !this.xray,
      });
      return materials[key];
    };
    const up = new THREE.Vector3(0, 1, 0);
    this.jointMarkers = [];
    this.boneMarkers = [];
    this.boneThickness = radius * 0.007;
    this.result = result;
    /** The joints as drawn when not posed: the extraction's, or edited (`moveJoint`). */
    this.jointPositions = Float32Array.from(result.joints);
    result.names.forEach((name, j) => {
      const p = at(result.joints, j);
      // Coloured by how sure the core is of the joint; white without a confidence.
      const confidence = result.confidence?.joints?.[name];
      const tier = tierOf(confidence);
      const joint = new THREE.Mesh(jointGeometry, tier
        ? material(`c${tier}`, colourOf(tier))
        : material(`j${side(name)}`, 0xffffff));
      joint.position.copy(p);
      joint.name = name;
      joint.userData.tier = tier;
      joint.userData.confidence = confidence;
      joint.userData.label = jointLabel(name, tier, confidence);
      joint.renderOrder = 3;
      skeleton.add(joint);
      this.pickable.push(joint);
      this.jointMarkers[j] = joint;
      const parent = result.parents[j];
      if (parent < 0) return;
      const q = at(result.joints, parent);
      const length = p.distanceTo(q);
      if (!(length > 0)) return;
      const bone = new THREE.Mesh(boneGeometry, material(`b${side(name)}`, SIDE_COLOUR[side(name)]));
      bone.position.copy(q);
      bone.quaternion.setFromUnitVectors(up, p.clone().sub(q).normalize());
      bone.scale.set(radius * 0.007, length, radius * 0.007);
      bone.userData.label = `bone ${result.names[parent]} → ${name}`;
      bone.renderOrder = 2;
      skeleton.add(bone);
      this.boneMarkers.push({ mesh: bone, parent, child: j });
      this.pickable.push(bone);
    });
    this.boneMaterials = Object.values(materials);

    // The five feature points, labelled.
    const features = this.layer('features');
    const featureGeometry = new THREE.OctahedronGeometry(radius * 0.026);
    /** Where the feature points are drawn: the extraction's, or with the sides swapped (`placeJoints`). */
    this.featurePositions = Float32Array.from(result.features);
    this.featureMarkers = [];
    FEATURES.forEach(([key, text, colour], i) => {
      const marker = new THREE.Mesh(featureGeometry, new THREE.MeshBasicMaterial({ color: colour, depthTest: false }));
      marker.position.copy(at(result.features, i));
      marker.renderOrder = 4;
      marker.userData.label = `feature point: ${text}`;
      const element = document.createElement('div');
      element.className = 'feature-label';
      element.textContent = text;
      element.hidden = this.visibility?.features === false;
      const label = new CSS2DObject(element);
      label.position.set(0, radius * 0.05, 0);
      marker.add(label);
      this.featureLabels.push(label);
      features.add(marker);
      this.featureMarkers.push(marker);
      this.pickable.push(marker);
      void key;
    });

    const debug = result.debug;
    // Centrelines.
    const centrelines = this.layer('centrelines');
    for (const [name, points] of debug?.centrelines ?? []) {
      if (points.length < 2) continue;
      const geometry = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(...p)));
      const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0x7dff9a, depthTest: false }));
      line.renderOrder = 1;
      line.name = `centreline ${name}`;
      centrelines.add(line);
    }

    // Head isolines, coloured by level.
    const head = this.layer('headIsolines');
    const { points, starts, levels } = result.isolines;
    if (levels.length > 0) {
      const maxLevel = levels.reduce((a, b) => Math.max(a, b), 1);
      let segments = 0;
      for (let i = 0; i < levels.length; i++) segments += Math.max(0, starts[i + 1] - starts[i] - 1);
      const position = new Float32Array(segments * 6);
      const colour = new Float32Array(segments * 6);
      const c = new THREE.Color();
      let s = 0;
      for (let i = 0; i < levels.length; i++) {
        ramp(levels[i] / maxLevel, c);
        for (let k = starts[i]; k + 1 < starts[i + 1]; k++) {
          position.set(points.subarray(3 * k, 3 * k + 6), 6 * s);
          colour.set([c.r, c.g, c.b, c.r, c.g, c.b], 6 * s);
          s++;
        }
      }
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(position, 3));
      geometry.setAttribute('color', new THREE.BufferAttribute(colour, 3));
      head.add(new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ vertexColors: true })));
    }

    // Limb isolines (the sections the joints were chosen from).
    const limb = this.layer('limbIsolines');
    for (const [, loops] of debug?.limb_isolines ?? []) {
      const segs = [];
      for (const loop of loops) {
        for (let k = 0; k + 1 < loop.length; k++) segs.push(...loop[k], ...loop[k + 1]);
      }
      if (segs.length === 0) continue;
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(segs, 3));
      limb.add(new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: 0xffa64d, transparent: true, opacity: 0.7 })));
    }

    this.headIsolineMaterial = head.children[0]?.material ?? null;
    this.buildDistance(result.distance);
    this.applyLayerVisibility();
    this.setDistanceView(this.distanceView);

    if (frame) this.orient(result);
    this.requestRender();
  }

  /** The working surface coloured by geodesic distance from the head (hidden until the distance view is on). */
  buildDistance(distance) {
    const group = new THREE.Group();
    group.name = 'distance';
    group.visible = false;
    this.overlays.add(group);
    this.distanceGroup = group;
    this.distanceMax = 0;
    if (!distance || distance.positions.length === 0) return;
    const { positions, triangles, fromHead } = distance;
    let max = 0;
    for (const d of fromHead) if (Number.isFinite(d) && d > max) max = d;
    const colours = new Float32Array(positions.length);
    const c = new THREE.Color();
    for (let i = 0; i < fromHead.length; i++) {
      const d = fromHead[i];
      if (Number.isFinite(d)) viridis(max > 0 ? d / max : 0, c);
      else c.copy(UNREACHED);
      colours[3 * i] = c.r;
      colours[3 * i + 1] = c.g;
      colours[3 * i + 2] = c.b;
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    geometry.setIndex(new THREE.BufferAttribute(triangles, 1));
    geometry.computeVertexNormals();
    // Lit gently (mostly ambient) so the ramp stays readable; pushed back in
    // depth so the isolines lying on it draw on top.
    const material = new THREE.MeshLambertMaterial({
      vertexColors: true,
      side: THREE.DoubleSide,
      polygonOffset: true,
      polygonOffsetFactor: 1,
      polygonOffsetUnits: 1,
    });
    const mesh = new THREE.Mesh(geometry, material);
    mesh.name = 'distance surface';
    group.add(mesh);
    this.distanceMax = max;
  }

  /** Show the working surface coloured by distance from the head instead of the model. */
  setDistanceView(on) {
    this.distanceView = on;
    this.updateView();
  }

  /** What the model shows: the weight view (rigged mesh coloured by one bone's
   * influence) first, else the distance view (not while posed), else the mesh. */
  updateView() {
    const weights = Boolean(this.skinned && this.weightBone);
    const have = Boolean(this.distanceGroup?.children.length);
    const distance = this.distanceView && have && !weights && !this.posed;
    if (this.distanceGroup) this.distanceGroup.visible = distance;
    this.model.visible = !distance;
    for (const part of this.skinnedParts ?? []) part.material = weights ? this.weightMaterial : part.userData.look;
    // Isolines over the ramp are drawn in one light colour, not in their own ramp.
    const iso = this.headIsolineMaterial;
    if (iso) {
      iso.vertexColors = !distance;
      iso.transparent = distance;
      iso.opacity = distance ? 0.45 : 1;
      iso.needsUpdate = true;
    }
    this.legend.hidden = !(distance || weights);
    const span = (props) => Object.assign(document.createElement('span'), props);
    if (distance) {
      const max = this.distanceMax;
      const digits = max >= 100 ? 0 : max >= 10 ? 1 : 2;
      this.legend.replaceChildren(
        span({ textContent: 'distance from head' }),
        span({ className: 'bar' }),
        span({ className: 'ends', textContent: `0 … ${max.toFixed(digits)}` }),
      );
    } else if (weights) {
      this.legend.replaceChildren(
        span({ textContent: `influence of ${this.weightBone}` }),
        span({ className: 'bar' }),
        span({ className: 'ends', textContent: '0 … 1' }),
      );
    }
    this.requestRender();
  }

  // ---- the rigged mesh: pose preview and weight view ------------------------

  /**
   * Show the skinned mesh of a loaded GLB (`gltf.scene` from three's GLTFLoader,
   * canonical bone names) in place of the plain mesh. The plain mesh stays as
   * `this.mesh` (hidden) for framing.
   */
  setRig(scene) {
    this.clearRig();
    // One skinned mesh per material (primitive), all on one skeleton.
    const parts = [];
    scene.traverse((o) => {
      if (o.isSkinnedMesh) parts.push(o);
    });
    const skinned = parts[0];
    if (!skinned) throw new Error('the GLB has no skinned mesh');
    this.lookMaterials = [];
    for (const part of parts) {
      part.userData.look = this.lookOf(part.material);
      if (part.material !== part.userData.look) part.material.dispose?.();
      part.material = part.userData.look;
      // The posed mesh leaves its bind-pose bounds.
      part.frustumCulled = false;
    }
    this.setXray(this.xray);
    this.skinnedParts = parts;
    skinned.name = 'rigged mesh';
    scene.name = 'rig';
    this.rig = scene;
    this.skinned = skinned;
    this.bones = new Map(skinned.skeleton.bones.map((b) => [b.name, b]));
    this.restPose = new Map(skinned.skeleton.bones.map((b) => [b, b.quaternion.clone()]));
    // Rest world rotations: the bones have frames along them (not the identity).
    this.restWorld = restRotations(scene);
    this.weightMaterial ??= new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide });
    if (this.mesh) this.mesh.visible = false;
    this.model.add(scene);
    this.posed = false;
    this.applyLayerVisibility();
    this.setWeightView(this.weightBone ?? null);
  }

  /**
   * What a part of the rig is drawn with: the file's own material when it has
   * one (an OBJ's, with its texture and colour, in the viewer's shading), else
   * the viewer's.
   */
  lookOf(material) {
    if (!material?.name) return this.material;
    const look = this.material.clone();
    look.color.copy(material.color ?? new THREE.Color(1, 1, 1));
    look.map = material.map ?? null;
    look.userData.opacity = material.opacity ?? 1;
    look.name = material.name;
    this.lookMaterials.push(look);
    return look;
  }

  clearRig() {
    if (!this.rig) return;
    this.rig.traverse((o) => {
      o.geometry?.dispose();
      o.skeleton?.dispose();
    });
    for (const m of this.lookMaterials ?? []) {
      m.map?.dispose();
      m.dispose();
    }
    this.lookMaterials = [];
    this.skinnedParts = [];
    this.rig.removeFromParent();
    this.rig = null;
    this.skinned = null;
    this.bones = new Map();
    this.posed = false;
    if (this.mesh) this.mesh.visible = true;
    this.followPose();
    this.applyLayerVisibility();
  }

  /**
   * Pose the rig: `rotations` Map bone name → Quaternion in the model's frame
   * carried by the parents (pose.js), put on top of the bone's rest frame; bones not named
   * return to the bind pose (an empty map is the bind pose). The skeleton
   * overlay follows; the other overlays hide while posed.
   */
  setPose(rotations) {
    if (!this.skinned) return;
    const none = new THREE.Quaternion();
    for (const [bone, rest] of this.restPose) {
      const turn = rotations.get(bone.name);
      bone.quaternion.copy(turn ? onRest(turn, rest, this.restWorld.get(bone.parent) ?? none) : rest);
    }
    this.posed = rotations.size > 0;
    this.rig.updateMatrixWorld(true);
    this.followPose();
    this.applyLayerVisibility();
    this.updateView();
  }

  /** Move the joint and bone markers to the posed bones (or back to the extraction). */
  followPose() {
    if (!this.jointMarkers || !this.result) return;
    const names = this.result.names;
    const p = new THREE.Vector3();
    const positions = names.map((name, j) => {
      const bone = this.posed ? this.bones?.get(name) : null;
      if (bone) return bone.getWorldPosition(p.clone());
      return p.clone().fromArray(this.jointPositions, 3 * j);
    });
    this.jointMarkers.forEach((marker, j) => marker?.position.copy(positions[j]));
    const up = new THREE.Vector3(0, 1, 0);
    for (const { mesh, parent, child } of this.boneMarkers) {
      const a = positions[parent];
      const b = positions[child];
      const length = a.distanceTo(b);
      if (!(length > 0)) continue;
      mesh.position.copy(a);
      mesh.quaternion.setFromUnitVectors(up, b.clone().sub(a).normalize());
      mesh.scale.set(this.boneThickness, length, this.boneThickness);
    }
  }

  /** Colour the rigged mesh by the influence (0 → 1, viridis) of one joint's bones; null turns it off. */
  setWeightView(boneName) {
    this.weightBone = boneName;
    if (this.skinned && boneName) {
      const geometry = this.skinned.geometry;
      const index = this.skinned.skeleton.bones.findIndex((b) => b.name === boneName);
      const joints = geometry.getAttribute('skinIndex');
      const weights = geometry.getAttribute('skinWeight');
      const colours = new Float32Array(joints.count * 3);
      const c = new THREE.Color();
      for (let v = 0; v < joints.count; v++) {
        let w = 0;
        for (let k = 0; k < 4; k++) {
          if (joints.getComponent(v, k) === index) w += weights.getComponent(v, k);
        }
        viridis(w, c);
        colours.set([c.r, c.g, c.b], 3 * v);
      }
      // The parts share their vertices: each gets the same colours.
      const colour = new THREE.BufferAttribute(colours, 3);
      for (const part of this.skinnedParts) part.geometry.setAttribute('color', colour);
    }
    this.updateView();
  }

  /** Move joint `j` (bind pose) to `position`; its markers follow. Re-bind to skin to it. */
  moveJoint(j, position) {
    position.toArray(this.jointPositions, 3 * j);
    this.followPose();
    this.requestRender();
  }

  /** Move every joint (bind pose, flat) and the five feature points to `joints` and `features`; the markers follow. Re-bind to skin to them. */
  placeJoints(joints, features) {
    this.jointPositions.set(joints);
    this.featurePositions.set(features);
    this.featureMarkers.forEach((marker, i) => marker.position.fromArray(features, 3 * i));
    this.followPose();
    this.requestRender();
  }

  /**
   * Each sided joint's colour and confidence exchanged with its twin's, to go
   * with `placeJoints` after a swap of left and right: how sure the core was
   * of a joint goes with the joint, which now has the other name.
   */
  swapJointConfidence() {
    const markers = this.jointMarkers ?? [];
    const byName = new Map(markers.filter(Boolean).map((m) => [m.name, m]));
    for (const marker of byName.values()) {
      if (!marker.name.endsWith('_l')) continue;
      const twin = byName.get(twinOf(marker.name));
      if (!twin) continue;
      [marker.material, twin.material] = [twin.material, marker.material];
      for (const key of ['tier', 'confidence']) {
        [marker.userData[key], twin.userData[key]] = [twin.userData[key], marker.userData[key]];
      }
      for (const m of [marker, twin]) m.userData.label = jointLabel(m.name, m.userData.tier, m.userData.confidence);
    }
    this.requestRender();
  }

  /** The joint marker under a pointer event (its canonical name), or null. */
  jointAt(event) {
    const rect = this.canvas.getBoundingClientRect();
    const pointer = new THREE.Vector2(
      ((event.clientX - rect.left) / rect.width) * 2 - 1,
      -((event.clientY - rect.top) / rect.height) * 2 + 1,
    );
    this.raycaster.setFromCamera(pointer, this.camera);
    const markers = (this.jointMarkers ?? []).filter((m) => m?.parent?.visible);
    const hit = this.raycaster.intersectObjects(markers, false)[0];
    return hit ? hit.object.name : null;
  }

  layer(name) {
    const group = new THREE.Group();
    group.name = name;
    group.visible = this.visibility?.[name] ?? true;
    this.layers[name] = group;
    this.overlays.add(group);
    return group;
  }

  /** Frame the model (bounding sphere) with the body upright: up from pelvis to
   * head snapped to an axis, a three-quarter front view. */
  orient(result) {
    const sphere = this.mesh?.geometry.boundingSphere ?? new THREE.Sphere(new THREE.Vector3(), 1);
    if (tierOf(result.confidence?.skeleton) === 'doubtful') {
      // The head and shoulders of a doubtful skeleton may be anything (a
      // hat's brim taken for the head showed a chibi from above): keep the
      // file's own up, +Y as OBJ and glTF have it, and look from the front
      // (+Z), three-quarter, as for marking the head, hands and feet.
      const up = new THREE.Vector3(0, 1, 0);
      this.frame(sphere, up, threeQuarter(new THREE.Vector3(0, 0, 1), new THREE.Vector3(1, 0, 0), up));
      return;
    }
    const idx = (n) => result.names.indexOf(n);
    const at = (i) => new THREE.Vector3(result.joints[3 * i], result.joints[3 * i + 1], result.joints[3 * i + 2]);
    const body = at(idx('head_top')).sub(at(idx('pelvis')));
    const up = snapToAxis(body);
    let across = at(idx('shoulder_l')).sub(at(idx('shoulder_r')));
    across.addScaledVector(up, -across.dot(up));
    if (across.lengthSq() < 1e-12) across = new THREE.Vector3(1, 0, 0).cross(up).lengthSq() > 0.1 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 0, 1);
    across.normalize();
    const front = new THREE.Vector3().crossVectors(across, up).normalize();
    this.frame(sphere, up, threeQuarter(front, across, up));
  }

  frame(sphere, up = new THREE.Vector3(0, 1, 0), view = new THREE.Vector3(0, 0.15, 1).normalize()) {
    const r = Math.max(sphere.radius, 1e-6);
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    const fit = Math.min(fov, 2 * Math.atan(Math.tan(fov / 2) * this.camera.aspect));
    const distance = (r / Math.sin(fit / 2)) * 1.12;
    this.camera.near = distance / 100;
    this.camera.far = distance * 10;
    this.camera.position.copy(sphere.center).addScaledVector(view, distance);
    this.camera.updateProjectionMatrix();
    this.makeControls(up);
    this.controls.target.copy(sphere.center);
    this.controls.update();
    this.requestRender();
  }

  hover(event) {
    const rect = this.canvas.getBoundingClientRect();
    const pointer = new THREE.Vector2(
      ((event.clientX - rect.left) / rect.width) * 2 - 1,
      -((event.clientY - rect.top) / rect.height) * 2 + 1,
    );
    this.raycaster.setFromCamera(pointer, this.camera);
    const visible = this.pickable.filter((o) => o.parent.visible);
    const hit = this.raycaster.intersectObjects(visible, false)[0];
    if (!hit) {
      this.tooltip.hidden = true;
      return;
    }
    this.tooltip.textContent = hit.object.userData.label;
    this.tooltip.style.left = `${event.clientX - rect.left + 14}px`;
    this.tooltip.style.top = `${event.clientY - rect.top + 10}px`;
    this.tooltip.hidden = false;
  }

  /** Non-background pixels of the last frame (for tests and sanity checks). */
  drawnPixels() {
    this.renderNow();
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth;
    const h = gl.drawingBufferHeight;
    const pixels = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    const [r0, g0, b0] = [0x1d, 0x21, 0x27];
    let count = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      if (Math.abs(pixels[i] - r0) + Math.abs(pixels[i + 1] - g0) + Math.abs(pixels[i + 2] - b0) > 24) count++;
    }
    return { count, total: w * h };
  }

  /** Release everything: listeners, observer, GPU resources and the WebGL context, DOM. */
  dispose() {
    if (this.disposed) return;
    this.disposed = true;
    if (this.pending) cancelAnimationFrame(this.pending);
    this.pending = 0;
    this.listeners.abort();
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.clearRig();
    this.clearOverlays();
    this.weightMaterial?.dispose();
    for (const child of this.model.children) child.geometry?.dispose();
    this.model.clear();
    this.material.dispose();
    this.renderer.dispose();
    // Browsers cap live WebGL contexts per page: give this one back now.
    this.renderer.forceContextLoss();
    this.canvas.remove();
    this.labels.domElement.remove();
    this.tooltip.remove();
    this.legend.remove();
  }
}

function snapToAxis(v) {
  const a = [Math.abs(v.x), Math.abs(v.y), Math.abs(v.z)];
  const k = a.indexOf(Math.max(...a));
  const axis = new THREE.Vector3();
  axis.setComponent(k, Math.sign(v.getComponent(k)) || 1);
  return axis;
}
