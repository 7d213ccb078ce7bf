// The modex 3-D viewer (`cargo xtask view`). Every pose on this page was computed in Rust by the
// same forward kinematics as the rest of modex and written here per frame; the page only places
// geometry at those poses (it computes no kinematics) and never interpolates between frames.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const state = document.getElementById('state');
const errorBox = document.getElementById('error');

function fail(message) {
  const text = String(message && message.stack ? message.stack : message);
  errorBox.textContent = 'The view could not be shown:\n' + text;
  errorBox.style.display = 'block';
  state.dataset.error = text;
}
window.addEventListener('error', (e) => fail(e.error || e.message));
// Console errors (three.js reports shader and WebGL failures there) are counted for the tests.
const consoleError = console.error.bind(console);
console.error = (...args) => {
  state.dataset.consoleErrors = String(Number(state.dataset.consoleErrors || 0) + 1);
  state.dataset.lastConsoleError = args.map(String).join(' ');
  consoleError(...args);
};

// ---- the data Rust wrote -------------------------------------------------------------------

function bytes(b64) {
  const s = atob(b64);
  const u = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
  return u;
}
if (new Uint8Array(new Uint16Array([1]).buffer)[0] !== 1) {
  throw new Error('this page reads little-endian arrays; the browser runs big-endian');
}
const f64 = (b) => (b == null ? null : new Float64Array(bytes(b).buffer));
const f32 = (b) => (b == null ? null : new Float32Array(bytes(b).buffer));
const u32 = (b) => (b == null ? null : new Uint32Array(bytes(b).buffer));

const data = JSON.parse(document.getElementById('view-data').textContent);
const params = new URLSearchParams(location.hash.slice(1));
// Pick mode draws every object in a flat colour that names it (for the browser tests): no
// lights, no blending, no antialiasing, no colour management, so a pixel's colour is exact.
const pick = params.has('pick');

// ---- colours ---------------------------------------------------------------------------------

const MODULE_COLOURS = ['#3b6fb6', '#3a9a5b', '#8a55b5', '#c07a2c', '#2a9aa8', '#b5485e', '#6b7f2a', '#5a5fc8'];
const JOINT_COLOURS = { prismatic: '#f2b705', roll: '#17becf', pitch: '#e377c2', yaw: '#9467bd', revolute: '#7f7f7f' };
const ACTS_ON_COLOURS = { ee_point: '#c8a040', link_capsules: '#8b5a2b', both: '#6f6259' };
const OBSTACLE_COLOUR = '#7d7d7d';
const INSIDE_INFLUENCE = new THREE.Color('#e02020');
const EVENT_COLOURS = {
  obstacle_discovered: '#d62728', replanned: '#1f77b4', planner_stuck: '#7f3f00', waypoint_reached: '#2ca02c',
  goal_sphere_entered: '#17a589', goal_sphere_left: '#b9770e', goal_reached: '#117a65', collision: '#000000',
  joint_limit: '#8e44ad', diverged: '#000000',
};
const PICK = { obstacle: 1, capsule: 2, joint: 3, tool: 4 };
/** The flat colour that names object `index` of `category` in track `track` (see PICK). */
function pickColour(category, track, index) {
  return new THREE.Color((40 * category + track) / 255, (index >> 8) / 255, (index & 255) / 255);
}
function jointColour(j) {
  return JOINT_COLOURS[j.kind === 'prismatic' ? 'prismatic' : j.role] || JOINT_COLOURS.revolute;
}
function material(colour, extra = {}) {
  return pick ? new THREE.MeshBasicMaterial({ color: colour, ...extra })
    : new THREE.MeshLambertMaterial({ color: colour, ...extra });
}

// ---- renderer, camera, lights ----------------------------------------------------------------

