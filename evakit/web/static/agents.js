// Agents drawn from streamed joint positions: limbs as instanced cylinders, a head whose face
// (skin) and hair (back) show where it looks, and a nose along the gaze. Nothing here computes
// gaze: head yaw and pitch come from the server's engine with the joints.
import * as THREE from 'three';

// Joint order of evakit.gait.skeleton.JOINTS.
const J = { root: 0, spine: 1, neck: 2, head: 3, ls: 4, le: 5, lh: 6, rs: 7, re: 8, rh: 9,
  lhip: 10, lk: 11, lf: 12, rhip: 13, rk: 14, rf: 15 };

// [from, to, radius (m), colour slot]
const LIMBS = [
  [J.root, J.neck, 0.16, 'shirt'],
  [J.ls, J.rs, 0.065, 'shirt'],
  [J.lhip, J.rhip, 0.1, 'trousers'],
  [J.neck, J.head, 0.045, 'skin'],
  [J.ls, J.le, 0.05, 'shirt'], [J.le, J.lh, 0.04, 'skin'],
  [J.rs, J.re, 0.05, 'shirt'], [J.re, J.rh, 0.04, 'skin'],
  [J.lhip, J.lk, 0.075, 'trousers'], [J.lk, J.lf, 0.058, 'trousers'],
  [J.rhip, J.rk, 0.075, 'trousers'], [J.rk, J.rf, 0.058, 'trousers'],
];
// Rounded ends where limbs meet: [joint, radius, colour slot]
const KNOBS = [
  [J.ls, 0.065, 'shirt'], [J.rs, 0.065, 'shirt'], [J.le, 0.048, 'shirt'], [J.re, 0.048, 'shirt'],
  [J.lh, 0.05, 'skin'], [J.rh, 0.05, 'skin'], [J.lk, 0.07, 'trousers'], [J.rk, 0.07, 'trousers'],
  [J.lf, 0.07, 'shoes'], [J.rf, 0.07, 'shoes'], [J.lhip, 0.1, 'trousers'], [J.rhip, 0.1, 'trousers'],
];
const HEAD_R = 0.115;
const HAIR_TILT = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(1, 0, 0), -Math.PI * 0.35);

function srgb(c) { return new THREE.Color().setRGB(c[0], c[1], c[2], THREE.SRGBColorSpace); }

export class Crowd {
  constructor(scene, agents, quality) {
    this.n = agents.length;
    const Mat = quality.pbr ? THREE.MeshStandardMaterial : THREE.MeshLambertMaterial;
    const mat = new Mat({ color: 0xffffff });
    // Few segments where a software rasteriser pays per vertex for 96 instances (limbs and
    // joints, a few pixels wide at most distances); the 8 skulls keep more (the face reads).
    const cyl = new THREE.CylinderGeometry(1, 1, 1, 8, 1, true);
    const knob = new THREE.SphereGeometry(1, 8, 6);
    const ball = new THREE.SphereGeometry(1, 12, 8);
    const back = new THREE.SphereGeometry(1, 14, 10, 0, Math.PI * 2, 0, Math.PI * 0.62);
    const nose = new THREE.ConeGeometry(0.028, 0.07, 6);
    nose.rotateX(Math.PI / 2);
    nose.translate(0, -0.01, HEAD_R + 0.02);
    this.limbs = new THREE.InstancedMesh(cyl, mat, this.n * LIMBS.length);
    this.knobs = new THREE.InstancedMesh(knob, mat, this.n * KNOBS.length);
    this.heads = new THREE.InstancedMesh(ball, mat, this.n);
    this.hair = new THREE.InstancedMesh(back, mat, this.n);
    this.noses = new THREE.InstancedMesh(nose, mat, this.n);
    this.meshes = [this.limbs, this.knobs, this.heads, this.hair, this.noses];
    agents.forEach((a, i) => {
      const slot = { shirt: srgb(a.shirt), trousers: srgb(a.trousers), skin: srgb(a.skin),
        hair: srgb(a.hair), shoes: new THREE.Color(0x1e1a17) };
      LIMBS.forEach((l, k) => this.limbs.setColorAt(i * LIMBS.length + k, slot[l[3]]));
      KNOBS.forEach((l, k) => this.knobs.setColorAt(i * KNOBS.length + k, slot[l[2]]));
      this.heads.setColorAt(i, slot.skin);
      this.hair.setColorAt(i, slot.hair);
      this.noses.setColorAt(i, slot.skin.clone().multiplyScalar(0.8));
    });
    this.scale = agents.map((a) => a.limb_scale || 1);
    for (const m of this.meshes) {
      m.frustumCulled = false;
      m.castShadow = quality.shadows;
      m.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      scene.add(m);
    }
    this._m = new THREE.Matrix4();
    this._q = new THREE.Quaternion();
    this._qb = new THREE.Quaternion();
    this._a = new THREE.Vector3();
    this._b = new THREE.Vector3();
    this._d = new THREE.Vector3();
    this._s = new THREE.Vector3();
    this._up = new THREE.Vector3(0, 1, 0);
    this._e = new THREE.Euler(0, 0, 0, 'YXZ');
    this.joints = null;
  }

