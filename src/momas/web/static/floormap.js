// The form's floor map: a top view (world frame R_A, x right, y up, mm) of the obstacles being typed,
// the base footprint at the initial pose and the target, before the task starts. With the "pillar"
// tool a click adds a circular obstacle there; with the "polygon" tool clicks add corners (drawn
// dashed) until closePolygon(). The obstacles in space (boxes, vertical cylinders, spheres, capsules: the 3-D
// ones, which the robot's every body must clear by clearance_mm) are drawn by their outline on the
// floor, lighter and dashed.
const PAD_MM = 800, MIN_HALF_MM = 2500, CLICK_RADIUS_MM = 300;
const isPoint = (p, n) => Array.isArray(p) && p.length >= n && p.slice(0, n).every(Number.isFinite);

/** The top view of an obstacle of the scenario-file form: {circle: [x, y, r]} or {points: [[x, y]...]}
 * (mm), `solid` for a 3-D one; null for one that cannot be drawn (yet: the form is being typed). */
export function floorOutline(item) {
  if (!item || typeof item !== 'object') return null;
  const round = item.circle || item.cylinder || item.sphere;
  if (round && isPoint(round.centre_mm, 2) && round.radius_mm > 0) {
    return { circle: [round.centre_mm[0], round.centre_mm[1], round.radius_mm], solid: !item.circle };
  }
  if (item.polygon && Array.isArray(item.polygon.points_mm) && item.polygon.points_mm.every((p) => isPoint(p, 2))) {
    return { points: item.polygon.points_mm, solid: false };
  }
  const box = item.box;
  if (box && isPoint(box.centre_mm, 2) && isPoint(box.size_mm, 2)) {
    const [cx, cy] = box.centre_mm, [sx, sy] = box.size_mm, yaw = ((Number(box.yaw_deg) || 0) * Math.PI) / 180;
    const points = [[1, 1], [-1, 1], [-1, -1], [1, -1]].map(([a, b]) => {
      const u = (a * sx) / 2, v = (b * sy) / 2;
      return [cx + u * Math.cos(yaw) - v * Math.sin(yaw), cy + u * Math.sin(yaw) + v * Math.cos(yaw)];
    });
    return { points, solid: true };
  }
  const capsule = item.capsule;
  if (capsule && isPoint(capsule.a_mm, 2) && isPoint(capsule.b_mm, 2) && capsule.radius_mm > 0) {  // a stadium
    const [ax, ay] = capsule.a_mm, [bx, by] = capsule.b_mm, r = capsule.radius_mm;
    const heading = Math.atan2(by - ay, bx - ax);
    const arc = (x, y, from) => Array.from({ length: 9 }, (_, k) => [x + r * Math.cos(from + (k * Math.PI) / 8),
      y + r * Math.sin(from + (k * Math.PI) / 8)]);
    return { points: [...arc(bx, by, heading - Math.PI / 2), ...arc(ax, ay, heading + Math.PI / 2)], solid: true };
  }
  return null;
}

export class FloorMap {
  /** `onAdd(obstacle)` is called with a {circle: ...} or {polygon: ...} the user drew. */
  constructor(canvas, onAdd) {
    this.canvas = canvas;
    this.onAdd = onAdd;
    this.tool = 'pillar';
    this.corners = [];  // the polygon being drawn (mm)
    this.world = { obstacles: [], base: [0, 0, 0], footprint: [1000, 700], target: [0, 0, 0] };
    canvas.addEventListener('click', (ev) => {
      const rect = canvas.getBoundingClientRect();
      const point = this.toWorld(ev.clientX - rect.left, ev.clientY - rect.top).map((v) => Math.round(v / 10) * 10);
      if (this.tool === 'polygon') {
        this.corners.push(point);
        this.draw(this.world);
      } else {
        onAdd({ circle: { centre_mm: point, radius_mm: CLICK_RADIUS_MM } });
      }
    });
  }

  /** End the polygon being drawn: added if it has at least 3 corners, dropped otherwise. */
  closePolygon() {
    const corners = this.corners;
    this.corners = [];
    if (corners.length >= 3) this.onAdd({ polygon: { points_mm: corners } });
    else this.draw(this.world);
  }

