// The viewer of replay.html (inlined by src/output/replay.rs after `const THREE = ...`).
// Data: the JSON of `Replay` (src/output/replay.rs); poses are [x, y, z, qw, qx, qy, qz], inertial.

const data = JSON.parse(document.getElementById('replay-data').textContent);
const frames = data.frames;
const times = frames.map((f) => f.t);
const first = times[0];
const last = times[times.length - 1];
const grasp = data.target ? data.target.grasp_time : null;

const COLORS = {
  base: 0xc8a850, link: 0xd8dde4, joint: 0x5a7fb0, target: 0x8a96a8,
  open: 0xffcc33, held: 0x33dd66, force: 0xff8a3d, torque: 0x4dd2ff,
  trails: [0xff5d73, 0x5dc8ff, 0xb6ff5d, 0xffb35d, 0xc45dff],
};

// ---------------------------------------------------------------- scene
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.prepend(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0x10141c);
scene.add(new THREE.HemisphereLight(0xffffff, 0x303848, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 2.0);
sun.position.set(4, -6, 8);
scene.add(sun);

const camera = new THREE.PerspectiveCamera(40, window.innerWidth / window.innerHeight, 0.01, 1000);
camera.up.set(0, 0, 1);

const standard = (color) => new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.2 });

/** Sets an object's position and orientation from a pose. */
function place(object, p) {
  object.position.set(p[0], p[1], p[2]);
  object.quaternion.set(p[4], p[5], p[6], p[3]);
}

const scale = Math.max(...data.base.size);
const radius = 0.03 * scale;

// The base: its box, its frame, and the jets.
const base = new THREE.Group();
const baseBox = new THREE.Mesh(new THREE.BoxGeometry(...data.base.size), standard(COLORS.base));
baseBox.position.set(...data.base.centre);
base.add(baseBox, new THREE.AxesHelper(0.9 * scale));
scene.add(base);

// Reference: the inertial frame and a grid in its x-y plane, below the robot.
const grid = new THREE.GridHelper(20 * scale, 40, 0x3a4658, 0x232b38);
grid.rotation.x = Math.PI / 2;
grid.position.z = -1.5 * scale;
scene.add(grid, new THREE.AxesHelper(0.25 * scale));

// Links: a capsule (cylinder and two spheres) from each joint origin to the next, the last to the tip;
// a joint is a short cylinder along its axis.
const sphere = new THREE.SphereGeometry(radius, 16, 12);
const rod = new THREE.CylinderGeometry(radius, radius, 1, 16, 1, true);
const jointShape = new THREE.CylinderGeometry(1.4 * radius, 1.4 * radius, 3 * radius, 20).rotateX(Math.PI / 2);
const linkMaterial = standard(COLORS.link);
const jointMaterial = standard(COLORS.joint);
const segments = [];
const joints = [];
const hands = [];
const trails = [];
data.arms.forEach((arm, a) => {
  for (let k = arm.first; k < arm.end; k++) {
    const joint = new THREE.Mesh(jointShape, jointMaterial);
    scene.add(joint);
    joints.push(joint);
    const rodMesh = new THREE.Mesh(rod, linkMaterial);
    const end = new THREE.Mesh(sphere, linkMaterial);
    scene.add(rodMesh, end);
    segments.push({ from: k, to: k + 1 < arm.end ? k + 1 : -1 - a, rod: rodMesh, end });
  }
  const hand = new THREE.AxesHelper(0.2 * scale);
  scene.add(hand);
  hands.push(hand);
  const points = new Float32Array(3 * frames.length);
  frames.forEach((f, i) => points.set(f.tips[a].slice(0, 3), 3 * i));
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(points, 3));
  const trail = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: COLORS.trails[a % COLORS.trails.length] }));
  trail.frustumCulled = false;
  scene.add(trail);
  trails.push(trail);
});

// The target: its box and its handles (a knob on a post from the centre, and a frame), yellow until the
// grasp, then green.
let target = null;
const handleMaterial = standard(COLORS.open);
if (data.target) {
  target = new THREE.Group();
  target.add(new THREE.Mesh(new THREE.BoxGeometry(...data.target.body.size), standard(COLORS.target)));
  for (const h of data.target.handles) {
    const post = new THREE.Vector3(h[0], h[1], h[2]);
    const postMesh = new THREE.Mesh(rod, handleMaterial);
    postMesh.scale.set(0.6, post.length(), 0.6);
    postMesh.position.copy(post).multiplyScalar(0.5);
    if (post.length() > 1e-9) postMesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), post.clone().normalize());
    target.add(postMesh);
    const handle = new THREE.Group();
    place(handle, h);
    handle.add(new THREE.Mesh(new THREE.SphereGeometry(1.3 * radius, 16, 12), handleMaterial));
    handle.add(new THREE.AxesHelper(0.12 * scale));
    target.add(handle);
  }
  scene.add(target);
}

