// Live plots (uPlot): error, joint angles, base x / y / heading vs round, with a marker at the
// round the 3-D view shows. Each plot shows a thinned history (MinMaxHistory: at most
// MAX_POINTS points per series whatever the run's length), updated with the states added since the
// last update only, and is not redrawn while it is off the screen. Another ended run can be drawn
// on the error and joint plots, dashed (setComparison), its rounds joined to the shown run's.
import uPlot from 'uplot';

export const MAX_BUCKETS = 500;  // a series shows at most 2 * MAX_BUCKETS points (about 2 per pixel of a plot)
const LIVE_DRAW_MS = 250;  // a live run's new states are drawn at most this often (ms); a click at once

const JOINT_COLORS = ['#4f8cff', '#f39c3d', '#34c47c', '#ef5b5b', '#a78bfa', '#22d3ee', '#facc15'];
const jointSeries = (k) => ({ label: `q${k + 1}`, stroke: JOINT_COLORS[k % JOINT_COLORS.length], width: 1.5 });
const Y_AXIS_PX = 66;  // room for "100,000" (the error's log scale)
const AXIS = { stroke: '#8d99b3', grid: { stroke: '#222b40' }, ticks: { stroke: '#2a3550' } };

/** A run's history of a few series against the round, thinned by min/max decimation: the states
 * are grouped in buckets of `per` consecutive ones (1 at first: every state, as it is), each shown by
 * its extremes in the order they came (so a spike is never lost); when there are more than
 * MAX_BUCKETS buckets, pairs are merged and `per` doubles. Adding a state costs the same whatever the
 * run's length; `data()` is at most 2 * MAX_BUCKETS points per series. */
export class MinMaxHistory {
  constructor(seriesCount) {
    this.count = seriesCount;
    this.per = 1;
    this.buckets = [];  // {x0, x1, n, lo: [[v, i]...], hi: [[v, i]...]} (one [value, index] per series)
    this.added = 0;
  }

  add(x, values) {
    let b = this.buckets[this.buckets.length - 1];
    if (!b || b.n >= this.per) {
      b = { x0: x, x1: x, n: 0, lo: values.map((v) => [v, this.added]), hi: values.map((v) => [v, this.added]) };
      this.buckets.push(b);
    }
    b.x1 = x;
    b.n += 1;
    values.forEach((v, s) => {
      if (v < b.lo[s][0]) b.lo[s] = [v, this.added];
      if (v > b.hi[s][0]) b.hi[s] = [v, this.added];
    });
    this.added += 1;
    if (this.buckets.length > MAX_BUCKETS) this._merge();
  }

  _merge() {
    const merged = [];
    for (let k = 0; k < this.buckets.length; k += 2) {
      const a = this.buckets[k], b = this.buckets[k + 1];
      if (!b) { merged.push(a); continue; }
      merged.push({ x0: a.x0, x1: b.x1, n: a.n + b.n, lo: a.lo.map((l, s) => (b.lo[s][0] < l[0] ? b.lo[s] : l)),
        hi: a.hi.map((h, s) => (b.hi[s][0] > h[0] ? b.hi[s] : h)) });
    }
    this.buckets = merged;
    this.per *= 2;
  }

  /** uPlot's data: [x, series...]; a bucket of one state is one point, a larger one two. */
  data() {
    const x = [], ys = Array.from({ length: this.count }, () => []);
    for (const b of this.buckets) {
      if (b.n === 1) {
        x.push(b.x0);
        ys.forEach((y, s) => y.push(b.lo[s][0]));
        continue;
      }
      x.push(b.x0, b.x1);
      ys.forEach((y, s) => {
        const [first, second] = b.lo[s][1] <= b.hi[s][1] ? [b.lo[s], b.hi[s]] : [b.hi[s], b.lo[s]];
        y.push(first[0], second[0]);
      });
    }
    return [x, ...ys];
  }
}

function markerPlugin(plots) {
  return {
    hooks: {
      draw: (u) => {
        if (plots.marker == null) return;
        const x = u.valToPos(plots.marker, 'x', true);
        const ctx = u.ctx;
        ctx.save();
        ctx.strokeStyle = '#e6ebf5aa';
        ctx.setLineDash([4, 4]);
        ctx.beginPath();
        ctx.moveTo(x, u.bbox.top);
        ctx.lineTo(x, u.bbox.top + u.bbox.height);
        ctx.stroke();
        ctx.restore();
      },
    },
  };
}

/** Zoom: drag across a plot to zoom on those iterations (uPlot's own selection), double-click to
 * see the whole run again; a zoomed plot keeps its range while new states arrive. */
