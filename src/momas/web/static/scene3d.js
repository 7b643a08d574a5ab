// The 3-D view: the robot drawn from the model's frames (links between joint frames, a base box with
// two wheels, the gripper, its footprint on the floor), the target (it follows a moving target
// round by round, its whole path dashed), the effector's path, the obstacles on the floor (circles
// as cylinders, polygons extruded). World frame R_A, z up; the server sends mm, the scene is in
// metres. Renders on demand (orbit, new state), at most once per animation frame, never while the view
// is off the screen (scrolled away, another tab); the canvas is never read back. A target outside the view (out
// of reach, or orbited away) is pointed at by a marker on the view's edge (the container's .off-view).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const MM = 0.001;
const Z = new THREE.Vector3(0, 0, 1);
const Y = new THREE.Vector3(0, 1, 0);
const EDGE_MARGIN_PX = 6;  // the off-view marker's distance from the view's edge
const OBSTACLE_HEIGHT_M = 0.6;  // obstacles are 2-D (floor plan): drawn as 0.6 m tall blocks
export const OBSTACLE_COLOR = 0xb07cf7;
// A live run's new states are drawn so that drawing takes at most LIVE_BUSY_SHARE of the main thread:
// without a GPU each WebGL frame is read back for the compositor (tens to hundreds of ms of the main
// thread), with one a frame costs little and the view follows at up to the screen's rate. A click, an
// orbit or the slider draws at the next animation frame.
const LIVE_BUSY_SHARE = 0.2;
const LIVE_GAP_MS = [16, 1000];  // the least and the most time between two live draws
const MAX_PATH_POINTS = 2048;  // the effector's and the base's paths: at most this many points each

/** The obstacles of a task (scenario-file form, mm) as meshes: circles as cylinders, polygons extruded;
 * 3-D boxes, cylinders, spheres and capsules as they are. */
function obstacleMeshes(obstacles) {
  const group = new THREE.Group();
  const material = new THREE.MeshStandardMaterial({ color: OBSTACLE_COLOR, roughness: 0.7, transparent: true, opacity: 0.9 });
  const edges = new THREE.LineBasicMaterial({ color: 0xe2d1ff });
  for (const item of obstacles) {
    let geometry;
    if (item.circle) {
      const r = item.circle.radius_mm * MM;
      geometry = new THREE.CylinderGeometry(r, r, OBSTACLE_HEIGHT_M, 48);
      geometry.rotateX(Math.PI / 2);  // the cylinder's axis (y) becomes z
      geometry.translate(item.circle.centre_mm[0] * MM, item.circle.centre_mm[1] * MM, OBSTACLE_HEIGHT_M / 2);
    } else if (item.box) {  // 3-D obstacles: as given (centre, sizes, yaw about z)
      geometry = new THREE.BoxGeometry(...item.box.size_mm.map((v) => v * MM));
      geometry.rotateZ(((item.box.yaw_deg || 0) * Math.PI) / 180);
      geometry.translate(...item.box.centre_mm.map((v) => v * MM));
    } else if (item.cylinder) {
      const r = item.cylinder.radius_mm * MM;
      geometry = new THREE.CylinderGeometry(r, r, item.cylinder.height_mm * MM, 48);
      geometry.rotateX(Math.PI / 2);
      geometry.translate(...item.cylinder.centre_mm.map((v) => v * MM));
    } else if (item.sphere) {
      geometry = new THREE.SphereGeometry(item.sphere.radius_mm * MM, 32, 16);
      geometry.translate(...item.sphere.centre_mm.map((v) => v * MM));
    } else if (item.capsule) {  // along its axis from a_mm to b_mm (three.js's capsule lies along y)
      const a = new THREE.Vector3(...item.capsule.a_mm).multiplyScalar(MM);
      const axis = new THREE.Vector3(...item.capsule.b_mm).multiplyScalar(MM).sub(a);
      geometry = new THREE.CapsuleGeometry(item.capsule.radius_mm * MM, axis.length(), 8, 32);
      const turn = new THREE.Quaternion().setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.clone().normalize());
      geometry.applyQuaternion(turn);
      geometry.translate(...a.addScaledVector(axis, 0.5).toArray());
    } else {
      const shape = new THREE.Shape(item.polygon.points_mm.map(([x, y]) => new THREE.Vector2(x * MM, y * MM)));
      geometry = new THREE.ExtrudeGeometry(shape, { depth: OBSTACLE_HEIGHT_M, bevelEnabled: false });  // along +z
    }
    group.add(new THREE.Mesh(geometry, material));
    group.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry, 30), edges));
  }
  return group;
}

