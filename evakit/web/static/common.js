// What the viewer and the bare baseline page share: renderer, lights and the scenery.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

// Quality presets. "default" is what a desktop gets; "low" is for headsets that must hold
// 90 fps (lower resolution); "high" adds antialiasing, physically based shading and shadows.
export const QUALITY = {
  low: { pixelRatio: 0.6, antialias: false, shadows: false, pbr: false, xrScale: 0.7 },
  default: { pixelRatio: 1.0, antialias: false, shadows: false, pbr: false, xrScale: 1.0 },
  high: { pixelRatio: 0, antialias: true, shadows: true, pbr: true, xrScale: 1.0 },
};

export function qualityFrom(params) {
  const name = params.get('quality') || 'default';
  return { name, ...(QUALITY[name] || QUALITY.default) };
}

export function makeRenderer(quality) {
  const renderer = new THREE.WebGLRenderer({ antialias: quality.antialias, powerPreference: 'high-performance' });
  renderer.setPixelRatio(quality.pixelRatio || window.devicePixelRatio);
  renderer.setSize(window.innerWidth, window.innerHeight);
  renderer.shadowMap.enabled = quality.shadows;
  document.body.appendChild(renderer.domElement);
  return renderer;
}

export function addLights(scene, quality, sunFrom) {
  scene.add(new THREE.HemisphereLight(0xdde6f0, 0x4a4a44, 1.6));
  const sun = new THREE.DirectionalLight(0xfff7e6, 2.2);
  const d = sunFrom || [4, 10, 6];
  sun.position.set(d[0] * 40, d[1] * 40, d[2] * 40);
  if (quality.shadows) {
    sun.castShadow = true;
    sun.shadow.mapSize.set(2048, 2048);
    Object.assign(sun.shadow.camera, { left: -30, right: 30, top: 30, bottom: -30, far: 200 });
  }
  scene.add(sun);
  return sun;
}

// The scenery exported by evakit.web.scene (the meshes pyrender draws). Without "pbr" the
// materials become Lambert (much cheaper in software WebGL), keeping their colours.
export async function loadScenery(scene, url, quality) {
  const gltf = await new GLTFLoader().loadAsync(url);
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    const m = o.material;
    if (!quality.pbr) {
      o.material = new THREE.MeshLambertMaterial({
        color: m.color, emissive: m.emissive, flatShading: true,
      });
    } else {
      m.flatShading = true;
      m.needsUpdate = true;
    }
    o.receiveShadow = quality.shadows;
    o.castShadow = quality.shadows;
    o.matrixAutoUpdate = false;
    o.updateMatrix();
  });
  scene.add(gltf.scene);
  return gltf.scene;
}

// requestAnimationFrame timestamps, for frame-rate measurements (read by tests/benchmarks).
export function frameClock() {
  const times = [];
  return {
    times,
    tick(t) { times.push(t); if (times.length > 20000) times.splice(0, 10000); },
    fps(windowMs) {
      if (times.length < 2) return 0;
      const end = times[times.length - 1];
      const start = windowMs ? end - windowMs : times[0];
      const inside = times.filter((t) => t >= start);
      if (inside.length < 2) return 0;
      return (inside.length - 1) * 1000 / (inside[inside.length - 1] - inside[0]);
    },
  };
}
