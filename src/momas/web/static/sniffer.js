// The sniffer (JADE's Sniffer): a sequence diagram of the ACL messages of a window of rounds.
// One lifeline per agent (the system agents, target localisation and perception, after the
// contractors when they speak); a message to several receivers is one arrow with a head at each.
// The messages are the lines of a sniff file (`momas run --sniff`'s JSON lines, from the server's
// /api/tasks/ID/sniff.jsonl or a file loaded from disk); the panel filters them by agent, by
// performative and by a text in their content, and saves the lines shown, byte for byte.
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

/** The sniffer's label of a FIPA performative (End is a FIPA CANCEL, named as the thesis did). */
export const LABELS = { inform: 'INFORM', cfp: 'CFP', propose: 'PROPOSE', refuse: 'REFUSE', 'accept-proposal': 'ACCEPT',
  'reject-proposal': 'REJECT', cancel: 'End', request: 'REQUEST', 'not-understood': 'NOT-UNDERSTOOD', 'query-ref': 'QUERY-REF' };
const WINDOW_ROUNDS = 50;  // rounds drawn at once (the server's window: routes/task_views.py SNIFFER_WINDOW_ROUNDS)
const MAX_FILE_BYTES = 64 * 1024 * 1024;  // a file loaded into the page: at most 64 MiB

/** The records of a sniff file's text, each with its line kept (`line`) and its label; an Error names a bad line. */
export function parseSniff(text, source) {
  const records = [];
  text.split('\n').forEach((line, k) => {
    if (!line.trim()) return;
    let r;
    try { r = JSON.parse(line); } catch (e) { r = null; }
    if (!r || typeof r.sender !== 'string' || !Array.isArray(r.receivers) || !(r.performative in LABELS) ||
        !Number.isInteger(r.round) || typeof r.t_s !== 'number' || typeof r.content !== 'object' || !r.content) {
      throw new Error(`sniff: ${source} line ${k + 1} is not a sniffer record`);
    }
    records.push({ ...r, label: LABELS[r.performative], line });
  });
  return records;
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

/** Put the tooltip next to the pointer, inside the window: left of it near the right edge, above it
 * near the bottom. */
function placeTooltip(tooltip, ev) {
  const gap = 14, margin = 8;
  tooltip.style.left = `${Math.max(0, Math.min(ev.clientX + gap, window.innerWidth - tooltip.offsetWidth - margin))}px`;
  const below = ev.clientY + gap, above = ev.clientY - gap - tooltip.offsetHeight;
  const fits = below + tooltip.offsetHeight <= window.innerHeight - margin;
  tooltip.style.top = `${fits ? below : Math.max(0, above)}px`;
}

/** Draw `messages` between the supervisor and `agents`; with `focus` (the agent filter), a message
 * it receives among several receivers is drawn to it alone (the arrow stops at its lifeline). */
export function drawSniffer(container, tooltip, agents, messages, focus = '') {
  container.innerHTML = '';
  if (!messages.length) {
    const empty = document.createElement('p');
    empty.className = 'sniff-empty';
    empty.textContent = 'no message shown (another window of rounds, or fewer filters)';
    container.appendChild(empty);
    return;
  }
  const names = ['supervisor', ...agents];
  for (const m of messages) for (const name of [m.sender, ...m.receivers]) if (!names.includes(name)) names.push(name);
  const x = (name) => LEFT + names.indexOf(name) * COL_W;
  let rows = 0, lastRound = null;
  for (const m of messages) { if (m.round !== lastRound) { rows += 1; lastRound = m.round; } rows += 1; }
  const width = LEFT + (names.length - 1) * COL_W + 60, height = HEAD_H + rows * ROW_H + 16;
  const svg = el('svg', { width, height, viewBox: `0 0 ${width} ${height}`, role: 'list',
    'aria-label': 'the ACL messages, in order: Tab to them, then the arrow keys (Home, End) move between them' }, container);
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
    const g = el('g', { class: 'msg', 'data-label': m.label, role: 'listitem', tabindex: -1 }, svg);
    const receivers = focus && m.sender !== focus && m.receivers.includes(focus) ? [focus] : m.receivers;
    const from = x(m.sender), targets = receivers.filter((r) => names.includes(r)).map(x);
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
      placeTooltip(tooltip, ev);
    });
    g.addEventListener('mouseleave', () => tooltip.classList.add('hidden'));
    g.addEventListener('focus', () => {  // the keyboard's hover: the tooltip beside the message
      tooltip.textContent = text;
      tooltip.classList.remove('hidden');
      const box = g.getBoundingClientRect();
      placeTooltip(tooltip, { clientX: box.left + box.width / 2, clientY: box.bottom });
    });
    g.addEventListener('blur', () => tooltip.classList.add('hidden'));
  }
  rovingFocus([...svg.querySelectorAll('g.msg')]);
}

/** One tab stop for all the messages (the first; then the one last focused), the arrow keys, Home
 * and End moving between them (the WAI-ARIA roving tabindex). */
