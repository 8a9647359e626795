// The page's clips: play an animation on the rigged character, with play and
// pause, a timeline and the clip's name. The built-in wave and walk (pose.js)
// are clips like any other; a clip file (glTF/GLB with animations, VRMA, BVH,
// FBX) dropped on the page or picked is retargeted onto the rig
// (lib/clips.js). The clip playing can be baked into the exported GLB.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MOTIONS, boneRotations } from './pose.js';
import { onRest } from './lib/retarget.js';
import { isClipBlob, readClipFile, retargetOnto } from './lib/clips.js';
import { bakeAnimation, nodeIndices } from './lib/bake.js';

/** The built-in motions' periods (seconds): one cycle each, sampled at FPS. */
const BUILT_IN = { wave: 0.9, walk: 1.1 };
const FPS = 30;
/** Clip files over this are refused before reading, as meshes are (a wasm32 tab has 4 GB in all). */
const MAX_CLIP_BYTES = 512 * 1024 * 1024;
/** Longer lists of unmatched bones are cut in the panel (all are in `report`). */
const LIST_AT_MOST = 8;

const FORMAT_WORDS = { gltf: 'glTF', vrma: 'VRM Animation', bvh: 'BVH', fbx: 'FBX' };

const $ = (id) => document.getElementById(id);

/** A built-in motion as a clip on the rig shown (local rotations of its bones). */
function motionClip(name, viewer, frame) {
  const period = BUILT_IN[name];
  const count = Math.round(period * FPS) + 1;
  const times = Array.from({ length: count }, (_, i) => (period * i) / (count - 1));
  const none = new THREE.Quaternion();
  const values = new Map([...viewer.restPose.keys()].map((b) => [b, []]));
  for (const t of times) {
    const turns = boneRotations(MOTIONS[name](t), frame);
    for (const [bone, rest] of viewer.restPose) {
      const turn = turns.get(bone.name);
      const q = turn ? onRest(turn, rest, viewer.restWorld.get(bone.parent) ?? none) : rest;
      values.get(bone).push(...q.toArray());
    }
  }
  const tracks = [...values].map(([b, v]) => new THREE.QuaternionKeyframeTrack(`${b.name}.quaternion`, times, v));
  return new THREE.AnimationClip(name, period, tracks);
}

const listed = (names) => (names.length > LIST_AT_MOST
  ? `${names.slice(0, LIST_AT_MOST).join(', ')} and ${names.length - LIST_AT_MOST} more`
  : names.join(', '));

export class ClipPanel {
  /**
   * viewer: the page's Viewer; rig(): { glb, frame } of the rig shown (or null);
   * showMessage(text, kind): the page's message line; onStart(): a clip goes
   * on the rig (the page's pose sliders go back to zero).
   */
  constructor({ viewer, rig, showMessage, onStart = () => {} }) {
    this.viewer = viewer;
    this.onStart = onStart;
    this.rig = rig;
    this.showMessage = showMessage;
    /** id → { id, label, name, builtIn, source, clip }: what the menu offers. */
    this.entries = new Map();
    for (const name of Object.keys(BUILT_IN)) {
      this.entries.set(name, { id: name, label: `${name} (built in)`, name, builtIn: true });
    }
    /** The clip on the rig: { entry, clip (on the rig), mixer, report }, or null. */
    this.current = null;
    this.time = 0;
    this.playing = false;
    this.frame = 0;
    this.loaded = 0;
    this.fillMenu();
    $('clip-select').addEventListener('change', () => this.select($('clip-select').value, { play: true }));
    $('clip-play').addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    $('clip-time').addEventListener('input', () => this.seek(Number($('clip-time').value)));
    $('clip-file').addEventListener('change', () => {
      const file = $('clip-file').files[0];
      $('clip-file').value = '';
      if (file) this.open(file);
    });
    this.showState();
  }

  /** Whether a clip is on the rig (playing or paused). */
  get active() {
    return Boolean(this.current);
  }

  fillMenu() {
    const options = [...this.entries.values()].map((e) => {
      const o = document.createElement('option');
      o.value = e.id;
      o.textContent = e.label;
      return o;
    });
    $('clip-select').replaceChildren(...options);
    if (this.current) $('clip-select').value = this.current.entry.id;
  }