/** The floor (z = 0) as a grid of short segments, metre lines brighter. Short segments because some
 * software renderers drop a whole line that crosses the camera plane. */
function floorGrid(halfSize_m, cell_m) {
  const positions = [], colors = [];
  const minor = new THREE.Color(0x1f283b), major = new THREE.Color(0x34405c);
  const n = Math.round(halfSize_m / cell_m);
  for (let i = -n; i <= n; i++) {
    const c = i % 2 === 0 ? major : minor, u = i * cell_m;
    for (let j = -n; j < n; j++) {
      const a = j * cell_m, b = a + cell_m;
      positions.push(u, a, 0, u, b, 0, a, u, 0, b, u, 0);
      for (let k = 0; k < 4; k++) colors.push(c.r, c.g, c.b);
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  geometry.setAttribute('color', new THREE.Float32BufferAttribute(colors, 3));
  return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ vertexColors: true }));
}

export class RobotView {
  constructor(container, robot) {
    this.container = container;
    this.robot = robot;
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setClearColor(0x0b0f18);
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.fog = new THREE.Fog(0x0b0f18, 12, 30);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01, 200);
    this.camera.up.copy(Z);
    this.camera.position.set(2.5, -3.5, 2.2);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    // The keyboard too: the canvas is a tab stop; its arrow keys pan (with Shift, orbit) the view,
    // + and - zoom (as the wheel does).
    const canvas = this.renderer.domElement;
    canvas.tabIndex = 0;
    canvas.setAttribute('role', 'img');
    canvas.setAttribute('aria-label', '3-D view of the robot, its target and paths: arrow keys pan, Shift+arrows orbit, '
      + '+ and - zoom');
    this.controls.listenToKeyEvents(canvas);
    canvas.addEventListener('keydown', (e) => {
      const scale = { '+': 0.9, '=': 0.9, '-': 1 / 0.9 }[e.key];
      if (scale) { e.preventDefault(); this.controls.dollyIn(scale); }
    });
    this.controls.addEventListener('change', () => this.render());
    this.offView = container.querySelector('.off-view');
    this.frameTarget = true;  // false: frame() leaves the target out (an unreachable one), the marker points at it

