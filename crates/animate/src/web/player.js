// The rigidtree motion player: reads the motion from the page's JSON data element and draws it
// with WebGL 1 (no library). Frames hold the world pose of every link, written by the engine
// (crates/animate/src/lib.rs describes the packing); the player interpolates between frames
// (positions linearly, orientations by normalised quaternion interpolation), draws each link's
// URDF shapes (boxes, cylinders, spheres) or else its capsules and box of equivalent inertia, the
// ground grid, the world axes and the overlays (centre of mass, ZMP, support polygon, force
// arrows), and answers the mouse and the controls.
//
// Test hook: window.rigidtreeTest (setTime, getTime, play, pause, ...) and the URL fragment,
// e.g. motion.html#t=2.5&view=side&follow=0&play=1; the body's data-time, data-draws and
// data-errors attributes mirror the state for tools that read the DOM.
(function () {
  "use strict";

  // ---------------------------------------------------------------------------------------
  // Errors: every uncaught error is counted, shown and mirrored in the DOM.
  // ---------------------------------------------------------------------------------------
  const errors = [];
  function fail(message) {
    errors.push(String(message));
    document.body.dataset.errors = String(errors.length);
    const box = document.getElementById("rt-error");
    box.hidden = false;
    box.textContent = "rigidtree player: " + errors.join("; ");
  }
  window.addEventListener("error", (e) => fail(e.message));
  window.addEventListener("unhandledrejection", (e) => fail(e.reason));
  const consoleError = console.error.bind(console);
  console.error = (...args) => { fail(args.join(" ")); consoleError(...args); };
  document.body.dataset.errors = "0";

  // ---------------------------------------------------------------------------------------
  // The data: base64 little-endian arrays in a JSON object.
  // ---------------------------------------------------------------------------------------
  const D = JSON.parse(document.getElementById("rt-data").textContent);

  /** The bytes of a base64 string as an ArrayBuffer. */
  function buffer(b64) {
    const s = atob(b64);
    const bytes = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
    return bytes.buffer;
  }
  // Typed arrays read in the platform's byte order, little-endian on every browser platform.
  const time = new Float64Array(buffer(D.time));
  const position = new Int16Array(buffer(D.position));
  const rotation = new Int16Array(buffer(D.rotation));
  const comData = new Int16Array(buffer(D.com));
  const zmpData = new Int16Array(buffer(D.zmp));
  const supportData = new Int16Array(buffer(D.support));
  const tauData = new Float32Array(buffer(D.tau));
  const rootData = new Uint16Array(buffer(D.root));
  // Per frame: the arrow count, then maxArrows × [origin x y z, force x y z] (m, N, world).
  const arrowData = new Float32Array(buffer(D.arrows || ""));
  const F = time.length;
  const L = D.links.length;
  const N = D.joints.length;
  const S = D.posScale;
  const R = D.radius;
  const t0 = time[0];
  const t1 = time[F - 1];
  const hasTau = tauData.length === F * N && N > 0;
  const ARROW_STRIDE = 1 + 6 * (D.maxArrows || 0);
  const hasArrows = D.maxArrows > 0 && arrowData.length === F * ARROW_STRIDE;
  const hasShapes = D.links.some((link) => link.shapes && link.shapes.length > 0);

  // Per joint, what |τ| is divided by for the colours: the effort limit, else the peak |τ| of
  // the motion (said so in the legend).
  const tauScale = new Float64Array(N);
  const tauScaleIsLimit = [];
  for (let j = 0; j < N; j++) {
    const effort = D.joints[j].effort;
    if (effort) {
      tauScale[j] = effort;
      tauScaleIsLimit.push(true);
    } else {
      let peak = 0;
      for (let f = 0; f < F && hasTau; f++) peak = Math.max(peak, Math.abs(tauData[f * N + j]));
      tauScale[j] = peak > 0 ? peak : 1;
      tauScaleIsLimit.push(false);
    }
  }
  // The drawn link moved by joint j.
  const linkOfJoint = new Int32Array(N).fill(-1);
  D.links.forEach((link, k) => { if (link.joint >= 0) linkOfJoint[link.joint] = k; });

  // ---------------------------------------------------------------------------------------
  // Small vector and matrix helpers (column-major 4×4 as WebGL expects).
  // ---------------------------------------------------------------------------------------
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.sqrt(dot(a, a));
  const unit = (a) => { const n = norm(a); return n > 0 ? scale(a, 1 / n) : [0, 0, 1]; };

  /** The 3×3 rotation (rows) of a unit quaternion [x, y, z, w]. */
  function quatMatrix(q) {
    const [x, y, z, w] = q;
    return [
      [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ];
  }
  const mulMatVec = (m, v) => [dot(m[0], v), dot(m[1], v), dot(m[2], v)];
  function mulMat(a, b) {
    const out = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
    for (let i = 0; i < 3; i++)
      for (let j = 0; j < 3; j++)
        out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    return out;
  }
  /** A rotation whose third column is the unit vector z. */
  function frameAlong(z) {
    const helper = Math.abs(z[2]) < 0.9 ? [0, 0, 1] : [1, 0, 0];
    const x = unit(cross(helper, z));
    const y = cross(z, x);
    return [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]];
  }
  function mat4Mul(a, b) {
    const o = new Float32Array(16);
    for (let c = 0; c < 4; c++)
      for (let r = 0; r < 4; r++) {
        let s = 0;
        for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
        o[c * 4 + r] = s;
      }
    return o;
  }
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2);
    const o = new Float32Array(16);
    o[0] = f / aspect; o[5] = f; o[10] = (far + near) / (near - far); o[11] = -1;
    o[14] = (2 * far * near) / (near - far);
    return o;
  }
  function lookAt(eye, target, up) {
    const zc = unit(sub(eye, target));
    const xc = unit(cross(up, zc));
    const yc = cross(zc, xc);
    return new Float32Array([
      xc[0], yc[0], zc[0], 0, xc[1], yc[1], zc[1], 0, xc[2], yc[2], zc[2], 0,
      -dot(xc, eye), -dot(yc, eye), -dot(zc, eye), 1,
    ]);
  }

  // ---------------------------------------------------------------------------------------
  // WebGL: one shader (Lambert shading, or flat colour for lines), unit meshes.
  // ---------------------------------------------------------------------------------------
  const canvas = document.getElementById("rt-canvas");
  const gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    fail("this browser has no WebGL: the motion cannot be drawn");
    return;
  }
  const VERTEX = `
    attribute vec3 aPos;
    attribute vec3 aNormal;
    uniform mat4 uViewProj;
    uniform mat4 uModel;
    uniform mat3 uNormal;
    varying vec3 vNormal;
    void main() {
      vNormal = uNormal * aNormal;
      gl_Position = uViewProj * uModel * vec4(aPos, 1.0);
    }`;
  const FRAGMENT = `
    precision mediump float;
    uniform vec4 uColor;
    uniform float uLit;
    varying vec3 vNormal;
    void main() {
      vec3 n = normalize(vNormal);
      float key = max(dot(n, normalize(vec3(0.4, -0.5, 0.8))), 0.0);
      float fill = max(dot(n, normalize(vec3(-0.6, 0.7, 0.3))), 0.0);
      float shade = mix(1.0, 0.35 + 0.55 * key + 0.2 * fill, uLit);
      gl_FragColor = vec4(uColor.rgb * shade, uColor.a);
    }`;
  function compile(type, source) {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  const program = gl.createProgram();
  gl.attachShader(program, compile(gl.VERTEX_SHADER, VERTEX));
  gl.attachShader(program, compile(gl.FRAGMENT_SHADER, FRAGMENT));
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
  gl.useProgram(program);
  const loc = {
    pos: gl.getAttribLocation(program, "aPos"),
    normal: gl.getAttribLocation(program, "aNormal"),
    viewProj: gl.getUniformLocation(program, "uViewProj"),
    model: gl.getUniformLocation(program, "uModel"),
    normalMat: gl.getUniformLocation(program, "uNormal"),
    color: gl.getUniformLocation(program, "uColor"),
    lit: gl.getUniformLocation(program, "uLit"),
  };

  /** Uploads a mesh of interleaved [x y z nx ny nz] vertices and 16-bit indices. */
  function mesh(vertices, indices) {
    const vbo = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, vbo);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(vertices), gl.STATIC_DRAW);
    const ibo = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, ibo);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, new Uint16Array(indices), gl.STATIC_DRAW);
    return { vbo, ibo, count: indices.length };
  }
  // The cube [−1, 1]³, four vertices per face for flat normals.
  const BOX = (() => {
    const v = [], idx = [];
    for (let axis = 0; axis < 3; axis++)
      for (const sign of [-1, 1]) {
        const n = [0, 0, 0]; n[axis] = sign;
        const u = [0, 0, 0]; u[(axis + 1) % 3] = 1;
        const w = [0, 0, 0]; w[(axis + 2) % 3] = 1;
        const base = v.length / 6;
        for (const [a, b] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
          const p = add(n, add(scale(u, a), scale(w, b)));
          v.push(...p, ...n);
        }
        if (sign > 0) idx.push(base, base + 1, base + 2, base, base + 2, base + 3);
        else idx.push(base, base + 2, base + 1, base, base + 3, base + 2);
      }
    return mesh(v, idx);
  })();
  // The cylinder of radius 1 from z = 0 to z = 1, without caps (the capsules' spheres cover them).
  const CYLINDER = (() => {
    const v = [], idx = [], K = 18;
    for (let k = 0; k <= K; k++) {
      const a = (2 * Math.PI * k) / K, c = Math.cos(a), s = Math.sin(a);
      v.push(c, s, 0, c, s, 0, c, s, 1, c, s, 0);
    }
    for (let k = 0; k < K; k++) {
      const i = 2 * k;
      idx.push(i, i + 2, i + 1, i + 1, i + 2, i + 3);
    }
    return mesh(v, idx);
  })();
  // The closed cylinder of radius 1 from z = −1 to z = 1 (a URDF cylinder, scaled).
  const SOLID_CYLINDER = (() => {
    const v = [], idx = [], K = 24;
    for (let k = 0; k <= K; k++) {
      const a = (2 * Math.PI * k) / K, c = Math.cos(a), s = Math.sin(a);
      v.push(c, s, -1, c, s, 0, c, s, 1, c, s, 0);
    }
    for (let k = 0; k < K; k++) {
      const i = 2 * k;
      idx.push(i, i + 2, i + 1, i + 1, i + 2, i + 3);
    }
    for (const z of [-1, 1]) {
      const centre = v.length / 6;
      v.push(0, 0, z, 0, 0, z);
      for (let k = 0; k <= K; k++) {
        const a = (2 * Math.PI * k) / K;
        v.push(Math.cos(a), Math.sin(a), z, 0, 0, z);
      }
      for (let k = 0; k < K; k++)
        if (z > 0) idx.push(centre, centre + 1 + k, centre + 2 + k);
        else idx.push(centre, centre + 2 + k, centre + 1 + k);
    }
    return mesh(v, idx);
  })();
  // The cone of base radius 1 at z = 0 and apex at z = 1 (arrow heads), with its base.
  const CONE = (() => {
    const v = [], idx = [], K = 18, slope = Math.SQRT1_2;
    for (let k = 0; k <= K; k++) {
      const a = (2 * Math.PI * k) / K, c = Math.cos(a), s = Math.sin(a);
      v.push(c, s, 0, c * slope, s * slope, slope, 0, 0, 1, c * slope, s * slope, slope);
    }
    for (let k = 0; k < K; k++) idx.push(2 * k, 2 * k + 2, 2 * k + 1);
    const centre = v.length / 6;
    v.push(0, 0, 0, 0, 0, -1);
    for (let k = 0; k <= K; k++) {
      const a = (2 * Math.PI * k) / K;
      v.push(Math.cos(a), Math.sin(a), 0, 0, 0, -1);
    }
    for (let k = 0; k < K; k++) idx.push(centre, centre + 2 + k, centre + 1 + k);
    return mesh(v, idx);
  })();
  // The sphere of radius 1.
  const SPHERE = (() => {
    const v = [], idx = [], LAT = 10, LON = 18;
    for (let i = 0; i <= LAT; i++) {
      const th = (Math.PI * i) / LAT;
      for (let j = 0; j <= LON; j++) {
        const ph = (2 * Math.PI * j) / LON;
        const p = [Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th)];
        v.push(...p, ...p);
      }
    }
    for (let i = 0; i < LAT; i++)
      for (let j = 0; j < LON; j++) {
        const a = i * (LON + 1) + j, b = a + LON + 1;
        idx.push(a, b, a + 1, a + 1, b, b + 1);
      }
    return mesh(v, idx);
  })();
  const lineBuffer = gl.createBuffer();

  let viewProj = null;
  /** Draws `m` placed by rotation `rot` (rows), per-axis scale `s` and translation `p`. */
  function drawMesh(m, rot, s, p, color) {
    // uModel = [rot · diag(s) | p]; normals go through rot · diag(1/s) (then normalised).
    const model = new Float32Array(16), nm = new Float32Array(9);
    for (let c = 0; c < 3; c++)
      for (let r = 0; r < 3; r++) {
        model[c * 4 + r] = rot[r][c] * s[c];
        nm[c * 3 + r] = rot[r][c] / (s[c] || 1);
      }
    model[12] = p[0]; model[13] = p[1]; model[14] = p[2]; model[15] = 1;
    gl.uniformMatrix4fv(loc.model, false, model);
    gl.uniformMatrix3fv(loc.normalMat, false, nm);
    gl.uniform4fv(loc.color, color);
    gl.uniform1f(loc.lit, 1);
    gl.bindBuffer(gl.ARRAY_BUFFER, m.vbo);
    gl.enableVertexAttribArray(loc.normal);
    gl.vertexAttribPointer(loc.pos, 3, gl.FLOAT, false, 24, 0);
    gl.vertexAttribPointer(loc.normal, 3, gl.FLOAT, false, 24, 12);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, m.ibo);
    gl.drawElements(gl.TRIANGLES, m.count, gl.UNSIGNED_SHORT, 0);
  }
  const IDENTITY3 = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
  /** Draws GL lines (`mode` LINES or LINE_LOOP) through world points, unlit. */
  function drawLines(points, color, mode) {
    const model = new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    gl.uniformMatrix4fv(loc.model, false, model);
    gl.uniform4fv(loc.color, color);
    gl.uniform1f(loc.lit, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, lineBuffer);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(points.flat()), gl.STREAM_DRAW);
    gl.disableVertexAttribArray(loc.normal);
    gl.vertexAttrib3f(loc.normal, 0, 0, 1);
    gl.vertexAttribPointer(loc.pos, 3, gl.FLOAT, false, 12, 0);
    gl.drawArrays(mode === undefined ? gl.LINES : mode, 0, points.length);
  }
  function drawSphere(p, r, color) { drawMesh(SPHERE, IDENTITY3, [r, r, r], p, color); }
  /** A cylinder from a to b of radius r (with spheres at both ends when `caps`). */
  function drawRod(a, b, r, color, caps) {
    const d = sub(b, a), len = norm(d);
    if (len > 1e-9) drawMesh(CYLINDER, frameAlong(scale(d, 1 / len)), [r, r, len], a, color);
    if (caps) { drawSphere(a, r, color); drawSphere(b, r, color); }
  }
  gl.enableVertexAttribArray(loc.pos);
  gl.enable(gl.DEPTH_TEST);
  gl.enable(gl.BLEND);
  gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);

  // ---------------------------------------------------------------------------------------
  // The state at a time: interpolated link poses and overlays.
  // ---------------------------------------------------------------------------------------
  /** The frame i with time[i] ≤ t < time[i + 1] and the fraction a between them. */
  function locate(t) {
    if (t <= t0 || F === 1) return [0, 0];
    if (t >= t1) return [F - 1, 0];
    let lo = 0, hi = F - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (time[mid] <= t) lo = mid; else hi = mid;
    }
    return [lo, (t - time[lo]) / (time[hi] - time[lo])];
  }
  const vec16 = (arr, i) => [arr[i] * S, arr[i + 1] * S, arr[i + 2] * S];
  const lerp = (a, b, s) => [a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s, a[2] + (b[2] - a[2]) * s];

  /** World position and rotation (rows) of link k at frame i + a. */
  function linkPose(i, a, k) {
    const j = Math.min(i + 1, F - 1);
    const p = lerp(vec16(position, (i * L + k) * 3), vec16(position, (j * L + k) * 3), a);
    const qa = [], qb = [];
    for (let c = 0; c < 4; c++) {
      qa.push(rotation[(i * L + k) * 4 + c] / 32767);
      qb.push(rotation[(j * L + k) * 4 + c] / 32767);
    }
    const sign = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3] < 0 ? -1 : 1;
    const q = qa.map((x, c) => x + (sign * qb[c] - x) * a);
    const n = Math.hypot(q[0], q[1], q[2], q[3]) || 1;
    return { p, rot: quatMatrix(q.map((x) => x / n)) };
  }
  function comAt(i, a) {
    const j = Math.min(i + 1, F - 1);
    return lerp(vec16(comData, i * 3), vec16(comData, j * 3), a);
  }
  /** The ZMP of the nearer frame (undefined where the support does not push). */
  function zmpAt(i, a) {
    if (!D.walk) return null;
    const f = a < 0.5 ? i : Math.min(i + 1, F - 1);
    if (zmpData[f * 3] === -32768) return null;
    return vec16(zmpData, f * 3);
  }
  function supportAt(i, a) {
    const f = a < 0.5 ? i : Math.min(i + 1, F - 1);
    const stride = 1 + 2 * D.maxSupport;
    const count = supportData[f * stride];
    const out = [];
    for (let k = 0; k < count; k++)
      out.push([supportData[f * stride + 1 + 2 * k] * S, supportData[f * stride + 2 + 2 * k] * S]);
    return out;
  }
  /** The force arrows of the nearer frame: [{origin, force}] (world, m and N). */
  function arrowsAt(i, a) {
    if (!hasArrows) return [];
    const f = a < 0.5 ? i : Math.min(i + 1, F - 1);
    const base = f * ARROW_STRIDE, out = [];
    for (let k = 0; k < arrowData[base]; k++) {
      const o = base + 1 + 6 * k;
      out.push({
        origin: [arrowData[o], arrowData[o + 1], arrowData[o + 2]],
        force: [arrowData[o + 3], arrowData[o + 4], arrowData[o + 5]],
      });
    }
    return out;
  }
  function tauAt(i, a) {
    const j = Math.min(i + 1, F - 1);
    const out = new Float64Array(N);
    for (let k = 0; k < N; k++) out[k] = tauData[i * N + k] + (tauData[j * N + k] - tauData[i * N + k]) * a;
    return out;
  }

  // The ground: z = 0 for a walk (the soles' plane), else just below the lowest point drawn
  // (link origins, and the boxes by their bounding spheres).
  let ground = 0, lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
  {
    let minZ = Infinity;
    for (let f = 0; f < F; f++)
      for (let k = 0; k < L; k++) {
        const p = vec16(position, (f * L + k) * 3);
        minZ = Math.min(minZ, p[2] - R);
        const link = D.links[k];
        const boxes = (link.box && !link.shapesOnly ? [link.box] : []).concat(link.shapes || []);
        if (boxes.length && !D.walk) {
          const rot = linkPose(f, 0, k).rot;
          for (const box of boxes) {
            const c = add(p, mulMatVec(rot, box.center));
            minZ = Math.min(minZ, c[2] - norm(box.half));
          }
        }
        lo = [Math.min(lo[0], p[0]), Math.min(lo[1], p[1])];
        hi = [Math.max(hi[0], p[0]), Math.max(hi[1], p[1])];
      }
    if (!D.walk) ground = minZ - 0.02 * D.size;
  }
  const GRID_STEP = D.size > 3 ? 0.5 : 0.1;
  const gridLines = (() => {
    const margin = Math.max(0.6 * D.size, 2 * GRID_STEP);
    const x0 = Math.floor((lo[0] - margin) / GRID_STEP) * GRID_STEP, x1 = Math.ceil((hi[0] + margin) / GRID_STEP) * GRID_STEP;
    const y0 = Math.floor((lo[1] - margin) / GRID_STEP) * GRID_STEP, y1 = Math.ceil((hi[1] + margin) / GRID_STEP) * GRID_STEP;
    const pts = [];
    for (let x = x0; x <= x1 + 1e-9; x += GRID_STEP) pts.push([x, y0, ground], [x, y1, ground]);
    for (let y = y0; y <= y1 + 1e-9; y += GRID_STEP) pts.push([x0, y, ground], [x1, y, ground]);
    return pts;
  })();

  // ---------------------------------------------------------------------------------------
  // Camera: orbit (yaw, pitch, distance) around a target, which follows the CoM on demand.
  // ---------------------------------------------------------------------------------------
  const params = new URLSearchParams(location.hash.replace(/^#/, ""));
  const home = comAt(0, 0);
  const camera = { yaw: -0.9, pitch: 0.28, dist: 2.8 * D.size, pan: [0, 0, 0] };
  const VIEWS = {
    reset: { yaw: -0.9, pitch: 0.28 },
    front: { yaw: 0, pitch: 0.04 },
    side: { yaw: -Math.PI / 2, pitch: 0.04 },
    top: { yaw: -Math.PI / 2, pitch: Math.PI / 2 - 1e-3 },
  };
  let follow = D.walk && params.get("follow") !== "0";
  function setView(name) {
    const v = VIEWS[name] || VIEWS.reset;
    camera.yaw = v.yaw; camera.pitch = v.pitch;
    if (name === "reset") { camera.dist = 2.8 * D.size; camera.pan = [0, 0, 0]; }
    requestDraw();
  }

  // ---------------------------------------------------------------------------------------
  // Drawing one picture.
  // ---------------------------------------------------------------------------------------
  const ui = {
    play: document.getElementById("rt-play"),
    slider: document.getElementById("rt-slider"),
    speed: document.getElementById("rt-speed"),
    time: document.getElementById("rt-time"),
    info: document.getElementById("rt-info"),
    legend: document.getElementById("rt-legend"),
    com: document.getElementById("rt-com"),
    zmp: document.getElementById("rt-zmp"),
    tau: document.getElementById("rt-tau"),
    boxes: document.getElementById("rt-boxes"),
    shapes: document.getElementById("rt-shapes"),
    forces: document.getElementById("rt-forces"),
    axes: document.getElementById("rt-axes"),
  };
  if (!D.walk) document.getElementById("rt-zmp-label").hidden = true;
  if (!hasTau) document.getElementById("rt-tau-label").hidden = true;
  if (!hasShapes) document.getElementById("rt-shapes-label").hidden = true;
  if (!hasArrows) document.getElementById("rt-forces-label").hidden = true;
  if (params.get("shapes") === "0") ui.shapes.checked = false;
  if (params.get("axes") === "1") ui.axes.checked = true;
  if (params.get("torques") === "0") ui.tau.checked = false;
  // For pixel tests: `robot=0` draws only the ground and the axes, `hud=0` hides the text.
  let showRobot = params.get("robot") !== "0";
  function showHud(on) {
    for (const id of ["rt-hud", "rt-legend", "rt-controls"]) document.getElementById(id).hidden = !on;
  }
  if (params.get("hud") === "0") showHud(false);

  const BODY = [0.62, 0.67, 0.76, 1];
  const ROD = [0.32, 0.36, 0.46, 1];
  const FORCE = [0.9, 0.45, 0.05, 1];
  /** The columns `axes` (as the page stores them) placed by a link rotation (rows). */
  const placed = (rot, axes) => mulMat(rot, [
    [axes[0][0], axes[1][0], axes[2][0]],
    [axes[0][1], axes[1][1], axes[2][1]],
    [axes[0][2], axes[1][2], axes[2][2]],
  ]);
  const SHAPE_MESH = { box: BOX, cylinder: SOLID_CYLINDER, sphere: SPHERE };
  /** The torque colour ramp: grey-blue at 0, yellow at 0.5, red at 1 and above. */
  function torqueColor(r) {
    const s = Math.min(Math.max(r, 0), 1);
    const a = [120, 140, 170], b = [240, 200, 40], c = [220, 30, 30];
    const mix = s < 0.5 ? lerp(a, b, s / 0.5) : lerp(b, c, (s - 0.5) / 0.5);
    return [mix[0] / 255, mix[1] / 255, mix[2] / 255, 1];
  }

  let current = t0, draws = 0;
  function draw() {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(0.957, 0.961, 0.969, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);

    const [i, a] = locate(current);
    const com = comAt(i, a);
    const target = add(follow ? [com[0], com[1], home[2]] : home, camera.pan);
    const cp = Math.cos(camera.pitch);
    const eye = add(target, scale([cp * Math.cos(camera.yaw), cp * Math.sin(camera.yaw), Math.sin(camera.pitch)], camera.dist));
    const up = Math.abs(camera.pitch) > 1.5 ? [Math.cos(camera.yaw + Math.PI), Math.sin(camera.yaw + Math.PI), 0] : [0, 0, 1];
    viewProj = mat4Mul(perspective(0.6, w / h, camera.dist * 0.01, camera.dist * 100), lookAt(eye, target, up));
    gl.uniformMatrix4fv(loc.viewProj, false, viewProj);

    // Ground grid and world axes.
    drawLines(gridLines, [0.78, 0.8, 0.84, 1]);
    const axisLength = 0.25 * D.size, axisRadius = 0.3 * R;
    drawRod([0, 0, ground], [axisLength, 0, ground], axisRadius, [0.85, 0.2, 0.2, 1], false);
    drawRod([0, 0, ground], [0, axisLength, ground], axisRadius, [0.2, 0.7, 0.25, 1], false);
    drawRod([0, 0, ground], [0, 0, ground + axisLength], axisRadius, [0.2, 0.35, 0.9, 1], false);

    if (!showRobot) return finish(i, a, null);

    // The links.
    const tau = hasTau ? tauAt(i, a) : null;
    const colorTorque = tau && ui.tau.checked;
    for (let k = 0; k < L; k++) {
      const link = D.links[k];
      const pose = linkPose(i, a, k);
      const world = (v) => add(pose.p, mulMatVec(pose.rot, v));
      let body = BODY, rod = ROD;
      if (colorTorque && link.joint >= 0) {
        body = torqueColor(Math.abs(tau[link.joint]) / tauScale[link.joint]);
        rod = body;
      }
      // The URDF shapes, in their material colour unless the torques colour the link; when
      // they are the link's whole visual they replace its capsules and its inertia box.
      const shapes = ui.shapes.checked && link.shapes ? link.shapes : [];
      for (const shape of shapes) {
        const color = colorTorque && link.joint >= 0 ? body : shape.rgba || BODY;
        drawMesh(SHAPE_MESH[shape.kind], placed(pose.rot, shape.axes), shape.half, world(shape.center), color);
      }
      const replaced = shapes.length > 0 && link.shapesOnly;
      if (!replaced) for (const [from, to] of link.capsules) drawRod(world(from), world(to), R, rod, true);
      if (link.box && ui.boxes.checked && !replaced)
        drawMesh(BOX, placed(pose.rot, link.box.axes), link.box.half, world(link.box.center), body);
      if (ui.axes.checked && link.axis) {
        const o = world(link.axis[0]), u = mulMatVec(pose.rot, link.axis[1]);
        const half = 0.08 * D.size;
        drawRod(sub(o, scale(u, half)), add(o, scale(u, half)), 0.35 * R, [0.55, 0.2, 0.75, 1], false);
      }
    }

    // Overlays: CoM and its ground projection; ZMP and support polygon.
    const lift = 1e-3 * D.size;
    if (ui.com.checked) {
      gl.disable(gl.DEPTH_TEST);
      drawSphere(com, 1.8 * R, [0.1, 0.65, 0.2, 1]);
      gl.enable(gl.DEPTH_TEST);
      drawMesh(SPHERE, IDENTITY3, [2.2 * R, 2.2 * R, 0.1 * R], [com[0], com[1], ground + lift], [0.1, 0.65, 0.2, 1]);
      drawLines([com, [com[0], com[1], ground]], [0.1, 0.5, 0.15, 1]);
    }
    if (D.walk && ui.zmp.checked) {
      const poly = supportAt(i, a);
      if (poly.length >= 2)
        drawLines(poly.map((p) => [p[0], p[1], ground + lift]), [0.95, 0.5, 0.05, 1], gl.LINE_LOOP);
      const z = zmpAt(i, a);
      if (z) drawMesh(SPHERE, IDENTITY3, [2 * R, 2 * R, 0.15 * R], [z[0], z[1], ground + 2 * lift], [0.85, 0.1, 0.1, 1]);
    }

    // Force arrows (contact forces): a shaft and a head, |f| · forceScale long.
    if (hasArrows && ui.forces.checked) {
      for (const { origin, force } of arrowsAt(i, a)) {
        const length = norm(force) * D.forceScale;
        if (length < 1e-6) continue;
        const u = scale(force, 1 / norm(force));
        const head = Math.min(0.35 * length, 6 * R);
        const neck = add(origin, scale(u, length - head));
        drawRod(origin, neck, 0.5 * R, FORCE, false);
        drawMesh(CONE, frameAlong(u), [1.4 * R, 1.4 * R, head], neck, FORCE);
      }
    }

    finish(i, a, tau);
  }

  /** The text of the heads-up display and the state mirrored in the DOM. */
  function finish(i, a, tau) {
    const f = a < 0.5 ? i : Math.min(i + 1, F - 1);
    ui.time.textContent = `t = ${current.toFixed(3)} s / ${t1.toFixed(3)} s`;
    ui.info.textContent = `frame ${f + 1}/${F} · ${D.rows} rows · root ${D.roots[rootData[f]] || "?"}`;
    ui.slider.value = String(t1 > t0 ? Math.round(((current - t0) / (t1 - t0)) * 1000) : 0);
    legend(tau);
    draws++;
    document.body.dataset.time = current.toFixed(4);
    document.body.dataset.draws = String(draws);
  }

  /** The legend: the colour scale and the three joints nearest their limit. */
  function legend(tau) {
    const parts = [];
    if (tau && ui.tau.checked) {
      const source = D.torques === "rnea" ? "τ from the RNEA" : "τ given";
      parts.push(`${source}: |τ| / effort limit <span class="rt-bar"></span> 0 … 1`);
      if (!tauScaleIsLimit.every((x) => x)) parts.push("(joints without a limit: |τ| / its peak)");
      const order = Array.from(tau.keys()).sort((x, y) => Math.abs(tau[y]) / tauScale[y] - Math.abs(tau[x]) / tauScale[x]);
      for (const j of order.slice(0, 3))
        parts.push(`${D.joints[j].name}: ${tau[j].toFixed(3)} N·m (${((100 * Math.abs(tau[j])) / tauScale[j]).toFixed(0)} %)`);
    }
    if (ui.com.checked) parts.push('<span style="color:#1a9a33">●</span> centre of mass');
    if (D.walk && ui.zmp.checked) parts.push('<span style="color:#d91a1a">●</span> ZMP <span style="color:#f2800d">▭</span> support polygon');
    if (hasArrows && ui.forces.checked)
      parts.push(`<span style="color:#e6730d">➔</span> force (${(D.size / 2).toFixed(2)} m = ${(D.size / 2 / D.forceScale).toFixed(0)} N, the weight)`);
    ui.legend.innerHTML = parts.join("<br>");
  }

  let pending = false;
  function requestDraw() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; draw(); });
  }

  // ---------------------------------------------------------------------------------------
  // Playback and controls.
  // ---------------------------------------------------------------------------------------
  let playing = false, last = null;
  function tick(now) {
    if (!playing) return;
    if (last !== null) {
      current += ((now - last) / 1000) * Number(ui.speed.value);
      if (current > t1) current = t0 + ((current - t0) % Math.max(t1 - t0, 1e-9));
    }
    last = now;
    draw();
    requestAnimationFrame(tick);
  }
  function play() {
    if (playing) return;
    playing = true; last = null;
    ui.play.textContent = "❚❚";
    requestAnimationFrame(tick);
  }
  function pause() { playing = false; ui.play.textContent = "▶"; requestDraw(); }
  function setTime(t) { current = Math.min(Math.max(t, t0), t1); draw(); }

  ui.play.addEventListener("click", () => (playing ? pause() : play()));
  ui.slider.addEventListener("input", () => setTime(t0 + (Number(ui.slider.value) / 1000) * (t1 - t0)));
  for (const el of [ui.com, ui.zmp, ui.tau, ui.boxes, ui.axes, ui.shapes, ui.forces]) el.addEventListener("change", requestDraw);
  document.querySelectorAll("[data-view]").forEach((b) => b.addEventListener("click", () => setView(b.dataset.view)));
  window.addEventListener("resize", requestDraw);
  window.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" && e.target.type !== "checkbox") return;
    if (e.key === " ") { e.preventDefault(); playing ? pause() : play(); }
    else if (e.key === "r") setView("reset");
    else if (e.key === "ArrowRight") setTime(current + 1 / 30);
    else if (e.key === "ArrowLeft") setTime(current - 1 / 30);
  });

  // Mouse: left drag orbits, right drag (or shift + left) pans, the wheel zooms.
  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      const k = (camera.dist * 1.2) / canvas.clientHeight;
      const right = [-Math.sin(camera.yaw), Math.cos(camera.yaw), 0];
      const upv = cross(right, [Math.cos(camera.pitch) * Math.cos(camera.yaw), Math.cos(camera.pitch) * Math.sin(camera.yaw), Math.sin(camera.pitch)]);
      camera.pan = add(camera.pan, add(scale(right, -dx * k), scale(unit(upv), -dy * k)));
    } else {
      camera.yaw -= dx * 0.008;
      camera.pitch = Math.min(Math.max(camera.pitch + dy * 0.008, -1.55), 1.55);
    }
    requestDraw();
  });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    camera.dist = Math.min(Math.max(camera.dist * Math.exp(e.deltaY * 0.001), 0.05 * D.size), 50 * D.size);
    requestDraw();
  }, { passive: false });

  // ---------------------------------------------------------------------------------------
  // Start: the URL fragment may set the time, the view, the speed and start playing.
  // ---------------------------------------------------------------------------------------
  if (params.has("view")) setView(params.get("view"));
  if (params.has("speed")) ui.speed.value = params.get("speed");
  current = params.has("t") ? Math.min(Math.max(Number(params.get("t")) || 0, t0), t1) : t0;
  draw();
  window.rigidtreeTest = {
    setTime, getTime: () => current, play, pause, isPlaying: () => playing,
    duration: t1 - t0, start: t0, frames: F, links: L, errors,
    draws: () => draws, setView,
    shapes: D.links.reduce((n, link) => n + (link.shapes ? link.shapes.length : 0), 0),
    arrows: hasArrows,
    /** Test options: {robot, hud, follow, shapes, forces} (booleans), then one picture is drawn. */
    configure(options) {
      if ("robot" in options) showRobot = !!options.robot;
      if ("shapes" in options) ui.shapes.checked = !!options.shapes;
      if ("forces" in options) ui.forces.checked = !!options.forces;
      if ("hud" in options) showHud(!!options.hud);
      if ("follow" in options) follow = D.walk && !!options.follow;
      draw();
    },
  };
  if (params.get("play") === "1") play();
})();