if (pick) THREE.ColorManagement.enabled = false;
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const host = document.getElementById('view');
// Software WebGL (SwiftShader, llvmpipe: headless browsers, machines without a GPU) spends
// most of a frame on multisampling; it is left off there (and by `#aa=0`).
const gpuName = (() => {
  const gl = document.createElement('canvas').getContext('webgl2');
  const info = gl && gl.getExtension('WEBGL_debug_renderer_info');
  return info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : 'unknown';
})();
const softwareGl = /swiftshader|llvmpipe|software/i.test(gpuName);
const renderer = new THREE.WebGLRenderer({ antialias: !pick && !softwareGl && params.get('aa') !== '0' });
state.dataset.renderer = gpuName;
if (pick) renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
renderer.setPixelRatio(pick ? 1 : window.devicePixelRatio || 1);
host.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(pick ? '#000000' : '#f4f5f7');
const camera = new THREE.PerspectiveCamera(40, 1, 1e-4, 100);
const controls = new OrbitControls(camera, renderer.domElement);
if (!pick) {
  scene.add(new THREE.HemisphereLight('#ffffff', '#8a8f99', 2.2));
  const sun = new THREE.DirectionalLight('#ffffff', 1.6);
  sun.position.set(1, -1.5, 2);
  scene.add(sun);
}
const decorations = []; // hidden in pick mode: shells, paths, frames, markers, clouds

// ---- obstacles, shells, point clouds ------------------------------------------------------------

function meshGeometry(m, smooth) {
  let g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(f32(m.vertices), 3));
  g.setIndex(new THREE.BufferAttribute(u32(m.indices), 1));
  if (!smooth) g = g.toNonIndexed();
  g.computeVertexNormals();
  return g;
}
const obstacleMeshes = data.obstacles.map((o, i) => {
  const colour = pick ? pickColour(PICK.obstacle, 0, i) : new THREE.Color(ACTS_ON_COLOURS[o.acts_on] || OBSTACLE_COLOUR);
  const mesh = new THREE.Mesh(meshGeometry(o.surface, o.smooth), material(colour, { transparent: !pick }));
  mesh.name = o.name;
  scene.add(mesh);
  if (o.shell) {
    const shell = new THREE.Mesh(meshGeometry(o.shell, o.smooth),
      new THREE.MeshLambertMaterial({ color: colour, transparent: true, opacity: 0.13, depthWrite: false }));
    shell.renderOrder = 1;
    scene.add(shell);
    decorations.push(shell);
  }
  return mesh;
});
const cloudMeshes = [];
for (const c of data.clouds) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(f32(c.points), 3));
  const points = new THREE.Points(g, new THREE.PointsMaterial({ color: c.color, size: c.size, sizeAttenuation: true }));
  points.name = c.name;
  scene.add(points);
  decorations.push(points);
  cloudMeshes.push(points);
}

// ---- robots ------------------------------------------------------------------------------------

const Y = new THREE.Vector3(0, 1, 0);
const cylinder = new THREE.CylinderGeometry(1, 1, 1, 16, 1, true);
const sphere = new THREE.SphereGeometry(1, 16, 10);
const box = new THREE.BoxGeometry(1, 1, 1);
const joint = new THREE.CylinderGeometry(1, 1, 1, 16);
const m4 = new THREE.Matrix4();
const v1 = new THREE.Vector3();
const v2 = new THREE.Vector3();
const v3 = new THREE.Vector3();
const q1 = new THREE.Quaternion();
const one = new THREE.Vector3(1, 1, 1);

function line(points, colour, dashed) {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(points, 3));
  const m = dashed ? new THREE.LineDashedMaterial({ color: colour, dashSize: 0.002, gapSize: 0.0015 })
    : new THREE.LineBasicMaterial({ color: colour });
  const l = new THREE.Line(g, m);
  if (dashed) l.computeLineDistances();
  return l;
}