  /** Draw `world`: {obstacles (floorOutline's), base [x_mm, y_mm, theta_rad], footprint [length, width] mm, target [x, y, z] mm}. */
  draw(world) {
    this.world = world;
    const c = this.canvas, ctx = c.getContext('2d');
    const w = c.clientWidth, h = c.clientHeight, ratio = window.devicePixelRatio || 1;
    if (!w || !h) return;  // hidden (the form's section is closed)
    c.width = w * ratio; c.height = h * ratio;
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    this._fit(w, h);
    ctx.fillStyle = '#0b0f18';
    ctx.fillRect(0, 0, w, h);
    ctx.strokeStyle = '#1f283b';
    ctx.lineWidth = 1;
    const [x0, y1] = this.toWorld(0, 0), [x1, y0] = this.toWorld(w, h);
    for (let g = Math.ceil(x0 / 1000) * 1000; g <= x1; g += 1000) this._segment(ctx, [g, y0], [g, y1]);
    for (let g = Math.ceil(y0 / 1000) * 1000; g <= y1; g += 1000) this._segment(ctx, [x0, g], [x1, g]);
    for (const item of world.obstacles) {
      ctx.beginPath();
      if (item.circle) {
        const [cx, cy] = this.toScreen(item.circle[0], item.circle[1]);
        ctx.arc(cx, cy, item.circle[2] * this.scale, 0, 2 * Math.PI);
      } else {
        item.points.forEach((p, k) => { const [sx, sy] = this.toScreen(p[0], p[1]); k ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy); });
        ctx.closePath();
      }
      ctx.fillStyle = item.solid ? '#b07cf755' : '#b07cf7cc';
      ctx.fill();
      if (item.solid) {  // in space: its outline on the floor
        ctx.strokeStyle = '#e2d1ff';
        ctx.lineWidth = 1.5;
        ctx.setLineDash([5, 3]);
        ctx.stroke();
        ctx.setLineDash([]);
      }
    }
    const [bx, by, th] = world.base, [len, wid] = world.footprint;
    ctx.strokeStyle = '#22d3ee';
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    [[1, 1], [-1, 1], [-1, -1], [1, -1]].forEach(([a, b], k) => {
      const u = a * len / 2, v = b * wid / 2;
      const [sx, sy] = this.toScreen(bx + u * Math.cos(th) - v * Math.sin(th), by + u * Math.sin(th) + v * Math.cos(th));
      k ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy);
    });
    ctx.closePath();
    ctx.stroke();
    this._segment(ctx, [bx, by], [bx + len / 2 * Math.cos(th), by + len / 2 * Math.sin(th)]);  // heading
    if (this.corners.length) {
      ctx.strokeStyle = '#e2d1ff';
      ctx.setLineDash([4, 3]);
      ctx.beginPath();
      this.corners.forEach((p, k) => { const [sx, sy] = this.toScreen(...p); k ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy); });
      ctx.stroke();
      ctx.setLineDash([]);
    }
    const [tx, ty] = this.toScreen(world.target[0], world.target[1]);
    ctx.fillStyle = '#ef4444';
    ctx.beginPath();
    ctx.arc(tx, ty, 4, 0, 2 * Math.PI);
    ctx.fill();
  }

  _fit(w, h) {
    const xs = [this.world.base[0], this.world.target[0]], ys = [this.world.base[1], this.world.target[1]];
    for (const item of this.world.obstacles) {
      const [x, y, r] = item.circle || [];
      const pts = item.circle ? [[x - r, y - r], [x + r, y + r]] : item.points;
      for (const [x, y] of pts) { xs.push(x); ys.push(y); }
    }
    const cx = (Math.min(...xs) + Math.max(...xs)) / 2, cy = (Math.min(...ys) + Math.max(...ys)) / 2;
    const half = Math.max(MIN_HALF_MM, (Math.max(...xs) - Math.min(...xs)) / 2 + PAD_MM,
      ((Math.max(...ys) - Math.min(...ys)) / 2 + PAD_MM) * w / h);
    this.scale = w / (2 * half);  // px per mm
    this.origin = [w / 2 - cx * this.scale, h / 2 + cy * this.scale];
  }

  toScreen(x, y) { return [this.origin[0] + x * this.scale, this.origin[1] - y * this.scale]; }

  toWorld(sx, sy) { return [(sx - this.origin[0]) / this.scale, (this.origin[1] - sy) / this.scale]; }

  _segment(ctx, a, b) {
    const [ax, ay] = this.toScreen(...a), [bx, by] = this.toScreen(...b);
    ctx.beginPath();
    ctx.moveTo(ax, ay);
    ctx.lineTo(bx, by);
    ctx.stroke();
  }
}