// Jets: per force channel one arrow pushing on the base; per torque channel a couple on two faces.
const half = data.base.size.map((s) => s / 2);
const axes = [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 1, 0), new THREE.Vector3(0, 0, 1)];
const jetArrows = [];
for (let c = 0; c < 6; c++) {
  const color = c < 3 ? COLORS.force : COLORS.torque;
  const count = c < 3 ? 1 : 2;
  const arrows = [];
  for (let i = 0; i < count; i++) {
    const arrow = new THREE.ArrowHelper(axes[0], new THREE.Vector3(), 1, color);
    arrow.visible = false;
    base.add(arrow);
    arrows.push(arrow);
  }
  jetArrows.push(arrows);
}

/** Shows the jets of frame f on the base (base frame). */
function showJets(f) {
  const centre = new THREE.Vector3(...data.base.centre);
  const firing = [];
  for (let c = 0; c < 6; c++) {
    const value = f.jets[c];
    const max = data.jet_scale[c < 3 ? 0 : 1];
    const on = value !== 0 && max > 0;
    jetArrows[c].forEach((a) => (a.visible = on));
    if (!on) continue;
    const length = 0.45 * scale * Math.abs(value) / max + 0.05 * scale;
    const sign = Math.sign(value);
    if (c < 3) {
      // A push on the face opposite to the force, from outside.
      const dir = axes[c].clone().multiplyScalar(sign);
      const tail = centre.clone().addScaledVector(dir, -(half[c] + length + 0.02 * scale));
      setArrow(jetArrows[c][0], tail, dir, length);
      firing.push(`F${'xyz'[c]} ${value.toFixed(1)} N`);
    } else {
      const i = c - 3;
      const j = (i + 1) % 3;
      const k = (i + 2) % 3;
      [1, -1].forEach((side, n) => {
        const dir = axes[k].clone().multiplyScalar(sign * side);
        const at = centre.clone().addScaledVector(axes[j], side * (half[j] + 0.04 * scale));
        setArrow(jetArrows[c][n], at.addScaledVector(dir, -length / 2), dir, length);
      });
      firing.push(`T${'xyz'[i]} ${value.toFixed(1)} N m`);
    }
  }
  document.getElementById('jets').textContent = firing.length ? `jets: ${firing.join(', ')}` : 'jets: off';
}

function setArrow(arrow, tail, dir, length) {
  arrow.position.copy(tail);
  arrow.setDirection(dir);
  arrow.setLength(length, 0.3 * length, 0.18 * length);
}

// ---------------------------------------------------------------- frames
const a = new THREE.Vector3();
const b = new THREE.Vector3();
const Y = new THREE.Vector3(0, 1, 0);

/** Puts the scene in frame i. */
function show(i) {
  const f = frames[i];
  place(base, f.base);
  f.links.forEach((p, k) => place(joints[k], p));
  for (const s of segments) {
    const from = f.links[s.from];
    const to = s.to >= 0 ? f.links[s.to] : f.tips[-1 - s.to];
    a.set(from[0], from[1], from[2]);
    b.set(to[0], to[1], to[2]);
    s.end.position.copy(b);
    const length = a.distanceTo(b);
    s.rod.visible = length > 1e-9;
    if (s.rod.visible) {
      s.rod.position.copy(a).add(b).multiplyScalar(0.5);
      s.rod.quaternion.setFromUnitVectors(Y, b.clone().sub(a).divideScalar(length));
      s.rod.scale.set(1, length, 1);
    }
  }
  f.tips.forEach((p, k) => place(hands[k], p));
  trails.forEach((t) => t.geometry.setDrawRange(0, i + 1));
  if (target) place(target, f.target);
  const held = grasp !== null && f.t >= grasp;
  handleMaterial.color.setHex(held ? COLORS.held : COLORS.open);
  showJets(f);
  document.getElementById('clock').textContent = `t = ${f.t.toFixed(2)} s of ${last.toFixed(2)} s`;
  let status = '';
  if (data.target) {
    status = grasp === null ? 'no grasp in this run' : held ? `grasped at ${grasp.toFixed(2)} s` : `tracking the handles; grasp at ${grasp.toFixed(2)} s`;
  }
  document.getElementById('status').textContent = status;
  slider.value = i;
}

