// Live plots (uPlot): error, joint angles, base x / y / heading vs iteration, with a marker at the
// iteration the 3-D view shows.
import uPlot from 'uplot';

const JOINT_COLORS = ['#4f8cff', '#f39c3d', '#34c47c', '#ef5b5b', '#a78bfa', '#22d3ee', '#facc15'];
const jointSeries = (k) => ({ label: `q${k + 1}`, stroke: JOINT_COLORS[k % JOINT_COLORS.length], width: 1.5 });
const Y_AXIS_PX = 66;  // room for "100,000" (the error's log scale)
const AXIS = { stroke: '#8d99b3', grid: { stroke: '#222b40' }, ticks: { stroke: '#2a3550' } };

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

function pickPlugin(onPick) {
  return {
    hooks: {
      ready: (u) => u.over.addEventListener('click', () => {
        if (u.cursor.idx != null) onPick(u.data[0][u.cursor.idx]);
      }),
    },
  };
}

export class Plots {
  /** `onPick(iteration)` is called when a plot is clicked. */
  constructor(elements, onPick) {
    this.marker = null;
    const plugins = [markerPlugin(this), pickPlugin(onPick)];
    const common = (el, series, extra = {}) => new uPlot({
      width: el.clientWidth || 300, height: 200, plugins,
      legend: { live: false }, cursor: { drag: { x: false, y: false }, sync: { key: 'momas' } },
      scales: { x: { time: false }, ...extra.scales },
      axes: [{ ...AXIS, label: 'iteration', labelSize: 18, size: 32 }, ...(extra.axes || [{ ...AXIS, size: Y_AXIS_PX }])],
      series: [{ label: 'iteration' }, ...series],
    }, [[], ...series.map(() => [])], el);
    this.error = common(elements.error, [{ label: 'error (mm)', stroke: '#ef5b5b', width: 2 }],
      { scales: { y: { distr: 3 } } });
    this.joints = common(elements.joints, [0, 1, 2, 3, 4, 5].map(jointSeries));
    this.base = common(elements.base, [
      { label: 'x (mm)', stroke: '#4f8cff', width: 1.5 }, { label: 'y (mm)', stroke: '#f39c3d', width: 1.5 },
      { label: 'heading', stroke: '#34c47c', width: 1.5, scale: 'h' }],
      { scales: { h: {} }, axes: [{ ...AXIS, size: Y_AXIS_PX }, { ...AXIS, scale: 'h', side: 1, size: 40, grid: { show: false } }] });
    this.charts = [this.error, this.joints, this.base];
    this.elements = elements;
    const observer = new ResizeObserver(() => this.resize());
    Object.values(elements).forEach((el) => observer.observe(el));
  }

  resize() {  // each plot as wide as its card (they differ when the layout puts them in rows of 2)
    [this.error, this.joints, this.base].forEach((c, k) => {
      const w = Object.values(this.elements)[k].clientWidth;
      if (w) c.setSize({ width: w, height: 200 });
    });
  }

  /** Show the column arrays `rows` (from the server), or nothing. */
  setRows(rows) {
    const x = rows ? rows.iteration : [];
    const col = (arr, k) => arr.map((r) => r[k]);
    this.error.setData([x, rows ? rows.error_mm.map((e) => Math.max(e, 1e-4)) : []]);
    const count = rows && rows.joints_deg.length ? rows.joints_deg[0].length : this.joints.series.length - 1;
    // One series per joint of the task's robot (uPlot redraws on the setData below).
    while (this.joints.series.length - 1 > count) this.joints.delSeries(this.joints.series.length - 1);
    while (this.joints.series.length - 1 < count) this.joints.addSeries(jointSeries(this.joints.series.length - 1));
    this.joints.setData([x, ...[...Array(count).keys()].map((k) => (rows ? col(rows.joints_deg, k) : []))]);
    this.base.setData([x, ...[0, 1, 2].map((k) => (rows ? col(rows.base, k) : []))]);
  }

  /** Name the heading series with its unit (`unit`: "°" or the thesis's "rad (thesis units)"). */
  setHeadingUnit(unit) {
    const label = `heading θ (${unit})`;
    if (this.base.series[3].label === label) return;
    this.base.series[3].label = label;
    const legend = [...this.base.root.querySelectorAll('.u-legend .u-label')].find((l) => l.textContent.startsWith('heading'));
    if (legend) legend.textContent = label;
  }

  setMarker(iteration) {
    this.marker = iteration;
    this.charts.forEach((c) => c.redraw(false, false));
  }
}