  /**
   * A dropped file: taken (true) when it is a clip (a .vrma, .bvh, .fbx, or
   * a glTF/GLB holding animations) and a rig is shown; else left to rig (false).
   */
  async takeDrop(file) {
    if (!(await isClipBlob(file))) return false;
    if (!this.rig()) {
      // A glTF with animations and no rig shown yet: a character to rig.
      if (/\.(glb|gltf)$/i.test(file.name)) return false;
      this.showMessage(`Could not play ${file.name}: rig a character first.`);
      return true;
    }
    await this.open(file);
    return true;
  }

  /** Read a clip file, add it to the menu and play it on the rig. */
  async open(file) {
    const fail = (why) => {
      this.showMessage(`Could not play ${file.name}: ${why}.`);
      document.body.dataset.clipError = why;
    };
    if (!this.rig()) return fail('rig a character first');
    if (file.size > MAX_CLIP_BYTES) return fail(`the file is too large (${Math.round(file.size / 2 ** 20)} MB; the limit is ${MAX_CLIP_BYTES / 2 ** 20} MB)`);
    let read;
    try {
      read = await readClipFile(file.name, await file.arrayBuffer());
    } catch (e) {
      return fail(e.message);
    }
    // Retargeting measures the rig in its bind pose; a clip that does not fit gives the old one back.
    const was = this.current && { id: this.current.entry.id, time: this.time, playing: this.playing };
    this.toRest();
    let first;
    try {
      // Checked on the first clip before the file's clips are offered.
      first = retargetOnto(read.clips[0], read.source, this.viewer.rig, { fps: FPS });
    } catch (e) {
      if (was) {
        this.select(was.id, { play: was.playing });
        this.seek(was.time);
      }
      return fail(e.message);
    }
    delete document.body.dataset.clipError;
    this.loaded += 1;
    let firstId = null;
    read.clips.forEach((clip, k) => {
      const id = `file${this.loaded}-${k}`;
      const name = clip.name || `${file.name} ${k + 1}`;
      this.entries.set(id, { id, label: `${name} (${file.name})`, name, file: file.name, format: read.format, source: read.source, clip });
      firstId ??= id;
    });
    this.fillMenu();
    this.select(firstId, { play: true, made: first });
    return undefined;
  }

  /** Put entry `id` on the rig (retargeted), at time 0; `play` starts it. */
  select(id, { play = false, made = null } = {}) {
    const entry = this.entries.get(id);
    const rig = this.rig();
    if (!entry || !rig || !this.viewer.rig) return;
    this.toRest();
    let clip;
    let report = null;
    try {
      if (entry.builtIn) {
        clip = motionClip(entry.name, this.viewer, rig.frame);
      } else {
        ({ clip, report } = made ?? retargetOnto(entry.clip, entry.source, this.viewer.rig, { fps: FPS }));
      }
    } catch (e) {
      this.showMessage(`Could not play ${entry.name}: ${e.message}.`);
      return;
    }
    const mixer = new THREE.AnimationMixer(this.viewer.rig);
    mixer.clipAction(clip).play();
    this.current = { entry, clip, mixer, report };
    $('clip-select').value = id;
    this.time = 0;
    this.apply();
    if (play) this.play();
    this.showState();
  }

  play() {
    if (!this.current) {
      this.select($('clip-select').value, { play: true });
      return;
    }
    if (this.playing) return;
    this.playing = true;
    let last = performance.now();
    const tick = (now) => {
      this.time = (this.time + (now - last) / 1000) % this.current.clip.duration;
      last = now;
      this.apply();
      this.frame = requestAnimationFrame(tick);
    };
    this.frame = requestAnimationFrame(tick);
    this.showState();
  }

  pause() {
    if (!this.playing) return;
    cancelAnimationFrame(this.frame);
    this.playing = false;
    this.showState();
  }

  /** Show the clip at `t` seconds (kept playing if it was). */
  seek(t) {
    if (!this.current) this.select($('clip-select').value);
    if (!this.current) return;
    this.time = Math.min(Math.max(t, 0), this.current.clip.duration);
    this.apply();
  }