/** The last frame at or before time t. */
function frameAt(t) {
  let lo = 0;
  let hi = frames.length - 1;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (times[mid] <= t + 1e-9) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

// ---------------------------------------------------------------- camera: orbit, pan, zoom
const orbit = { centre: new THREE.Vector3(), distance: 1, azimuth: -0.45, elevation: 0.75 };
{
  const box = new THREE.Box3();
  const f = frames[0];
  for (const p of [f.base, ...f.links, ...f.tips, ...(f.target ? [f.target] : [])]) box.expandByPoint(new THREE.Vector3(p[0], p[1], p[2]));
  box.expandByScalar(0.5 * scale);
  box.getCenter(orbit.centre);
  const size = box.getSize(new THREE.Vector3()).length();
  orbit.distance = 0.6 * size / Math.tan(THREE.MathUtils.degToRad(camera.fov / 2));
}

function placeCamera() {
  const { centre, distance, azimuth, elevation } = orbit;
  camera.position.set(
    centre.x + distance * Math.cos(elevation) * Math.cos(azimuth),
    centre.y + distance * Math.cos(elevation) * Math.sin(azimuth),
    centre.z + distance * Math.sin(elevation),
  );
  camera.lookAt(centre);
}

let drag = null;
renderer.domElement.addEventListener('pointerdown', (e) => {
  drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
  renderer.domElement.setPointerCapture(e.pointerId);
});
renderer.domElement.addEventListener('pointermove', (e) => {
  if (!drag) return;
  const dx = e.clientX - drag.x;
  const dy = e.clientY - drag.y;
  drag.x = e.clientX;
  drag.y = e.clientY;
  if (drag.pan) {
    const step = orbit.distance / window.innerHeight;
    const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0);
    const up = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
    orbit.centre.addScaledVector(right, -dx * step).addScaledVector(up, dy * step);
  } else {
    orbit.azimuth -= 0.006 * dx;
    orbit.elevation = Math.max(-1.55, Math.min(1.55, orbit.elevation + 0.006 * dy));
  }
  redraw = true;
});
renderer.domElement.addEventListener('pointerup', () => (drag = null));
renderer.domElement.addEventListener('contextmenu', (e) => e.preventDefault());
renderer.domElement.addEventListener('wheel', (e) => {
  e.preventDefault();
  orbit.distance *= Math.exp(0.001 * e.deltaY);
  redraw = true;
}, { passive: false });
window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  redraw = true;
});

// ---------------------------------------------------------------- playback
const slider = document.getElementById('slider');
const play = document.getElementById('play');
const speed = document.getElementById('speed');
slider.max = frames.length - 1;
document.getElementById('title').textContent = `${data.name} (robot ${data.robot})`;
if (grasp !== null) {
  const mark = document.getElementById('grasp-mark');
  mark.style.left = `${(100 * (grasp - first)) / Math.max(last - first, 1e-9)}%`;
  mark.style.display = 'block';
} else {
  document.getElementById('to-grasp').style.display = 'none';
}

let time = first;
let playing = false;
let redraw = true;
let clock = null;

function setPlaying(on) {
  playing = on && frames.length > 1;
  if (playing && time >= last) time = first;
  play.textContent = playing ? 'pause' : 'play';
  clock = null;
  if (!playing) history.replaceState(null, '', `#t=${time.toFixed(2)}`);
}

function seek(t) {
  time = Math.max(first, Math.min(last, t));
  redraw = true;
}

/** `#t=SECONDS`: that moment, paused; otherwise play from the start. */
function openFragment() {
  const m = /^#t=([-+0-9.eE]+)s?$/.exec(window.location.hash);
  const t = m ? Number(m[1]) : NaN;
  if (Number.isFinite(t)) {
    seek(t);
    setPlaying(false);
  } else {
    seek(first);
    setPlaying(true);
  }
}

play.addEventListener('click', () => setPlaying(!playing));
slider.addEventListener('input', () => {
  seek(times[Number(slider.value)]);
  setPlaying(false);
});
document.getElementById('to-grasp').addEventListener('click', () => {
  seek(grasp);
  setPlaying(false);
});
window.addEventListener('hashchange', openFragment);
window.addEventListener('keydown', (e) => {
  if (e.key === ' ') {
    e.preventDefault();
    setPlaying(!playing);
  } else if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
    const i = frameAt(time) + (e.key === 'ArrowRight' ? 1 : -1);
    seek(times[Math.max(0, Math.min(frames.length - 1, i))]);
    setPlaying(false);
  }
});

let shown = -1;
function render(now) {
  if (playing) {
    if (clock !== null) time += ((now - clock) / 1000) * Number(speed.value);
    clock = now;
    if (time >= last) {
      time = last;
      setPlaying(false);
    }
  }
  const i = frameAt(time);
  if (i !== shown || redraw) {
    show(i);
    placeCamera();
    renderer.render(scene, camera);
    shown = i;
    redraw = false;
  }
  requestAnimationFrame(render);
}

openFragment();
render(performance.now());
console.log(`replay: ready, ${frames.length} frames, showing t = ${times[shown].toFixed(3)} s`);