function rovingFocus(items) {
  if (!items.length) return;
  items[0].setAttribute('tabindex', '0');
  const keys = { ArrowDown: 1, ArrowRight: 1, ArrowUp: -1, ArrowLeft: -1, Home: -Infinity, End: Infinity };
  items.forEach((item, i) => item.addEventListener('keydown', (ev) => {
    if (!(ev.key in keys)) return;
    ev.preventDefault();
    const next = items[Math.max(0, Math.min(items.length - 1, i + keys[ev.key]))];
    item.setAttribute('tabindex', '-1');
    next.setAttribute('tabindex', '0');
    next.focus();
  }));
}

/** The panel: the filters (agent, performatives, content search), save and load, over the lines of
 * a task's window of rounds or of a loaded file. */
export class SnifferPanel {
  constructor(root, tooltip) {
    this.root = root;
    this.tooltip = tooltip;
    this.records = [];
    this.agents = [];
    this.fileName = null;  // a loaded file's name: shown instead of the task's messages
    this.window = [1, 2];
    this.saveName = 'momas-sniff.jsonl';
    const checks = root.querySelector('#sn-performatives');
    for (const [performative, label] of Object.entries(LABELS)) {
      const box = document.createElement('label');
      box.className = 'check';
      box.innerHTML = `<input type="checkbox" value="${performative}" checked> ${label}`;
      checks.appendChild(box);
    }
    root.querySelectorAll('#sn-agent, #sn-performatives input, #sn-search').forEach((input) =>
      input.addEventListener('input', () => this.draw()));
    root.querySelector('#sn-save').addEventListener('click', () => this.save());
    root.querySelector('#sn-load').addEventListener('change', (e) => this.load(e.target.files[0]));
    root.querySelector('#sn-unload').addEventListener('click', () => { this.fileName = null; this.onUnload(); });
    this.onUnload = () => {};
  }

  /** A task's messages: the text of /api/tasks/ID/sniff.jsonl for rounds first..last. */
  showTask(text, agents, first, last, saveName) {
    if (this.fileName) return;
    this.records = parseSniff(text, 'the server');
    Object.assign(this, { agents, window: [first, last], saveName });
    this.draw();
  }

  /** The rounds of a loaded file shown. */
  setWindow(first, last) {
    this.window = [first, last];
    this.draw();
  }

  async load(file) {
    if (!file) return;
    const status = this.root.querySelector('#sn-source');
    try {
      if (file.size > MAX_FILE_BYTES) throw new Error(`sniff: ${file.name} is over ${MAX_FILE_BYTES >> 20} MiB`);
      this.records = parseSniff(await file.text(), file.name);
      this.fileName = file.name;
      this.agents = [];
      const first = this.records.length ? this.records[0].round : 0;
      const last = this.records.reduce((a, r) => Math.max(a, r.round), first);
      this.window = [first, Math.min(last, first + WINDOW_ROUNDS - 1)];
      this.root.querySelector('#sn-first').value = this.window[0];
      this.root.querySelector('#sn-last').value = this.window[1];
      this.saveName = file.name.replace(/(\.jsonl)?$/, '-shown.jsonl');
      this.draw();
    } catch (e) {
      status.textContent = e.message;
    }
    this.root.querySelector('#sn-load').value = '';
  }

  /** The records passing the filters (and, for a file, inside the rounds window). */
  shown() {
    const agent = this.root.querySelector('#sn-agent').value;
    const performatives = new Set([...this.root.querySelectorAll('#sn-performatives input:checked')].map((c) => c.value));
    const search = this.root.querySelector('#sn-search').value.trim().toLowerCase();
    const [first, last] = this.window;
    return this.records.filter((r) => (!agent || r.sender === agent || r.receivers.includes(agent)) &&
      performatives.has(r.performative) && r.round >= first && r.round <= last &&
      (!search || JSON.stringify(r.content).toLowerCase().includes(search)));
  }

  draw() {
    const select = this.root.querySelector('#sn-agent'), chosen = select.value;
    const names = ['supervisor', ...this.agents];
    for (const r of this.records) for (const n of [r.sender, ...r.receivers]) if (!names.includes(n)) names.push(n);
    if ([...select.options].slice(1).map((o) => o.value).join() !== names.join()) {
      select.length = 1;
      for (const n of names) select.add(new Option(n, n));
      select.value = names.includes(chosen) ? chosen : '';
    }
    const shown = this.shown();
    const source = this.fileName ? `file ${this.fileName}` : `rounds ${this.window[0]}–${this.window[1]}`;
    this.root.querySelector('#sn-source').textContent = `${shown.length} of ${this.records.length} messages · ${source}`;
    this.root.querySelector('#sn-unload').classList.toggle('hidden', !this.fileName);
    drawSniffer(this.root.querySelector('#sniffer'), this.tooltip, this.agents, shown, this.root.querySelector('#sn-agent').value);
  }

  /** Download the lines shown: the same JSON lines as `momas run --sniff`, unchanged. */
  save() {
    const text = this.shown().map((r) => `${r.line}\n`).join('');
    const link = document.createElement('a');
    link.href = URL.createObjectURL(new Blob([text], { type: 'application/x-ndjson' }));
    link.download = this.saveName;
    document.body.appendChild(link);
    link.click();
    link.remove();
    setTimeout(() => URL.revokeObjectURL(link.href), 60_000);
  }
}