    this.scene.add(new THREE.HemisphereLight(0xdde6ff, 0x1a2030, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(3, -4, 6);
    this.scene.add(sun);
    this.scene.add(floorGrid(15, 0.5));
    this.scene.add(new THREE.AxesHelper(0.5));

    this._buildRobot();
    this._buildTarget();
    this.obstacles = new THREE.Group();
    this.scene.add(this.obstacles);
    this.targetPath = new THREE.Line(new THREE.BufferGeometry(),
      new THREE.LineDashedMaterial({ color: 0xf87171, dashSize: 0.04, gapSize: 0.03 }));
    this.targetPath.frustumCulled = false;
    this.scene.add(this.targetPath);
    this.effectorPath = this._line(0x4f8cff);
    this.basePath = this._line(0x8d99b3);
    this.onScreen = true;  // the IntersectionObserver's last word: an off-screen view is not drawn
    this.renderAsked = false;
    this.drawnAt = -Infinity;  // performance.now() of the last draw
    this.drawCost_ms = 0;  // what the last draw cost the main thread (its frame's time beyond one frame)
    this.liveTimer = null;
    this.stale = false;  // something changed while off the screen: draw when it comes back
    new IntersectionObserver((entries) => {
      this.onScreen = entries[entries.length - 1].isIntersecting;
      if (this.onScreen && this.stale) this.render();
    }).observe(container);
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
  }

  _line(color) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3), 3));
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color }));
    line.frustumCulled = false;
    this.scene.add(line);
    return line;
  }

  /** Draw `robot` (a /api/robot geometry) instead of the current one, if it is another robot. */
  setRobot(robot) {
    if (robot.name === this.robot.name) return;
    for (const part of [this.base, this.gripper, ...this.links, ...this.joints]) this.scene.remove(part);
    this.robot = robot;
    this._buildRobot();
  }

  _buildRobot() {
    const base = this.robot.base;
    const [length, width] = base.footprint_mm.map((v) => v * MM);
    const wheel = base.wheel_radius_mm * MM, track = base.track_mm * MM;
    const mountZ = this.robot.mount_mm[2] * MM;
    const bodyHeight = mountZ - wheel * 0.6;
    this.base = new THREE.Group();
    const body = new THREE.Mesh(new THREE.BoxGeometry(length, width, bodyHeight),
      new THREE.MeshStandardMaterial({ color: 0xd9dde6, roughness: 0.55, metalness: 0.1 }));
    body.position.z = wheel * 0.6 + bodyHeight / 2;
    this.base.add(body);
    const stripe = new THREE.Mesh(new THREE.BoxGeometry(length * 1.002, width * 1.002, 0.05),
      new THREE.MeshStandardMaterial({ color: 0x4f8cff }));
    stripe.position.z = mountZ - 0.06;
    this.base.add(stripe);
    const front = new THREE.Mesh(new THREE.BoxGeometry(0.04, width * 0.5, 0.08),
      new THREE.MeshStandardMaterial({ color: 0x222831 }));
    front.position.set(length / 2, 0, wheel * 0.6 + bodyHeight * 0.45);  // the laser scanner at the front
    this.base.add(front);
    const tyre = new THREE.MeshStandardMaterial({ color: 0x1b1f27, roughness: 0.9 });
    for (const side of [1, -1]) {
      const w = new THREE.Mesh(new THREE.CylinderGeometry(wheel, wheel, 0.06, 32), tyre);
      w.position.set(0, side * (track / 2 + 0.04), wheel);  // the cylinder's axis (y) is the wheel axle
      this.base.add(w);
    }
    const footprint = new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(
      [[1, 1], [-1, 1], [-1, -1], [1, -1]].map(([a, b]) => new THREE.Vector3(a * length / 2, b * width / 2, 0.004))),
    new THREE.LineBasicMaterial({ color: 0x22d3ee }));  // the footprint the obstacle checks use
    this.base.add(footprint);
    for (const x of [length * 0.38, -length * 0.38]) {
      const caster = new THREE.Mesh(new THREE.SphereGeometry(wheel * 0.35, 16, 12), tyre);
      caster.position.set(x, 0, wheel * 0.35);
      this.base.add(caster);
    }
    this.scene.add(this.base);

    const linkMaterial = new THREE.MeshStandardMaterial({ color: 0xf39c3d, roughness: 0.4, metalness: 0.2 });
    const jointMaterial = new THREE.MeshStandardMaterial({ color: 0x2b3445, roughness: 0.5 });
    this.failedMaterial = new THREE.MeshStandardMaterial({ color: 0xef5b5b, emissive: 0x5a1010 });
    this.jointMaterial = jointMaterial;
    const frames = this.robot.frames;
    this.links = [];
    for (let k = 0; k < frames.length; k++) {
      const link = new THREE.Mesh(new THREE.CylinderGeometry(0.045, 0.045, 1, 20), linkMaterial);
      this.scene.add(link);
      this.links.push(link);
    }
    this.joints = [];  // one sphere per actuated joint, at its frame's origin
    frames.forEach((frame, k) => {
      if (frame.joint === null) return;
      const sphere = new THREE.Mesh(new THREE.SphereGeometry(0.065, 24, 16), jointMaterial);
      sphere.userData = { frameIndex: k + 1, joint: frame.joint };
      this.scene.add(sphere);
      this.joints.push(sphere);
    });
    const gripMaterial = new THREE.MeshStandardMaterial({ color: 0x9aa5b8, metalness: 0.6, roughness: 0.3 });
    this.gripper = new THREE.Group();
    const palm = new THREE.Mesh(new THREE.BoxGeometry(0.12, 0.04, 0.03), gripMaterial);
    this.gripper.add(palm);
    for (const side of [1, -1]) {
      const finger = new THREE.Mesh(new THREE.BoxGeometry(0.018, 0.03, 0.09), gripMaterial);
      finger.position.set(side * 0.05, 0, 0.05);
      this.gripper.add(finger);
    }
    this.scene.add(this.gripper);
  }

  _buildTarget() {
    this.target = new THREE.Group();
    const ball = new THREE.Mesh(new THREE.SphereGeometry(0.05, 24, 16),
      new THREE.MeshStandardMaterial({ color: 0xef4444, emissive: 0x661111 }));
    this.target.add(ball);
    const ring = new THREE.Mesh(new THREE.TorusGeometry(0.1, 0.008, 8, 48),
      new THREE.MeshBasicMaterial({ color: 0xef4444 }));
    this.target.add(ring);
    this.targetPole = new THREE.Line(new THREE.BufferGeometry(),
      new THREE.LineDashedMaterial({ color: 0xef4444, dashSize: 0.05, gapSize: 0.04 }));
    this.scene.add(this.target, this.targetPole);
  }

  /** What the task puts in the world (a /api/tasks/{id}/world payload, or null): obstacles, the target's path. */
  setWorld(world) {
    this.scene.remove(this.obstacles);
    this.obstacles.traverse((o) => o.geometry && o.geometry.dispose());
    this.obstacles = obstacleMeshes(world ? world.obstacles : []);
    this.scene.add(this.obstacles);
    const path = (world && world.target_path_mm) || [];
    this.targetPath.geometry.dispose();  // a new geometry: setFromPoints cannot grow an existing one
    this.targetPath.geometry = new THREE.BufferGeometry().setFromPoints(path.map((p) => new THREE.Vector3(p[0] * MM, p[1] * MM, p[2] * MM)));
    this.targetPath.computeLineDistances();
    this.targetPath.visible = path.length > 1;
    this.render();
  }

  /** Put the target marker (and its pole to the floor) at `targetMm`. */
  _placeTarget(targetMm) {
    const t = new THREE.Vector3(...targetMm).multiplyScalar(MM);
    this.target.position.copy(t);
    this.targetPole.geometry.setFromPoints([t, new THREE.Vector3(t.x, t.y, 0)]);
    this.targetPole.computeLineDistances();
  }

  /** The target marker's position (world frame, mm): read by the tests. */
  targetMm() {
    return this.target.position.toArray().map((v) => v / MM);
  }

  /** Where the world point `pointMm` appears on the canvas (CSS pixels from its top left): for the tests. */
  screenPoint(pointMm) {
    const v = new THREE.Vector3(...pointMm).multiplyScalar(MM).project(this.camera);
    const canvas = this.renderer.domElement;
    return [(v.x + 1) / 2 * canvas.clientWidth, (1 - v.y) / 2 * canvas.clientHeight];
  }

  /** A new task: its target (mm) and its states (column arrays from the server). */
  setTask(targetMm, rows, failed) {
    this._placeTarget(targetMm);
    this.rows = rows;
    this.failed = failed || [];
    this._setPaths();
    this.frame();
  }

  setRows(rows, failed) {
    this.rows = rows;
    this.failed = failed || this.failed;
    this._setPaths();
  }

  /** The effector's and the base's paths, one point every `pathStride` states (1 at first; when
   * MAX_PATH_POINTS are used, every other point is dropped and the stride doubles): only the states
   * added since the last call are written, so that a long run costs what a short one does. */
  _setPaths() {
    const rows = this.rows, n = rows.round.length;
    const eff = this.effectorPath.geometry.attributes.position, base = this.basePath.geometry.attributes.position;
    if (rows !== this.pathRows || n < this.pathNext) {
      Object.assign(this, { pathRows: rows, pathCount: 0, pathStride: 1, pathNext: 0 });
      if (eff.count < MAX_PATH_POINTS) {
        for (const line of [this.effectorPath, this.basePath]) {
          line.geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(MAX_PATH_POINTS * 3), 3));
        }
        return this._setPaths();
      }
    }
    const added = this.pathNext < n;
    while (this.pathNext < n) {
      if (this.pathCount === MAX_PATH_POINTS) {  // keep points 0, 2, 4...: one every 2 * stride states
        for (const attribute of [eff, base]) {
          for (let k = 0; 2 * k < this.pathCount; k++) attribute.setXYZ(k, attribute.getX(2 * k), attribute.getY(2 * k), attribute.getZ(2 * k));
        }
        this.pathCount = Math.ceil(this.pathCount / 2);
        this.pathStride *= 2;
        this.pathNext = this.pathCount * this.pathStride;
        continue;
      }
      const i = this.pathNext, e = rows.effector_mm[i], b = rows.base[i];
      eff.setXYZ(this.pathCount, e[0] * MM, e[1] * MM, e[2] * MM);
      base.setXYZ(this.pathCount, b[0] * MM, b[1] * MM, 0.002);
      this.pathCount += 1;
      this.pathNext += this.pathStride;
    }
    if (added) { eff.needsUpdate = true; base.needsUpdate = true; }
    this._drawPathsTo(n - 1);
  }

  /** The paths drawn from the start to state `i` (the last point kept at or before it). */
  _drawPathsTo(i) {
    const points = Math.min(this.pathCount, Math.floor(i / this.pathStride) + 1);
    for (const line of [this.effectorPath, this.basePath]) line.geometry.setDrawRange(0, points);
  }

  /** Put the robot in state `i` of the rows; the paths are drawn up to it. `live`: a live run's new
   * state (drawn at most every LIVE_FRAME_MS), not a user's choice. */
  show(i, live = false) {
    const rows = this.rows;
    const drawn = Boolean(rows && rows.round.length);  // nothing to draw before the first state
    for (const part of [this.base, this.gripper, ...this.links, ...this.joints]) part.visible = drawn;
    if (!drawn) return this.render();
    i = Math.max(0, Math.min(i, rows.round.length - 1));
    if (rows.target_mm && rows.target_mm[i]) this._placeTarget(rows.target_mm[i]);  // a moving target moves
    const pts = rows.points_mm[i].map((p) => new THREE.Vector3(p[0] * MM, p[1] * MM, p[2] * MM));
    this.base.position.set(rows.base[i][0] * MM, rows.base[i][1] * MM, 0);
    this.base.rotation.set(0, 0, rows.theta_rad[i]);
    this.links.forEach((link, k) => {
      const a = pts[k], b = pts[k + 1];
      const d = b.clone().sub(a), len = d.length();
      link.visible = len > 0.001;
      if (!link.visible) return;
      link.position.copy(a).addScaledVector(d, 0.5);
      link.quaternion.setFromUnitVectors(Y, d.normalize());
      link.scale.set(1, len, 1);
    });
    this.joints.forEach((sphere) => {
      sphere.position.copy(pts[sphere.userData.frameIndex]);
      sphere.material = this.failed.includes(`joint${sphere.userData.joint}`) ? this.failedMaterial : this.jointMaterial;
    });
    const g = rows.gripper[i];
    const approach = new THREE.Vector3(g[0], g[1], g[2]), xAxis = new THREE.Vector3(g[3], g[4], g[5]);
    const yAxis = approach.clone().cross(xAxis);
    this.gripper.matrix.makeBasis(xAxis, yAxis, approach).setPosition(pts[pts.length - 1]);
    this.gripper.matrix.decompose(this.gripper.position, this.gripper.quaternion, this.gripper.scale);
    this._drawPathsTo(i);
    this.render(live);
  }

  /** Aim the camera at the whole task: the robot's start, its current pose and the target, all of
   * it inside the canvas whatever its aspect ratio (the narrower of the two fields of view decides). */
  frame() {
    const box = new THREE.Box3().setFromObject(this.obstacles);
    if (this.frameTarget) box.union(new THREE.Box3().setFromObject(this.target));
    if (this.targetPath.visible) box.union(new THREE.Box3().setFromObject(this.targetPath));
    if (this.rows && this.rows.round.length) {
      for (const i of [0, this.rows.round.length - 1]) {
        for (const p of this.rows.points_mm[i]) box.expandByPoint(new THREE.Vector3(p[0] * MM, p[1] * MM, p[2] * MM));
        const b = this.rows.base[i];
        box.expandByPoint(new THREE.Vector3(b[0] * MM, b[1] * MM, 0));
      }
    } else {
      box.expandByPoint(new THREE.Vector3(0, 0, 0));
    }
    const center = box.getCenter(new THREE.Vector3());
    const radius_m = Math.max(box.getSize(new THREE.Vector3()).length(), 2.5) / 2;  // the box's bounding sphere
    const verticalHalf_rad = THREE.MathUtils.degToRad(this.camera.fov) / 2;
    const horizontalHalf_rad = Math.atan(Math.tan(verticalHalf_rad) * this.camera.aspect);
    const distance_m = (1.05 * radius_m) / Math.sin(Math.min(verticalHalf_rad, horizontalHalf_rad));
    this.controls.target.copy(center);
    this.camera.position.copy(center).add(new THREE.Vector3(0.55, -0.95, 0.6).normalize().multiplyScalar(distance_m));
    this.controls.update();
    this.render();
  }

  resize() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    if (!w || !h) return;
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  /** Draw at the next animation frame (however many changes come before it), if the view is on the
   * screen; `live`: late enough after the last draw for LIVE_BUSY_SHARE. */
  render(live = false) {
    this._pointAtTarget();
    const gap_ms = Math.min(Math.max(this.drawCost_ms / LIVE_BUSY_SHARE, LIVE_GAP_MS[0]), LIVE_GAP_MS[1]);
    const wait_ms = this.drawnAt + gap_ms - performance.now();
    if (live && wait_ms > 0) {
      if (!this.liveTimer) this.liveTimer = setTimeout(() => { this.liveTimer = null; this.render(); }, wait_ms);
      return;
    }
    if (this.renderAsked) return;
    this.renderAsked = true;
    requestAnimationFrame((now) => {
      this.renderAsked = false;
      this.stale = !this.onScreen;
      if (!this.onScreen) return;
      this.drawnAt = now;
      this.renderer.render(this.scene, this.camera);
      requestAnimationFrame((next) => { this.drawCost_ms = Math.max(0, next - now - 1000 / 60); });
    });
  }

  /** Show the edge marker when the target is outside the canvas (or behind the camera), else hide it. */
  _pointAtTarget() {
    if (!this.offView) return;
    const w = this.container.clientWidth, h = this.container.clientHeight;
    const p = this.target.position.clone();
    const behind = p.clone().applyMatrix4(this.camera.matrixWorldInverse).z > 0;
    const v = p.project(this.camera);
    let dx = behind ? -v.x : v.x, dy = behind ? -v.y : v.y;
    const inside = !behind && Math.abs(dx) <= 1 && Math.abs(dy) <= 1;
    this.offView.classList.toggle('hidden', inside || !w);
    if (inside || !w) return;
    const scale = Math.max(Math.abs(dx), Math.abs(dy), 1e-9);
    dx /= scale; dy /= scale;  // onto the edge of the view, in the target's direction from its centre
    const t = this.targetMm().map((c) => c.toFixed(0)).join(', ');
    this.offView.querySelector('.text').textContent = `target (${t}) mm`;
    this.offView.querySelector('.arrow').style.transform = `rotate(${Math.atan2(-dy * h, dx * w)}rad)`;
    const bw = this.offView.offsetWidth, bh = this.offView.offsetHeight;
    const clamp = (x, lo, hi) => Math.max(lo, Math.min(x, hi));
    this.offView.style.left = `${clamp((dx + 1) / 2 * w - bw / 2, EDGE_MARGIN_PX, w - bw - EDGE_MARGIN_PX)}px`;
    this.offView.style.top = `${clamp((1 - dy) / 2 * h - bh / 2, EDGE_MARGIN_PX, h - bh - EDGE_MARGIN_PX)}px`;
  }
}