class TrackView {
  constructor(t, index) {
    this.t = t;
    this.index = index;
    this.group = new THREE.Group();
    this.times = f64(t.times);
    this.q = f64(t.q);
    this.tool = f64(t.tool);
    this.toolQuat = f32(t.tool_quat);
    this.ends = f32(t.capsule_ends);
    this.jointFrames = f32(t.joint_frames);
    this.clearance = f32(t.clearance);
    this.minClearance = f64(t.min_clearance);
    this.n = t.joints.length;
    this.c = t.capsules.length;
    const mat = material('#ffffff');
    this.cyl = new THREE.InstancedMesh(cylinder, mat, Math.max(this.c, 1));
    this.ball = new THREE.InstancedMesh(sphere, mat, Math.max(2 * this.c, 1));
    this.cyl.count = this.c;
    this.ball.count = 2 * this.c;
    this.prismatic = t.joints.map((j, i) => [j, i]).filter(([j]) => j.kind === 'prismatic');
    this.revolute = t.joints.map((j, i) => [j, i]).filter(([j]) => j.kind !== 'prismatic');
    this.box = new THREE.InstancedMesh(box, mat, Math.max(this.prismatic.length, 1));
    this.pin = new THREE.InstancedMesh(joint, mat, Math.max(this.revolute.length, 1));
    this.box.count = this.prismatic.length;
    this.pin.count = this.revolute.length;
    for (const m of [this.cyl, this.ball, this.box, this.pin]) {
      m.frustumCulled = false; // the instances move; the geometry's bounds do not follow
      this.group.add(m);
    }
    this.moduleColours = t.capsules.map((c, k) => pick ? pickColour(PICK.capsule, index, k)
      : new THREE.Color(MODULE_COLOURS[c.module % MODULE_COLOURS.length]));
    const jointColours = t.joints.map((j, i) => pick ? pickColour(PICK.joint, index, i) : new THREE.Color(jointColour(j)));
    this.prismatic.forEach(([, i], k) => this.box.setColorAt(k, jointColours[i]));
    this.revolute.forEach(([, i], k) => this.pin.setColorAt(k, jointColours[i]));
    const r = t.capsules.length ? t.capsules[t.capsules.length - 1].radius : 0.005;
    this.toolMarker = new THREE.Mesh(new THREE.SphereGeometry(1.1 * r, 24, 16),
      material(pick ? pickColour(PICK.tool, index, 0) : '#e7298a'));
    this.toolAxes = new THREE.AxesHelper(4 * r);
    this.baseAxes = new THREE.AxesHelper(6 * r);
    this.baseAxes.position.fromArray(t.base.position);
    this.baseAxes.quaternion.fromArray(t.base.quaternion);
    this.group.add(this.toolMarker, this.toolAxes, this.baseAxes);
    decorations.push(this.toolAxes, this.baseAxes);
    if (t.planned) {
      const l = line(f32(t.planned), '#1f77b4', true);
      this.group.add(l);
      decorations.push(l);
    }
    if (t.executed) {
      const l = line(f32(t.executed), '#ff7f0e', false);
      this.group.add(l);
      decorations.push(l);
    }
    const marker = new THREE.OctahedronGeometry(0.4 * r);
    for (const e of t.events) {
      const m = new THREE.Mesh(marker, new THREE.MeshBasicMaterial({ color: EVENT_COLOURS[e.kind] || '#444444' }));
      m.position.fromArray(e.position);
      this.group.add(m);
      decorations.push(m);
    }
    scene.add(this.group);
    this.frame = -1;
  }