function zoomPlugin(plots) {
  return {
    hooks: {
      setSelect: (u) => { if (u.select.width > 0) plots.zoomed.add(u); },
      ready: (u) => u.over.addEventListener('dblclick', () => plots.zoomed.delete(u)),
    },
  };
}

/** A click (not the end of a zoom's drag) picks the round under the cursor. */
function pickPlugin(onPick) {
  return {
    hooks: {
      ready: (u) => {
        let downX = 0;
        u.over.addEventListener('mousedown', (e) => { downX = e.clientX; });
        u.over.addEventListener('click', (e) => {
          if (Math.abs(e.clientX - downX) <= 3 && u.cursor.idx != null) onPick(u.data[0][u.cursor.idx]);
        });
      },
    },
  };
}

export class Plots {
  /** `onPick(round)` is called when a plot is clicked. */
  constructor(elements, onPick) {
    this.marker = null;
    this.zoomed = new Set();  // charts zoomed by a drag (zoomPlugin)
    const plugins = [markerPlugin(this), pickPlugin(onPick), zoomPlugin(this)];
    const common = (el, series, extra = {}) => new uPlot({
      width: el.clientWidth || 300, height: 200, plugins,
      legend: { live: false }, cursor: { drag: { x: true, y: false }, sync: { key: 'momas' } },
      scales: { x: { time: false }, ...extra.scales },
      axes: [{ ...AXIS, label: 'round', labelSize: 18, size: 32 }, ...(extra.axes || [{ ...AXIS, size: Y_AXIS_PX }])],
      series: [{ label: 'round' }, ...series],
    }, [[], ...series.map(() => [])], el);
    this.error = common(elements.error, [{ label: 'error (mm)', stroke: '#ef5b5b', width: 2 }],
      { scales: { y: { distr: 3 } } });
    this.joints = common(elements.joints, [0, 1, 2, 3, 4, 5].map(jointSeries));
    this.base = common(elements.base, [
      { label: 'x (mm)', stroke: '#4f8cff', width: 1.5 }, { label: 'y (mm)', stroke: '#f39c3d', width: 1.5 },
      { label: 'heading', stroke: '#34c47c', width: 1.5, scale: 'h' }],
      { scales: { h: {} }, axes: [{ ...AXIS, size: Y_AXIS_PX }, { ...AXIS, scale: 'h', side: 1, size: 40, grid: { show: false } }] });
    this.charts = [this.error, this.joints, this.base];
    this.comparison = null;  // {rows, tag, data: Map(chart -> uPlot data), series: Map(chart -> count)}: another run
    this.taskId = null;  // the task whose rows are shown (a comparison stays with it)
    this.elements = elements;
    this.rows = null;
    this.shown = 0;  // how many of this.rows the histories have
    this.onScreen = new Map(this.charts.map((c) => [c, true]));
    this.stale = new Set();  // charts whose data changed since they were last drawn
    this.unmarked = new Set();  // charts whose marker moved since they were last drawn
    this.flushAsked = false;
    this.drawnAt = -Infinity;
    this.liveTimer = null;
    const observer = new ResizeObserver(() => this.resize());
    Object.values(elements).forEach((el) => observer.observe(el));
    const visibility = new IntersectionObserver((entries) => {
      for (const e of entries) {
        const chart = this.charts[Object.values(elements).indexOf(e.target)];
        this.onScreen.set(chart, e.isIntersecting);
        if (e.isIntersecting) this._flushSoon();
      }
    });
    Object.values(elements).forEach((el) => visibility.observe(el));
  }

  resize() {  // each plot as wide as its card (they differ when the layout puts them in rows of 2)
    [this.error, this.joints, this.base].forEach((c, k) => {
      const w = Object.values(this.elements)[k].clientWidth;
      if (w) c.setSize({ width: w, height: 200 });
    });
  }

