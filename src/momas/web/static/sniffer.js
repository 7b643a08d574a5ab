// The sniffer (JADE's Sniffer): a sequence diagram of the ACL messages of a window of rounds.
// One lifeline per agent (the system agents, target localisation and perception, after the
// contractors when they speak); a message to several receivers is one arrow with a head at each.
const COLORS = { INFORM: '#8d99b3', CFP: '#a78bfa', PROPOSE: '#4f8cff', REFUSE: '#64748b',
  ACCEPT: '#34c47c', REJECT: '#f0b429', End: '#ef5b5b', REQUEST: '#22d3ee' };
const SVGNS = 'http://www.w3.org/2000/svg';
const COL_W = 120, ROW_H = 22, HEAD_H = 34, LEFT = 70;

function el(name, attrs, parent) {
  const node = document.createElementNS(SVGNS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function describe(m) {
  const c = { ...m.content };
  if (Array.isArray(c.state)) {  // the state key: x_mm, y_mm, theta_rad, q_rad...
    const [x, y, t, ...q] = c.state;
    c.state = { base: [x.toFixed(2), y.toFixed(2), t.toFixed(4) + ' rad'], joints_deg: q.map((v) => (v * 180 / Math.PI).toFixed(3)) };
  }
  return `${m.label} (${m.performative})  round ${m.round}\n${m.sender} → ${m.receivers.join(', ')}\n` +
    (m.reply_with ? `reply-with: ${m.reply_with}\n` : '') + (m.in_reply_to ? `in-reply-to: ${m.in_reply_to}\n` : '') +
    JSON.stringify(c, null, 1);
}

export function drawSniffer(container, tooltip, agents, messages) {
  container.innerHTML = '';
  const names = ['supervisor', ...agents];
  for (const m of messages) for (const name of [m.sender, ...m.receivers]) if (!names.includes(name)) names.push(name);
  const x = (name) => LEFT + names.indexOf(name) * COL_W;
  let rows = 0, lastRound = null;
  for (const m of messages) { if (m.round !== lastRound) { rows += 1; lastRound = m.round; } rows += 1; }
  const width = LEFT + (names.length - 1) * COL_W + 60, height = HEAD_H + rows * ROW_H + 16;
  const svg = el('svg', { width, height, viewBox: `0 0 ${width} ${height}` }, container);
  const defs = el('defs', {}, svg);
  for (const [label, color] of Object.entries(COLORS)) {
    const marker = el('marker', { id: `arrow-${label}`, viewBox: '0 0 10 10', refX: 9, refY: 5, markerWidth: 7, markerHeight: 7, orient: 'auto-start-reverse' }, defs);
    el('path', { d: 'M0,0 L10,5 L0,10 z', fill: color }, marker);
  }
  names.forEach((name) => {
    el('line', { x1: x(name), x2: x(name), y1: HEAD_H - 6, y2: height, stroke: '#2a3550', 'stroke-dasharray': '3 4' }, svg);
    el('rect', { x: x(name) - 48, y: 4, width: 96, height: 22, rx: 6, fill: name === 'supervisor' ? '#1e3a6e' : '#1d2638', stroke: '#2a3550' }, svg);
    const t = el('text', { x: x(name), y: 19, 'text-anchor': 'middle', fill: '#e6ebf5', 'font-size': 12 }, svg);
    t.textContent = name;
  });
  let y = HEAD_H;
  lastRound = null;
  for (const m of messages) {
    if (m.round !== lastRound) {
      lastRound = m.round;
      y += ROW_H;
      el('line', { x1: 0, x2: width, y1: y - 6, y2: y - 6, stroke: '#2a3550' }, svg);
      const t = el('text', { x: 6, y: y + 2, fill: '#8d99b3', 'font-size': 11 }, svg);
      t.textContent = `round ${m.round}`;
    }
    y += ROW_H;
    const color = COLORS[m.label] || '#ccc';
    const g = el('g', { class: 'msg', 'data-label': m.label }, svg);
    const from = x(m.sender), targets = m.receivers.filter((r) => names.includes(r)).map(x);
    if (!targets.length) continue;
    const far = targets.reduce((a, b) => (Math.abs(b - from) > Math.abs(a - from) ? b : a));
    el('line', { x1: from, x2: far, y1: y, y2: y, stroke: color, 'stroke-width': 1.6, 'marker-end': `url(#arrow-${m.label})` }, g);
    for (const tx of targets) if (tx !== far) el('circle', { cx: tx, cy: y, r: 3.2, fill: color }, g);
    el('rect', { x: Math.min(from, far), y: y - 9, width: Math.max(Math.abs(far - from), 10), height: 18, fill: 'transparent' }, g);
    const label = el('text', { x: (from + far) / 2, y: y - 4, 'text-anchor': 'middle', fill: color, 'font-size': 11, 'font-weight': 600 }, g);
    label.textContent = m.label + (m.content.move ? ` ${m.content.move}` : '');
    const text = describe(m);
    el('title', {}, g).textContent = text;
    g.addEventListener('mousemove', (ev) => {
      tooltip.textContent = text;
      tooltip.classList.remove('hidden');
      tooltip.style.left = `${Math.min(ev.clientX + 14, window.innerWidth - 500)}px`;
      tooltip.style.top = `${ev.clientY + 14}px`;
    });
    g.addEventListener('mouseleave', () => tooltip.classList.add('hidden'));
  }
}