  /** The last frame at or before time `time` (frames are exact poses; none is interpolated). */
  frameAt(time) {
    let lo = 0;
    let hi = this.times.length - 1;
    if (time >= this.times[hi]) return hi;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (this.times[mid] <= time) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  show(k) {
    this.frame = k;
    const { c, n } = this;
    const influence = data.influence;
    for (let i = 0; i < c; i++) {
      const o = (k * c + i) * 6;
      v1.set(this.ends[o], this.ends[o + 1], this.ends[o + 2]);
      v2.set(this.ends[o + 3], this.ends[o + 4], this.ends[o + 5]);
      const r = this.t.capsules[i].radius;
      v3.subVectors(v2, v1);
      const length = v3.length();
      if (length > 0) q1.setFromUnitVectors(Y, v3.divideScalar(length)); else q1.identity();
      v3.addVectors(v1, v2).multiplyScalar(0.5);
      this.cyl.setMatrixAt(i, m4.compose(v3, q1, new THREE.Vector3(r, length, r)));
      this.ball.setMatrixAt(2 * i, m4.compose(v1, q1, new THREE.Vector3(r, r, r)));
      this.ball.setMatrixAt(2 * i + 1, m4.compose(v2, q1, new THREE.Vector3(r, r, r)));
      const inside = !pick && influence != null && this.clearance[k * c + i] < influence;
      const colour = inside ? INSIDE_INFLUENCE : this.moduleColours[i];
      this.cyl.setColorAt(i, colour);
      this.ball.setColorAt(2 * i, colour);
      this.ball.setColorAt(2 * i + 1, colour);
    }
    const placeJoint = (mesh, list, long, wide) => list.forEach(([j, i], slot) => {
      const o = (k * n + i) * 6;
      v1.set(this.jointFrames[o], this.jointFrames[o + 1], this.jointFrames[o + 2]);
      v2.set(this.jointFrames[o + 3], this.jointFrames[o + 4], this.jointFrames[o + 5]);
      q1.setFromUnitVectors(Y, v2);
      mesh.setMatrixAt(slot, m4.compose(v1, q1, new THREE.Vector3(wide * j.size, long * j.size, wide * j.size)));
    });
    placeJoint(this.box, this.prismatic, 0.5, 0.3);
    placeJoint(this.pin, this.revolute, 1.15, 0.22);
    for (const m of [this.cyl, this.ball, this.box, this.pin]) {
      m.instanceMatrix.needsUpdate = true;
      if (m.instanceColor) m.instanceColor.needsUpdate = true;
    }
    this.toolMarker.position.set(this.tool[3 * k], this.tool[3 * k + 1], this.tool[3 * k + 2]);
    this.toolAxes.position.copy(this.toolMarker.position);
    this.toolAxes.quaternion.fromArray(this.toolQuat, 4 * k);
  }

  toolAt(k) {
    return [this.tool[3 * k], this.tool[3 * k + 1], this.tool[3 * k + 2]];
  }
}

const tracks = data.tracks.map((t, i) => new TrackView(t, i));
for (const d of decorations) if (pick) d.visible = false;

// ---- the controls bar ----------------------------------------------------------------------------

const groupSelect = document.getElementById('group');
const playButton = document.getElementById('play');
const speedSelect = document.getElementById('speed');
const slider = document.getElementById('slider');
const readout = document.getElementById('readout');
const eventsBar = document.getElementById('events');
const side = document.getElementById('side');
const fpsBox = document.getElementById('fps');
data.groups.forEach((g, i) => groupSelect.add(new Option(g.name, String(i))));
if (data.groups.length < 2) groupSelect.style.display = 'none';

let current = null; // { group, tracks, clock (the track whose frames the slider steps) }
let time = 0;
let playing = false;
let lastTable = -Infinity;
let benchmarking = false;

const fmtLength = (x) => (x === Infinity ? 'no obstacle' : Number.isFinite(x) ? `${(1000 * x).toFixed(2)} mm` : '—');
const escape = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' }[c]));

function legend() {
  const t = current.tracks[0].t;
  const modules = [...new Set(t.capsules.map((c) => c.module))];
  const kinds = [...new Set(t.joints.map((j) => (j.kind === 'prismatic' ? 'prismatic' : j.role)))];
  let html = `<h1>${escape(data.title)}</h1>`;
  if (data.notes.length) html += data.notes.map((n) => `<div>${escape(n)}</div>`).join('');
  html += '<div>' + modules.map((m) => `<span class="sw" style="background:${MODULE_COLOURS[m % MODULE_COLOURS.length]}"></span>module ${m + 1}`).join(' ') + '</div>';
  html += '<div>' + kinds.map((k) => `<span class="sw" style="background:${JOINT_COLOURS[k] || JOINT_COLOURS.revolute}"></span>${escape(k)}`).join(' ') + '</div>';
  if (data.influence != null) html += `<div><span class="sw" style="background:#e02020"></span>link inside R<sub>o</sub> = ${fmtLength(data.influence)}</div>`;
  if (data.obstacles.length) {
    const roles = [...new Set(data.obstacles.map((o) => o.acts_on).filter((a) => a))];
    html += '<div>' + roles.map((a) => `<span class="sw" style="background:${ACTS_ON_COLOURS[a]}"></span>obstacle (${escape(a.replace('_', ' '))})`).join(' ') + '</div>';
  }
  if (t.planned) html += '<div><span class="sw" style="background:#1f77b4"></span>planned tool path (dashed) <span class="sw" style="background:#ff7f0e"></span>executed</div>';
  html += '<table id="joints"></table>';
  side.innerHTML = html;
}

function jointTable() {
  const rows = [];
  for (const tv of current.tracks) {
    const k = tv.frame;
    if (current.tracks.length > 1) rows.push(`<tr><td colspan="2"><b>${escape(tv.t.label)}</b></td></tr>`);
    tv.t.joints.forEach((j, i) => {
      const x = tv.q[k * tv.n + i];
      const value = j.kind === 'prismatic' ? `${(1000 * x).toFixed(3)} mm` : `${(x * 180 / Math.PI).toFixed(3)}°`;
      rows.push(`<tr><td>${escape(j.name)}</td><td>${value}</td></tr>`);
    });
    rows.push(`<tr><td>clearance</td><td>${fmtLength(tv.minClearance[k])}</td></tr>`);
    if (tv.t.end_note) rows.push(`<tr><td colspan="2">${escape(tv.t.end_note)}</td></tr>`);
  }
  const table = document.getElementById('joints');
  if (table) table.innerHTML = rows.join('');
}

function setGroup(g) {
  for (const tv of tracks) tv.group.visible = false;
  const members = data.groups[g].tracks.map((i) => tracks[i]);
  for (const tv of members) tv.group.visible = true;
  const clock = members.reduce((a, b) => (b.times.length > a.times.length ? b : a));
  current = { index: g, tracks: members, clock };
  groupSelect.value = String(g);
  slider.max = String(clock.times.length - 1);
  eventsBar.innerHTML = '';
  for (const tv of members) {
    for (const e of tv.t.events) {
      const b = document.createElement('button');
      b.textContent = `${e.time.toFixed(3)} s ${e.label}`;
      b.style.borderColor = EVENT_COLOURS[e.kind] || '#444444';
      b.onclick = () => { playing = false; setTime(e.time); };
      eventsBar.appendChild(b);
    }
  }
  legend();
  frameCamera();
  setTime(Math.min(time, clock.times[clock.times.length - 1]));
}

function setTime(t) {
  time = t;
  for (const tv of current.tracks) tv.show(tv.frameAt(t));
  const obstacleTrack = current.tracks[0];
  const discovered = obstacleTrack.t.discovered;
  obstacleMeshes.forEach((m, i) => {
    if (pick) return;
    const known = !discovered || (discovered[i] != null && discovered[i] <= t);
    m.material.opacity = known ? 1 : 0.35;
  });
  const c = current.clock;
  const k = c.frameAt(t);
  slider.value = String(k);
  const end = c.times[c.times.length - 1];
  const tv = current.tracks[0];
  readout.textContent = `t = ${c.times[k].toFixed(3)} s / ${end.toFixed(3)} s · frame ${k + 1}/${c.times.length} · clearance ${fmtLength(tv.minClearance[tv.frame])}`;
  // The joint table is DOM work (hundreds of rows on a long chain): at most 4 times a second
  // while playing, and always on the frame playback stops at.
  const now = performance.now();
  if (!(playing || benchmarking) || now - lastTable > 250) {
    jointTable();
    lastTable = now;
  }
  render();
}

function frameCamera() {
  const bounds = new THREE.Box3();
  for (const tv of current.tracks) {
    const frames = tv.times.length;
    const every = Math.max(1, Math.floor(frames / 64));
    for (let k = 0; k < frames; k += every) {
      for (let i = 0; i < 2 * tv.c; i++) {
        const o = k * tv.c * 6 + 3 * i;
        bounds.expandByPoint(v1.set(tv.ends[o], tv.ends[o + 1], tv.ends[o + 2]));
      }
      bounds.expandByPoint(v1.set(tv.tool[3 * k], tv.tool[3 * k + 1], tv.tool[3 * k + 2]));
    }
  }
  for (const m of [...obstacleMeshes, ...cloudMeshes]) {
    m.geometry.computeBoundingBox();
    bounds.union(m.geometry.boundingBox);
  }
  // Capsule ends and tool points are axis points: pad by the thickest capsule (and the tool
  // marker around the tip).
  const pad = Math.max(0, ...current.tracks.flatMap((tv) => tv.t.capsules.map((c) => 1.2 * c.radius)));
  bounds.expandByScalar(pad);
  const sphereBounds = bounds.getBoundingSphere(new THREE.Sphere());
  const radius = Math.max(sphereBounds.radius, 1e-3);
  const halfFov = Math.min(camera.fov, (2 * Math.atan(Math.tan((camera.fov * Math.PI) / 360) * camera.aspect) * 180) / Math.PI) / 2;
  const distance = (radius / Math.sin((halfFov * Math.PI) / 180)) * 1.1;
  const direction = new THREE.Vector3(1.1, -1.7, 0.9).normalize();
  camera.position.copy(sphereBounds.center).addScaledVector(direction, distance);
  camera.near = distance / 200;
  camera.far = distance * 20;
  controls.target.copy(sphereBounds.center);
  camera.lookAt(sphereBounds.center);
  camera.updateProjectionMatrix();
  controls.update();
}

// `#size=WxH` fixes the canvas (tests compare a screenshot with a camera read in another
// window, whose viewport differs).
const fixedSize = /^(\d+)x(\d+)$/.exec(params.get('size') || '');
function resize() {
  const w = fixedSize ? Number(fixedSize[1]) : host.clientWidth;
  const h = fixedSize ? Number(fixedSize[2]) : host.clientHeight;
  renderer.setSize(w, h, false);
  renderer.domElement.style.width = `${w}px`;
  renderer.domElement.style.height = `${h}px`;
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}

function render() {
  renderer.render(scene, camera);
  const tv = current.tracks[0];
  const vp = new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
  Object.assign(state.dataset, {
    ready: '1',
    group: String(current.index),
    time: String(time),
    frame: String(tv.frame),
    frames: String(tv.times.length),
    frameTime: String(tv.times[tv.frame]),
    tool: tv.toolAt(tv.frame).map(String).join(','),
    clearance: String(tv.minClearance[tv.frame]),
    camera: vp.elements.map(String).join(','),
    width: String(renderer.domElement.width / renderer.getPixelRatio()),
    height: String(renderer.domElement.height / renderer.getPixelRatio()),
  });
}

// ---- playback --------------------------------------------------------------------------------------

let last = null;
let frames = 0;
let fpsStart = null;
function tick(now) {
  if (playing) {
    if (last != null) {
      const c = current.clock;
      const end = c.times[c.times.length - 1];
      let t = time + ((now - last) / 1000) * Number(speedSelect.value);
      if (t >= end) { t = end; playing = false; playButton.textContent = 'play'; }
      setTime(t);
      frames++;
      if (fpsStart == null) fpsStart = now;
      if (now - fpsStart > 1000) {
        fpsBox.textContent = `${(1000 * frames / (now - fpsStart)).toFixed(0)} fps`;
        state.dataset.fps = fpsBox.textContent;
        frames = 0;
        fpsStart = now;
      }
    }
    last = now;
  } else {
    last = null;
    fpsStart = null;
    frames = 0;
  }
  requestAnimationFrame(tick);
}
playButton.onclick = () => {
  const c = current.clock;
  if (!playing && time >= c.times[c.times.length - 1]) setTime(c.times[0]);
  playing = !playing;
  playButton.textContent = playing ? 'pause' : 'play';
};
slider.oninput = () => { playing = false; playButton.textContent = 'play'; setTime(current.clock.times[Number(slider.value)]); };
groupSelect.onchange = () => setGroup(Number(groupSelect.value));
window.addEventListener('keydown', (e) => {
  if (e.target.tagName === 'SELECT') return;
  const c = current.clock;
  const k = c.frameAt(time);
  if (e.key === ' ') { e.preventDefault(); playButton.onclick(); }
  if (e.key === 'ArrowRight') setTime(c.times[Math.min(k + 1, c.times.length - 1)]);
  if (e.key === 'ArrowLeft') setTime(c.times[Math.max(k - 1, 0)]);
});
controls.addEventListener('change', render);
window.addEventListener('resize', () => { resize(); render(); });

// `#group=K&t=end|SECONDS|frame=N&pick&size=WxH` selects what the page shows first (links, tests).
resize();
const g0 = Math.min(Math.max(Number(params.get('group') || 0), 0), data.groups.length - 1);
setGroup(g0);
const clock = current.clock;
if (params.get('t') === 'end') setTime(clock.times[clock.times.length - 1]);
else if (params.has('t')) setTime(Number(params.get('t')));
else if (params.has('frame')) setTime(clock.times[Math.min(Number(params.get('frame')), clock.times.length - 1)]);
else setTime(clock.times[0]);
if (params.has('play')) playButton.onclick();
// `#bench=SECONDS`: redraw a new frame (cycling through the group's frames) at every display
// refresh for that long, then report the frame rate and the page's own time per frame (pose
// update + render call) in `data-bench-fps` / `data-bench-ms`.
if (params.has('bench')) {
  const seconds = Number(params.get('bench')) || 3;
  let count = 0;
  let work = 0;
  let t0 = null;
  const bench = (now) => {
    if (t0 == null) t0 = now;
    benchmarking = true;
    const c = current.clock;
    const w0 = performance.now();
    setTime(c.times[count % c.times.length]);
    work += performance.now() - w0;
    count++;
    if (now - t0 < 1000 * seconds) {
      requestAnimationFrame(bench);
    } else {
      benchmarking = false;
      state.dataset.benchFps = String((1000 * count) / (now - t0));
      state.dataset.benchMs = String(work / count);
      state.dataset.benchFrames = String(count);
    }
  };
  requestAnimationFrame(bench);
}
window.modexView = { data, setGroup, setTime, tracks };
requestAnimationFrame(tick);