  /** Take the clip off the rig: the bones back in the bind pose. */
  stop() {
    this.pause();
    if (!this.current) return;
    const { mixer } = this.current;
    // Stopping restores what the bones held when the clip started: the bind pose.
    mixer.stopAllAction();
    mixer.uncacheRoot(mixer.getRoot());
    this.current = null;
    this.viewer.setPose(new Map());
    document.body.dataset.posed = String(this.viewer.posed);
    this.showState();
  }

  /** No clip, no pose: the rig in its bind pose. */
  toRest() {
    this.stop();
    this.onStart();
    this.viewer.setPose(new Map());
  }

  /** The rig changed (a new model, re-bound joints): its clips are retargeted again when chosen. */
  rigChanged() {
    if (this.current) {
      // The old rig's mixer goes with the old rig.
      cancelAnimationFrame(this.frame);
      this.playing = false;
      this.current = null;
    }
    this.showState();
  }

  /** Pose the rig at the current time and redraw the overlays that follow it. */
  apply() {
    const { mixer, clip } = this.current;
    // A looping action at its duration is back at 0: the last key is shown just before.
    mixer.setTime(Math.min(this.time, clip.duration * (1 - 1e-6)));
    const v = this.viewer;
    v.posed = true;
    v.rig.updateMatrixWorld(true);
    v.followPose();
    v.applyLayerVisibility();
    v.updateView();
    document.body.dataset.posed = 'true';
    $('clip-time').value = String(this.time);
    $('clip-clock').textContent = `${this.time.toFixed(2)} / ${clip.duration.toFixed(2)} s`;
  }

  showState() {
    const c = this.current;
    const body = document.body.dataset;
    $('clip-play').textContent = this.playing ? '❚❚ Pause' : '▶ Play';
    $('clip-play').disabled = !this.rig?.();
    $('clip-time').disabled = !c;
    $('clip-time').max = String(c ? c.clip.duration : 1);
    if (!c) {
      $('clip-time').value = '0';
      $('clip-clock').textContent = '—';
    }
    if (c) {
      body.clip = c.entry.name;
      body.clipState = this.playing ? 'playing' : 'paused';
    } else {
      delete body.clip;
      delete body.clipState;
    }
    // The built-in motions' buttons show which one plays; the body says so too.
    const motion = c?.entry.builtIn && this.playing ? c.entry.name : null;
    for (const b of document.querySelectorAll('[data-motion]')) b.setAttribute('aria-pressed', String(b.dataset.motion === motion));
    if (motion) body.motion = motion;
    else delete body.motion;
    $('clip-name').textContent = c ? c.entry.name : 'no clip on the rig';
    $('clip-info').textContent = c ? this.describe(c) : '';
  }

  describe({ entry, report }) {
    if (entry.builtIn) return 'Built-in motion, made for this rig.';
    const { matched, unmatched, unused } = report;
    // End bones (head top, hand and toe tips) move no part of the mesh: not counted.
    const moving = matched.filter((m) => this.viewer.bones.get(m.target)?.children.some((c) => c.isBone)).length;
    const parts = [`${FORMAT_WORDS[entry.format] ?? entry.format} from ${entry.file}; drives ${moving} of ${moving + unmatched.length} bones of the rig.`];
    if (unmatched.length) parts.push(`Not driven (held in the bind pose relative to their parent): ${listed(unmatched)}.`);
    if (unused.length) parts.push(`Clip bones with no match on the rig: ${listed(unused)}.`);
    return parts.join(' ');
  }

  /**
   * The GLB `glb` (bytes; our rig with any naming) with the clip on the rig
   * baked in as glTF animation channels, retargeted onto that file's own
   * joints; `glb` as it is when no clip is on the rig or baking is off.
   */
  async bakeInto(glb, previewGlb) {
    if (!this.current || !$('export-clip').checked) return glb;
    const { entry, clip } = this.current;
    const load = async (bytes) => new GLTFLoader().parseAsync(bytes.slice().buffer, '');
    const target = await load(glb);
    let source = entry.source;
    let original = entry.clip;
    if (entry.builtIn) {
      // Made on the preview rig: retargeted from a fresh copy of it, in its bind pose.
      source = (await load(previewGlb)).scene;
      original = clip;
    }
    const { clip: moved } = retargetOnto(original, source, target.scene, { fps: FPS });
    moved.name = entry.name;
    return bakeAnimation(glb, moved, nodeIndices(target));
  }
}
