// A scripted WebXR headset for the browser tests (installed before the page's scripts run).
//
// Headless Chromium has no XR device, so `navigator.xr` is replaced by this one: it offers an
// `immersive-vr` session whose single view is the canvas, and whose viewer pose in the
// reference space is what `window.fakeXR.pose(seconds since the session started)` returns
// ({position: [x, y, z], yaw: radians about +Y}). The session draws through the page's own
// requestAnimationFrame into the default framebuffer. It implements only what three.js's
// WebXRManager and VRButton call; it is a test fixture, not part of evakit.
(() => {
  const fakeXR = {
    started: 0, frames: 0, session: null,
    pose: (t) => ({ position: [Math.min(0.25 * t, 0.5), 1.6, 0], yaw: Math.min(0.5 * t, 0.6) }),
  };
  window.fakeXR = fakeXR;

  function matrixOf(position, yaw) {
    // column-major 4x4: rotation about +Y by yaw, then the translation
    const c = Math.cos(yaw), s = Math.sin(yaw);
    return new Float32Array([c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0,
      position[0], position[1], position[2], 1]);
  }

  function perspective(fovY, aspect, near, far) {
    const f = 1 / Math.tan(fovY / 2), nf = 1 / (near - far);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1,
      0, 0, 2 * far * near * nf, 0]);
  }

  class FakeLayer {
    constructor(session, gl) {
      this.framebuffer = null; // the canvas
      this.framebufferWidth = gl.drawingBufferWidth;
      this.framebufferHeight = gl.drawingBufferHeight;
      this.ignoreDepthValues = false;
    }
    getViewport() {
      return { x: 0, y: 0, width: this.framebufferWidth, height: this.framebufferHeight };
    }
  }

  class FakeSession extends EventTarget {
    constructor() {
      super();
      this.renderState = { depthNear: 0.1, depthFar: 1000, baseLayer: null };
      this.inputSources = [];
      this.enabledFeatures = ['local-floor'];
      this.environmentBlendMode = 'opaque';
      this.visibilityState = 'visible';
      this.ended = false;
    }
    updateRenderState(state) { Object.assign(this.renderState, state); }
    requestReferenceSpace(type) { return Promise.resolve({ type }); }
    requestAnimationFrame(callback) {
      return window.requestAnimationFrame((time) => {
        if (this.ended) return;
        fakeXR.frames += 1;
        const p = fakeXR.pose((performance.now() - fakeXR.started) / 1000);
        const transform = { matrix: matrixOf(p.position, p.yaw),
          position: { x: p.position[0], y: p.position[1], z: p.position[2], w: 1 },
          orientation: { x: 0, y: Math.sin(p.yaw / 2), z: 0, w: Math.cos(p.yaw / 2) } };
        const layer = this.renderState.baseLayer;
        const aspect = layer ? layer.framebufferWidth / layer.framebufferHeight : 16 / 9;
        const view = { eye: 'none', transform, projectionMatrix: perspective(1.6, aspect, 0.1, 1000) };
        callback(time, { session: this, getViewerPose: () => ({ transform, views: [view] }) });
      });
    }
    cancelAnimationFrame(id) { window.cancelAnimationFrame(id); }
    end() {
      this.ended = true;
      this.dispatchEvent(new Event('end'));
      return Promise.resolve();
    }
  }

  const xr = {
    isSessionSupported: (mode) => Promise.resolve(mode === 'immersive-vr'),
    requestSession: (mode) => {
      if (mode !== 'immersive-vr') return Promise.reject(new Error(`no ${mode} here`));
      fakeXR.session = new FakeSession();
      fakeXR.started = performance.now();
      return Promise.resolve(fakeXR.session);
    },
    addEventListener() {},
    removeEventListener() {},
  };
  Object.defineProperty(navigator, 'xr', { value: xr, configurable: true });
  window.XRWebGLLayer = FakeLayer;
  try { delete window.XRWebGLBinding; } catch (e) { /* not there */ }
  window.XRWebGLBinding = undefined;
  for (const ctx of [window.WebGLRenderingContext, window.WebGL2RenderingContext]) {
    if (ctx) ctx.prototype.makeXRCompatible = () => Promise.resolve();
  }
})();