  /** Show the column arrays `rows` (from the server) of task `taskId`, or nothing. The same rows grown
   * since the last call: only the new states are added to the histories (drawn at most every
   * LIVE_DRAW_MS). */
  setRows(rows, taskId = null) {
    const n = rows ? rows.round.length : 0;
    const joints = n ? rows.joints_deg[0].length : null;  // the task's robot's, known from its first state
    // Another task, its states fetched again, or its first state (its joint count): start over.
    if (rows !== this.rows || n < this.shown || (joints !== null && joints !== this.history.get(this.joints).count)) {
      // A comparison stays with the task shown (its states fetched again once it ended), not another.
      const kept = this.comparison && taskId === this.taskId ? [this.comparison.rows, this.comparison.tag] : null;
      this.setComparison(null);
      this.rows = rows;
      this.taskId = taskId;
      this.shown = 0;
      const count = joints ?? this.joints.series.length - 1;
      // One series per joint of the task's robot (uPlot redraws on the setData that follows).
      while (this.joints.series.length - 1 > count) this.joints.delSeries(this.joints.series.length - 1);
      while (this.joints.series.length - 1 < count) this.joints.addSeries(jointSeries(this.joints.series.length - 1));
      this.history = new Map([[this.error, new MinMaxHistory(1)], [this.joints, new MinMaxHistory(count)],
        [this.base, new MinMaxHistory(3)]]);
      this.charts.forEach((c) => this.stale.add(c));
      this.zoomed.clear();  // another task: its whole run
      if (kept) this.setComparison(...kept);
      this._flushSoon();
    }
    if (n === this.shown) return;
    for (let i = this.shown; i < n; i++) {
      const x = rows.round[i];
      this.history.get(this.error).add(x, [Math.max(rows.error_mm[i], 1e-4)]);
      this.history.get(this.joints).add(x, rows.joints_deg[i]);
      this.history.get(this.base).add(x, rows.base[i]);
    }
    if (n > this.shown) this.charts.forEach((c) => this.stale.add(c));
    this.shown = n;
    this._flushSoon(true);
  }

  /** Draw what changed (new data, the marker), once for however many changes the current task made. */
  _flushSoon(live = false) {
    const wait_ms = this.drawnAt + LIVE_DRAW_MS - performance.now();
    if (live && wait_ms > 0) {
      if (!this.liveTimer) this.liveTimer = setTimeout(() => { this.liveTimer = null; this._flushSoon(); }, wait_ms);
      return;
    }
    if (this.flushAsked) return;
    this.flushAsked = true;
    queueMicrotask(() => {
      this.flushAsked = false;
      this.drawnAt = performance.now();
      for (const chart of this.charts) {
        if (!this.onScreen.get(chart)) continue;
        // New data (the marker too, its draw hook); a zoomed plot keeps its range.
        if (this.stale.has(chart)) chart.setData(this._data(chart), !this.zoomed.has(chart));
        else if (this.unmarked.has(chart)) chart.redraw(false, false);
        this.stale.delete(chart);
        this.unmarked.delete(chart);
      }
    });
  }

  /** The data a chart draws: its history, joined with the compared run's on the rounds of both
   * (uPlot.join: a round of one run only leaves the other's line unbroken). */
  _data(chart) {
    const own = this.history.get(chart).data(), other = this.comparison && this.comparison.data.get(chart);
    return other ? uPlot.join([own, other]) : own;
  }

  /** Draw another run (`rows`: its states, as /api/tasks/ID/trajectory sends them) on the error and
   * joint plots, dashed, named by `tag` ("#3"); null: none. Its history is thinned as the shown run's. */
  setComparison(rows, tag = '') {
    if (this.comparison) {
      for (const [chart, count] of this.comparison.series) for (let k = 0; k < count; k++) chart.delSeries(chart.series.length - 1);
      this.comparison = null;
    }
    if (rows && rows.round.length) {
      const error = new MinMaxHistory(1), joints = new MinMaxHistory(rows.joints_deg[0].length);
      rows.round.forEach((x, i) => { error.add(x, [Math.max(rows.error_mm[i], 1e-4)]); joints.add(x, rows.joints_deg[i]); });
      const dashed = (series) => ({ ...series, label: `${series.label} ${tag}`, dash: [6, 4], width: 1.5 });
      this.error.addSeries(dashed({ label: 'error (mm)', stroke: '#f0b429' }), this.error.series.length);
      for (let k = 0; k < joints.count; k++) this.joints.addSeries(dashed(jointSeries(k)), this.joints.series.length);
      this.comparison = { rows, tag, data: new Map([[this.error, error.data()], [this.joints, joints.data()]]),
        series: new Map([[this.error, 1], [this.joints, joints.count]]) };
    }
    this.stale.add(this.error);
    this.stale.add(this.joints);
    this._flushSoon();
  }

  /** Name the heading series with its unit (`unit`: "°" or the thesis's "rad (thesis units)"). */
  setHeadingUnit(unit) {
    const label = `heading θ (${unit})`;
    if (this.base.series[3].label === label) return;
    this.base.series[3].label = label;
    const legend = [...this.base.root.querySelectorAll('.u-legend .u-label')].find((l) => l.textContent.startsWith('heading'));
    if (legend) legend.textContent = label;
  }

  /** The marker at `round`; `live`: a live run's newest state (drawn with its data). */
  setMarker(round, live = false) {
    if (this.marker === round) return;
    this.marker = round;
    this.charts.forEach((c) => this.unmarked.add(c));
    this._flushSoon(live);
  }
}