  setVisible(v) { for (const m of this.meshes) m.visible = v; }

  // joints: Float32Array(n*48) world positions; yaw/pitch: Float32Array(n), radians.
  update(joints, yaw, pitch) {
    this.joints = joints;
    const { _m: m, _q: q, _a: a, _b: b, _d: d, _s: s } = this;
    for (let i = 0; i < this.n; i++) {
      const o = i * 48;
      const sc = this.scale[i];
      LIMBS.forEach(([f, t, r], k) => {
        a.set(joints[o + f * 3], joints[o + f * 3 + 1], joints[o + f * 3 + 2]);
        b.set(joints[o + t * 3], joints[o + t * 3 + 1], joints[o + t * 3 + 2]);
        d.subVectors(b, a);
        const len = Math.max(d.length(), 1e-4);
        q.setFromUnitVectors(this._up, d.divideScalar(len));
        s.set(r * sc, len, r * sc);
        m.compose(a.add(b).multiplyScalar(0.5), q, s);
        this.limbs.setMatrixAt(i * LIMBS.length + k, m);
      });
      KNOBS.forEach(([jn, r], k) => {
        a.set(joints[o + jn * 3], joints[o + jn * 3 + 1], joints[o + jn * 3 + 2]);
        q.identity();
        s.setScalar(r * sc);
        m.compose(a, q, s);
        this.knobs.setMatrixAt(i * KNOBS.length + k, m);
      });
      // the skull sits above the head joint along the neck->head line
      a.set(joints[o + J.neck * 3], joints[o + J.neck * 3 + 1], joints[o + J.neck * 3 + 2]);
      b.set(joints[o + J.head * 3], joints[o + J.head * 3 + 1], joints[o + J.head * 3 + 2]);
      d.subVectors(b, a);
      const nl = Math.max(d.length(), 1e-4);
      b.copy(a).addScaledVector(d, Math.max(1, (HEAD_R + 0.05) / nl));
      this._e.set(pitch[i], yaw[i], 0);
      q.setFromEuler(this._e);
      s.setScalar(HEAD_R);
      m.compose(b, q, s);
      this.heads.setMatrixAt(i, m);
      s.setScalar(HEAD_R * 1.06);
      // hair: the cap's pole points backwards and up from the face
      m.compose(b, this._qb.copy(q).multiply(HAIR_TILT), s);
      this.hair.setMatrixAt(i, m);
      s.setScalar(1);
      m.compose(b, q, s);
      this.noses.setMatrixAt(i, m);
    }
    for (const mesh of this.meshes) mesh.instanceMatrix.needsUpdate = true;
  }

  // Screen points (CSS pixels) of every agent's torso middle and skull, for tests.
  project(camera, width, height) {
    const out = [];
    if (!this.joints) return out;
    const v = new THREE.Vector3();
    for (let i = 0; i < this.n; i++) {
      const o = i * 48;
      const pts = [];
      for (const [f, t] of [[J.root, J.neck], [J.spine, J.spine], [J.lhip, J.lk], [J.rhip, J.rk]]) {
        v.set((this.joints[o + f * 3] + this.joints[o + t * 3]) / 2,
          (this.joints[o + f * 3 + 1] + this.joints[o + t * 3 + 1]) / 2,
          (this.joints[o + f * 3 + 2] + this.joints[o + t * 3 + 2]) / 2);
        const dist = v.distanceTo(camera.getWorldPosition(new THREE.Vector3()));
        v.project(camera);
        pts.push({ x: (v.x + 1) / 2 * width, y: (1 - v.y) / 2 * height, z: v.z, dist });
      }
      out.push(pts);
    }
    return out;
  }
}
