// The page: the task form, the task list with a console each, and the views of the selected task
// (3-D, plots, agents, sniffer), fed by the page's one live connection (live.js).
import { RobotView } from './scene3d.js';
import { LiveStream } from './live.js';
import { Plots } from './plots.js';
import { SnifferPanel } from './sniffer.js';
import { FloorMap, floorOutline } from './floormap.js';
import { initSweeps } from './sweeps.js';

const $ = (sel, root = document) => root.querySelector(sel);
const tasks = new Map();   // id -> task view model
const CONSOLE_LINES = 200;  // a card's console keeps its last lines (a long run's cost stays flat)
let selected = null, robots = {}, scenarios = [], examples = [], view = null, plots = null, playing = null, sniffedAt = 0;
let sniffAtStart = false, sniffAsked = 0;  // sniffAsked: the sniffer windows fetched so far (the last one is shown)  // the sniffer shows the selected running task's first rounds, as select() set them
let floorMap = null, taskSchema = null, sniffer = null;  // taskSchema: GET /api/schema/task-body, a web task's defaults, ranges, help
let live = null;

// The form's inputs of task-schema fields: input name -> [schema property, index in its vector]. Their
// defaults, ranges, help and choices come from the web task's schema: the command line's, but a web
// task's round limit (at most MAX_WEB_ROUNDS, its default).
const SCHEMA_INPUTS = {
  sj: ['steps', 0], st: ['steps', 1], sr: ['steps', 2], broken_base: ['broken_base'], compat: ['compat'],
  tolerance_mm: ['tolerance_mm'], max_rounds: ['max_rounds'], clearance_mm: ['clearance_mm'], step_policy: ['step_policy'], escapes: ['escapes'],
  mj: ['min_steps', 0], mt: ['min_steps', 1], mr: ['min_steps', 2],
  op: ['target_orientation_deg', 0], ot: ['target_orientation_deg', 1], of: ['target_orientation_deg', 2],
  orientation_weight_mm_per_deg: ['orientation_weight_mm_per_deg'], seed: ['seed'], fault_round: ['fault_round'],
  silent_fault: ['silent_fault'], trajectory: ['trajectory'], trajectory_params: ['trajectory_params'], obstacles: ['obstacles'],
  robot_backend: ['robot_backend'], timed_trajectory: ['timed_trajectory'], sample_hz: ['sample_hz'], rosbag: ['rosbag'],
};

const emptyRows = () => ({ round: [], joints_deg: [], base: [], theta_rad: [], effector_mm: [], error_mm: [], points_mm: [],
  gripper: [], target_mm: [] });

async function api(path, options = {}) {
  let response;
  try {
    response = await fetch(path, { headers: { 'Content-Type': 'application/json' }, ...options });
  } catch (e) {  // the browser's own words ("Failed to fetch") say nothing of the cause
    throw new Error('cannot reach the server: is momas serve still running?');
  }
  const data = await response.json().catch(() => ({}));
  if (!response.ok) {
    const detail = Array.isArray(data.detail) ? data.detail.map((d) => d.msg).join('; ') : data.detail;
    throw new Error(detail || `${response.status} ${response.statusText}`);
  }
  return data;
}

// ---- the form -------------------------------------------------------------------------------
/** The choices of a select from the schema's enum (after its fixed options, e.g. "none"). */
function schemaChoices(select, property) {
  const p = taskSchema.properties[property], value = (p.anyOf || [p]).find((s) => s.enum);
  for (const choice of value.enum) select.add(new Option(choice, choice));
}

/** Put the schema's defaults and help into the form's task inputs. */
function schemaDefaults() {
  const f = $('#task-form');
  for (const [name, [property, k]] of Object.entries(SCHEMA_INPUTS)) {
    const p = taskSchema.properties[property], input = f[name];
    input.title = p.description + (p['x-unit'] ? ` (${p['x-unit']})` : '');
    let value = p.default;
    if (k !== undefined) value = value == null ? null : value[k];
    if (input.type === 'checkbox') input.checked = Boolean(value);
    else if (Array.isArray(value) || (value !== null && typeof value === 'object')) input.value = '';  // empty lists
    else input.value = value == null ? '' : value;
    const range = (p.anyOf || [p]).find((s) => s.type === 'integer' || s.type === 'number');
    if (k === undefined && range && input.type === 'number') {  // the range a web task accepts
      if (range.minimum !== undefined) input.min = range.minimum;
      if (range.maximum !== undefined) input.max = range.maximum;
    }
  }
}

function fillScenario() {
  const form = $('#task-form'), value = form.scenario.value;
  const custom = value === 'custom';
  for (const n of ['tx', 'ty', 'tz']) form[n].disabled = !custom;
  if (custom) return;
  const s = scenarios.find((x) => String(x.scenario) === value);
  ['tx', 'ty', 'tz'].forEach((n, k) => { form[n].value = s.target[k]; });
  ['bx', 'by', 'bt'].forEach((n, k) => { form[n].value = s.base[k]; });
  const joints = form.querySelectorAll('input[name=joint]');
  // A scenario's joints are for the 6-joint RobuTER/ULM; the home configuration (zero) fits any robot.
  joints.forEach((input, k) => { input.value = s.joints.length === joints.length ? s.joints[k] : 0; });
}

/** The joint inputs and the fail-joint checkboxes of the robot chosen in the form. */
function fillRobot() {
  const form = $('#task-form'), robot = robots[form.robot.value];
  const inputs = $('#joint-inputs'), checks = $('#broken-joints');
  const before = [...inputs.querySelectorAll('input')].map((i) => i.value.trim());
  inputs.querySelectorAll('input').forEach((i) => i.remove());
  checks.innerHTML = '';
  const units = new Set(robot.joints.map((j) => j.unit));
  $('#joints-label').textContent = `Joints q1…q${robot.joints.length} (${[...units].join(', ')})`;
  robot.joints.forEach((j, k) => {
    const input = document.createElement('input');
    Object.assign(input, { name: 'joint', type: 'number', step: 'any', title: `${j.name}: [${j.min}, ${j.max}] ${j.unit}` });
    input.setAttribute('aria-label', `joint q${k + 1} ${j.name} (${j.unit})`);
    // Another robot keeps each value its joint allows; the others become home (0, or the nearest limit).
    const kept = before[k] !== undefined && before[k] !== '' ? Number(before[k]) : NaN;
    input.value = kept >= j.min && kept <= j.max ? before[k] : Math.min(Math.max(0, j.min), j.max);
    inputs.appendChild(input);
    const label = document.createElement('label');
    label.className = 'check';
    label.innerHTML = `<input type="checkbox" name="broken_joint" value="${k + 1}" aria-label="joint ${k + 1} broken"> ${k + 1}`;
    checks.appendChild(label);
  });
  fillScenario();
}

/** "radius=200 centre=0,0,900" -> {radius: 200, centre: "0,0,900"} (the CLI's --trajectory-params). */
function trajectoryParams(text) {
  const params = {};
  for (const item of text.trim().split(/\s+/).filter(Boolean)) {
    const [key, ...rest] = item.split('='), value = rest.join('=');
    if (!key || !rest.length) throw new Error(`trajectory_params: expected key=value, got ${JSON.stringify(item)}`);
    params[key] = value.trim() !== '' && Number.isFinite(Number(value)) ? Number(value) : value;
  }
  return params;
}

/** The obstacles textarea: a JSON list in the scenario file's form ([] when empty). */
function formObstacles() {
  const text = $('#f-obstacles').value.trim();
  if (!text) return [];
  let obstacles;
  try { obstacles = JSON.parse(text); } catch (e) { throw new Error(`obstacles: not valid JSON (${e.message})`); }
  if (!Array.isArray(obstacles)) throw new Error('obstacles: must be a JSON list of {"circle": ...}, {"polygon": ...}, {"box": ...}, {"cylinder": ...}, {"sphere": ...} or {"capsule": ...}');
  return obstacles;
}

/** Redraw the form's floor map from its fields (an unreadable field keeps the last drawing). */
function drawFloorMap() {
  const f = $('#task-form');
  try {
    const n = (name) => Number(f[name].value) || 0;
    const heading = f.compat.value ? n('bt') : (n('bt') * Math.PI) / 180;
    const footprint = robots[f.robot.value].base.footprint_mm;
    const drawable = formObstacles().map(floorOutline).filter(Boolean);
    floorMap.draw({ obstacles: drawable, base: [n('bx'), n('by'), heading], footprint, target: [n('tx'), n('ty'), n('tz')] });
  } catch (e) { /* the form shows the error when the task is started */ }
}

function addObstacle(obstacle) {
  let list;
  try { list = formObstacles(); } catch (e) { $('#form-error').textContent = e.message; return; }
  $('#f-obstacles').value = JSON.stringify([...list, obstacle]);
  drawFloorMap();
}

/** Fill the form from a task body (a shipped scenario file's, from /api/examples). */
function fillFromBody(body) {
  const f = $('#task-form'), example = f.example.value, pace = f.pace.value;
  f.reset();
  schemaDefaults();
  f.example.value = example;
  f.pace.value = pace;
  floorMap.tool = $('#map-tool').value;  // reset too
  f.compat.value = body.compat || '';
  f.robot.value = body.robot || 'robuter_ulm';
  f.scenario.value = body.scenario != null ? String(body.scenario) : 'custom';
  fillRobot();  // the joint inputs of the robot, and the scenario's fields
  const put = (names, values) => { if (values) names.forEach((n, k) => { f[n].value = values[k]; }); };
  put(['tx', 'ty', 'tz'], body.target_mm);
  put(['bx', 'by', 'bt'], body.base);
  put(['sj', 'st', 'sr'], body.steps);
  put(['mj', 'mt', 'mr'], body.min_steps);
  put(['op', 'ot', 'of'], body.target_orientation_deg);
  if (body.joints_q) f.querySelectorAll('input[name=joint]').forEach((input, k) => { input.value = body.joints_q[k]; });
  f.querySelectorAll('input[name=broken_joint]').forEach((c) => { c.checked = (body.broken_joints || []).includes(Number(c.value)); });
  for (const name of ['broken_base', 'silent_fault', 'timed_trajectory', 'rosbag', 'paused']) f[name].checked = Boolean(body[name]);
  for (const name of ['tolerance_mm', 'max_rounds', 'step_policy', 'escapes', 'seed', 'orientation_weight_mm_per_deg',
    'fault_round', 'trajectory', 'clearance_mm', 'robot_backend', 'sample_hz']) if (body[name] != null) f[name].value = body[name];
  f.trajectory_params.value = Object.entries(body.trajectory_params || {})
    .map(([k, v]) => `${k}=${Array.isArray(v) ? v.join(',') : v}`).join(' ');
  f.obstacles.value = body.obstacles && body.obstacles.length ? JSON.stringify(body.obstacles) : '';
  $('#theta-unit').textContent = f.compat.value ? '(thesis units: rad)' : '(deg)';
  $('#beyond').open = true;
  drawFloorMap();
}

function formBody() {
  const f = $('#task-form');
  const num = (n) => (f[n].value.trim() === '' ? NaN : Number(f[n].value));
  const body = {
    robot: f.robot.value,
    base: ['bx', 'by', 'bt'].map(num),
    joints_q: [...f.querySelectorAll('input[name=joint]')].map((i) => (i.value.trim() === '' ? NaN : Number(i.value))),
    steps: ['sj', 'st', 'sr'].map(num),
    broken_joints: [...f.querySelectorAll('input[name=broken_joint]:checked')].map((c) => Number(c.value)),
    broken_base: f.broken_base.checked, compat: f.compat.value || null, runtime: f.runtime.value,
    tolerance_mm: num('tolerance_mm'),
    pace_rounds_per_s: f.pace.value ? Number(f.pace.value) : null, paused: f.paused.checked,
    step_policy: f.step_policy.value || null, escapes: num('escapes'), seed: num('seed'),
    silent_fault: f.silent_fault.checked, orientation_weight_mm_per_deg: num('orientation_weight_mm_per_deg'),
    clearance_mm: num('clearance_mm'),
    robot_backend: f.robot_backend.value, timed_trajectory: f.timed_trajectory.checked, rosbag: f.rosbag.checked,
    sample_hz: f.sample_hz.value.trim() === '' ? null : Number(f.sample_hz.value),
  };
  // Optional triples: all empty means "not given" (the default); partly filled is an error below.
  const triple = (names) => (names.every((n) => f[n].value.trim() === '') ? null : names.map(num));
  const minSteps = triple(['mj', 'mt', 'mr']), orientation = triple(['op', 'ot', 'of']);
  if (minSteps) body.min_steps = minSteps;
  if (orientation) body.target_orientation_deg = orientation;
  if (f.max_rounds.value.trim() !== '') body.max_rounds = num('max_rounds');
  if (f.fault_round.value.trim() !== '') body.fault_round = num('fault_round');
  if (f.trajectory.value) body.trajectory = f.trajectory.value;
  if (f.trajectory_params.value.trim()) body.trajectory_params = trajectoryParams(f.trajectory_params.value);
  const obstacles = formObstacles();
  if (obstacles.length) body.obstacles = obstacles;
  if (f.scenario.value === 'custom') body.target_mm = ['tx', 'ty', 'tz'].map(num);
  else body.scenario = Number(f.scenario.value);
  for (const [k, v] of Object.entries(body)) {  // NaN is not JSON: name the empty field
    if ((Array.isArray(v) && v.some(Number.isNaN)) || Number.isNaN(v)) throw new Error(`${k}: every value is needed`);
  }
  return body;
}

async function startTask(ev) {
  ev.preventDefault();
  const error = $('#form-error'), note = $('#form-note');
  error.textContent = '';
  note.textContent = 'starting…';
  try {
    const body = formBody();
    const { id, number } = await api('/api/tasks', { method: 'POST', body: JSON.stringify(body) });
    if (!tasks.has(id)) addTask(id, body, number);
    select(id);
    const t = tasks.get(id), narrow = window.matchMedia('(max-width: 899px)').matches;
    note.textContent = `started ${taskTitle(t)}${narrow ? ' · its views below' : ''}`;
    if (narrow) t.card.scrollIntoView({ block: 'nearest' });  // the phone: the new task's card in view
  } catch (e) {
    note.textContent = '';
    error.textContent = e.message;
  }
}

/** A field the browser refuses (e.g. Escapes 1.5): its section opened, the field focused, its name and
 * the browser's reason under Start, instead of a silent block when the field is folded away. */
function showInvalid(ev) {
  const input = ev.target, schema = SCHEMA_INPUTS[input.name];
  ev.preventDefault();  // the browser's bubble cannot point at a folded field
  if ($('#form-error').dataset.invalidShown) return;  // the first refused field of this Start
  $('#form-error').dataset.invalidShown = 'true';
  setTimeout(() => { delete $('#form-error').dataset.invalidShown; }, 0);
  const section = input.closest('details');
  if (section) section.open = true;
  input.setAttribute('aria-invalid', 'true');
  input.addEventListener('input', () => input.removeAttribute('aria-invalid'), { once: true });
  input.focus();
  $('#form-note').textContent = '';
  $('#form-error').textContent = `${schema ? schema[0] : input.name}: ${input.validationMessage}`;
}

// ---- tasks ----------------------------------------------------------------------------------
function taskTitle(t) {
  const what = t.body.scenario != null ? `scenario ${t.body.scenario}` : `target (${t.body.target_mm.join(', ')})`;
  return `#${t.number} ${what}`;
}

function taskTags(body) {
  const tags = [body.compat ? 'thesis' : 'normal', `steps ${body.steps.join(',')}`];
  if (body.robot && body.robot !== 'robuter_ulm') tags.unshift(body.robot);
  if (body.step_policy && body.step_policy !== 'fixed') tags.push(body.step_policy);
  if (body.escapes) tags.push(`${body.escapes} escapes`);
  if (body.target_orientation_deg) tags.push(`orientation ${body.target_orientation_deg.join(',')}`);
  if (body.fault_round != null) tags.push(`faults at round ${body.fault_round}`);
  if (body.silent_fault) tags.push('silent fault');
  if (body.trajectory) tags.push(`${body.trajectory} trajectory`);
  if (body.obstacles && body.obstacles.length) tags.push(`${body.obstacles.length} obstacle${body.obstacles.length > 1 ? 's' : ''}`);
  if (body.broken_joints && body.broken_joints.length) tags.push(`joints ${body.broken_joints.join(',')} broken`);
  if (body.broken_base) tags.push('base broken');
  if (body.runtime !== 'direct') tags.push(body.runtime);
  tags.push(body.pace_rounds_per_s ? `${body.pace_rounds_per_s} rounds/s` : 'full speed');
  if (body.paused) tags.push('started paused');
  return tags.join(' · ');
}

/** A task's card; `number` is the server's (every tab shows the same "#N"). */
function addTask(id, body, number) {
  const t = { id, body, number, state: 'running', status: null, round: 0, rows: emptyRows(), next: 0,
    agents: [], console: [], result: null, summary: null, target: null, entry: {}, loaded: false };
  tasks.set(id, t);
  const card = document.createElement('div');
  card.className = 'task-card';
  card.dataset.task = id;
  // A card is a button of the keyboard (Tab, Enter, Space); its console is not a tab stop.
  Object.assign(card, { tabIndex: 0 });
  card.setAttribute('role', 'button');
  card.innerHTML = `<div class="head"><span class="name"></span><span class="badge running">running</span></div>
    <div class="tags"></div><div class="line"></div><div class="progress"><div></div></div><pre class="console" tabindex="-1"></pre>`;
  $('.name', card).textContent = taskTitle(t);
  $('.tags', card).textContent = taskTags(body);
  card.addEventListener('click', () => select(id));
  card.addEventListener('keydown', (e) => {
    if (e.target === card && (e.key === 'Enter' || e.key === ' ')) { e.preventDefault(); select(id); }
  });
  $('#task-list').prepend(card);
  t.card = card;
  return t;
}

// ---- the live connection (live.js, web/live.py) ---------------------------------------------
// Frames update the tasks; the DOM is redrawn once per animation frame at most, and live news at most
// every LIVE_REDRAW_MS, however many frames arrived meanwhile (a busy page never queues redraws behind
// the clicks; without a GPU every repaint of the cards, the table and the views costs the main thread).
// A click's own answer is drawn at once (control(), select()).
const LIVE_REDRAW_MS = 100;
const dirtyCards = new Set();
let dirtySelected = false, redrawAsked = false, redrawnAt = -Infinity;

function redrawSoon(t) {
  dirtyCards.add(t);
  if (t.id === selected) dirtySelected = true;
  if (redrawAsked) return;
  redrawAsked = true;
  const wait_ms = Math.max(0, redrawnAt + LIVE_REDRAW_MS - performance.now());
  setTimeout(() => requestAnimationFrame(redraw), wait_ms);
}

function redraw(now) {
  redrawAsked = false;
  redrawnAt = now;
  for (const t of dirtyCards) if (tasks.has(t.id)) renderCard(t);
  dirtyCards.clear();
  if (dirtySelected) { dirtySelected = false; renderSelected(false); }
}

/** A frame of the live connection: new tasks and list entries, consoles, the shown task's views. */
function onFrame(frame) {
  const entries = new Map((frame.tasks || []).map((entry) => [entry.id, entry]));
  for (const [id, request] of Object.entries(frame.requests || {})) {
    if (!tasks.has(id)) addTask(id, request, entries.get(id)?.number);
  }
  for (const entry of entries.values()) {
    const t = tasks.get(entry.id);
    if (!t) continue;
    if (entry.number != null && entry.number !== t.number) {
      t.number = entry.number;
      $('.name', t.card).textContent = taskTitle(t);
    }
    const ended = t.state === 'running' && entry.state !== 'running';
    t.entry = entry;
    Object.assign(t, { state: entry.state, status: entry.status, error: entry.error });
    if (t.id !== selected || ended) t.round = entry.round;
    if (ended && t.id === selected) {
      loadEnded(t);
      if (sniffAtStart && !sniffer.fileName) { sniffLastRounds(t); refreshSniffer(); }
    }
    if (ended) fillCompare();
    redrawSoon(t);
  }
  if (Object.keys(frame.requests || {}).length) fillCompare();  // tasks listed: ended ones can be compared
  for (const id of frame.removed || []) removeTask(id);
  for (const [id, lines] of Object.entries(frame.console || {})) {
    const t = tasks.get(id);
    if (t) {
      t.console.push(...lines);
      t.consoleLines = (t.consoleLines || 0) + lines.length;  // every line received (the console keeps the last ones)
      if (t.console.length > CONSOLE_LINES) t.console.splice(0, t.console.length - CONSOLE_LINES);
      redrawSoon(t);
    }
  }
  const w = frame.watched;
  if (w && w.id === selected && tasks.has(w.id)) {
    const t = tasks.get(w.id);
    Object.assign(t, { target: w.target_mm, agents: w.agents, roundsLogged: w.rounds_logged });
    if (w.rows && t.state === 'running') {
      t.round = w.round;
      appendRows(t, w.rows);
      t.next = w.rows.next;
    }
    redrawSoon(t);
  }
  if (!document.body.dataset.ready) {  // the task list is there
    document.body.dataset.ready = 'true';
    if (!selected && tasks.size) $('#sel-title').textContent = 'No task selected — open one in the list';
  }
}

/** Fetch what an ended task shows once it is opened: its status (result, summary) and states. */
async function loadEnded(t) {
  if (t.loading) return;
  t.loading = true;
  try {
    // Both before either is shown: the summary never shows beside the live states' partial plots.
    const status = await api(`/api/tasks/${t.id}`);
    const rows = status.state === 'done' ? await api(`/api/tasks/${t.id}/trajectory`) : null;
    Object.assign(t, { state: status.state, status: status.status, round: status.round, result: status.result,
      summary: status.summary, error: status.error });
    if (rows) Object.assign(t, { rows, next: rows.next });
    t.loaded = true;
    renderCard(t);
    // The round the slider shows stays where the user put it (Follow off) while these were on their way.
    if (selected === t.id) { view.setTask(t.target || t.body.target_mm || [0, 0, 0], t.rows, failedParts(t)); renderSelected(true, !$('#follow').checked); }
  } catch (e) {
    if (selected === t.id) $('#sel-message').textContent = e.message;
  } finally {
    t.loading = false;
  }
}

function removeTask(id) {
  const t = tasks.get(id);
  if (!t) return;
  t.card.remove();
  tasks.delete(id);
  fillCompare();
  if (selected === id) {
    selected = null;
    live.watch(null);
    const last = [...tasks.keys()].pop();
    if (last) select(last);
    else $('#sel-title').textContent = 'No task selected';
  }
}

function appendRows(t, rows) {
  for (const k of Object.keys(t.rows)) t.rows[k].push(...rows[k]);
}

function lastError(t) {
  const e = t.rows.error_mm;
  return e.length ? e[e.length - 1] : null;
}

/** "round 1085 · 1084 moves": the round (the JSON's `rounds` once ended) and, once ended, the moves
 * made (its `moves`, the summary's count in normal mode: docs/cli.md, Vocabulary). */
function countsText(t) {
  const moves = t.result ? t.result.moves : t.entry.moves;
  return `round ${t.round}` + (moves != null ? ` · ${moves} move${moves === 1 ? '' : 's'}` : '');
}

function renderCard(t) {
  const card = t.card;
  const label = t.state === 'running' ? 'running' : t.state === 'failed' ? 'failed' : t.status;
  const err = t.result ? t.result.error_mm : (t.entry.error_mm ?? lastError(t));
  const initial = t.entry.initial_error_mm ?? t.rows.error_mm[0];
  const line = countsText(t) + (err != null ? ` · error ${err.toFixed(4)} mm` : '') + (t.entry.held ? ' · paused' : '');
  // The pace as it is now (a pace control changes it), not as the task was started.
  const tags = taskTags('pace_rounds_per_s' in t.entry ? { ...t.body, pace_rounds_per_s: t.entry.pace_rounds_per_s } : t.body);
  const shown = `${label}|${line}|${tags}`;
  if (card.dataset.shown !== shown) {  // the DOM is written only when what it shows changes
    $('.tags', card).textContent = tags;
    card.dataset.shown = shown;
    const badge = $('.badge', card);
    badge.className = `badge ${label}`;
    badge.textContent = label;
    $('.line', card).textContent = line;
    $('.progress > div', card).style.width = `${initial && err != null ? Math.max(0, Math.min(100, 100 * (1 - err / initial))) : 0}%`;
  }
  const pre = $('.console', card);
  const received = String(t.consoleLines || 0);
  if (pre.dataset.lines !== received) {  // rewrite (and scroll) only when a line was added
    pre.textContent = t.console.join('\n');
    pre.dataset.lines = received;
    pre.scrollTop = pre.scrollHeight;
  }
}

function select(id) {
  const another = selected !== id;
  if (another) $('#sel-message').textContent = '';  // the messages of the task shown before
  selected = id;
  document.querySelectorAll('.task-card').forEach((c) => {
    c.classList.toggle('selected', c.dataset.task === id);
    c.setAttribute('aria-pressed', String(c.dataset.task === id));
    $('.console', c).tabIndex = c.dataset.task === id ? 0 : -1;  // the open task's console scrolls by keyboard
  });
  const t = tasks.get(id);
  stopPlaying();
  if (another) $('#compare').value = '';  // plots.setRows drops the comparison with the task shown before
  fillCompare();
  $('#follow').checked = true;  // a task opened is followed live, whatever was replayed before
  live.watch(id, t.next);
  if (t.state !== 'running' && !t.loaded) loadEnded(t);
  if (!t.world) {
    api(`/api/tasks/${id}/world`).then((world) => {
      t.world = world;
      if (selected === id) { view.setWorld(world); view.frame(); }
    }).catch(() => {});
  }
  $('#sel-title').textContent = taskTitle(t);  // the click's answer at once; the views in the next task
  renderControls(t);
  sniffAtStart = t.state === 'running';  // rounds 1-2 until it ends (then its last ones) or the user chooses
  if (sniffAtStart) { $('#sn-first').value = 1; $('#sn-last').value = 2; } else sniffLastRounds(t);
  setTimeout(() => {
    if (selected !== id) return;
    view.setRobot(robots[t.body.robot || 'robuter_ulm']);  // the 3-D view draws the task's robot
    view.setWorld(t.world || null);
    view.frameTarget = t.status !== 'unreachable';
    view.setTask(t.target || t.body.target_mm || [0, 0, 0], t.rows, failedParts(t));
    renderSelected(true);
  }, 0);
}

function failedParts(t) {
  return t.agents.filter((a) => a.state === 'failed').map((a) => a.name);
}

// ---- the selected task's views --------------------------------------------------------------
/** Draw the shown task. full: everything (a task opened, or its ended states loaded), the slider at
 * the last round unless keepRound (the user moved it meanwhile). */
function renderSelected(full, keepRound = false) {
  const t = tasks.get(selected);
  if (!t) return;
  const running = t.state === 'running';
  $('#sel-title').textContent = `${taskTitle(t)} · ${t.body.compat ? 'thesis-compatible' : 'normal mode'} · ${t.body.runtime}`;
  const badge = $('#sel-state');
  const label = running ? 'running' : t.state === 'failed' ? 'failed' : t.status;
  badge.className = `badge ${label}`;
  badge.textContent = label;
  const err = t.result ? t.result.error_mm : lastError(t);
  // The round count, as the slider counts, and the moves once ended (the summary below says the
  // moves in normal mode, the thesis's iterations in thesis mode).
  $('#sel-metrics').textContent = countsText(t) + (err != null ? ` · error ${err.toFixed(4)} mm` : '') +
    (running && t.entry.held ? ' · paused' : '');
  renderControls(t);
  const done = t.state === 'done';
  const sniffRun = $('#sn-save-run'), kept = Boolean(t.roundsLogged && t.roundsLogged[1]) || t.state === 'running';
  sniffRun.classList.toggle('disabled', !kept);
  sniffRun.setAttribute('aria-disabled', String(!kept));
  sniffRun.href = kept ? `/api/tasks/${t.id}/sniff-run.jsonl` : '#';
  // The motion outputs: a link for each the task asked for, live once its result has them.
  for (const [selector, file, field] of [['#dl-trace', 'trace.tsv'], ['#dl-result', 'result.json'],
    ['#dl-timed', 'outputs/timed-trajectory.json', 'timed_trajectory'], ['#dl-bag', 'outputs/rosbag.zip', 'rosbag']]) {
    const link = $(selector), ready = done && (!field || Boolean(t.result && t.result[field]));
    if (field) link.hidden = !t.body[field];
    link.classList.toggle('disabled', !ready);
    link.setAttribute('aria-disabled', String(!ready));
    link.href = ready ? `/api/tasks/${t.id}/${file}` : '#';
  }
  document.querySelectorAll('[data-fig]').forEach((a) => {
    a.classList.toggle('disabled', !done);
    a.setAttribute('aria-disabled', String(!done));
    a.href = done ? `/api/tasks/${t.id}/figures/${a.dataset.fig}.${$('#fig-format').value}` : '#';
  });
  $('#summary').textContent = t.summary || (t.error ? `failed: ${t.error}` : t.state === 'running' ? 'running…' : 'loading…');
  renderAgents(t);
  view.setRows(t.rows, failedParts(t));
  showRefusal(t);
  if (full || (!t.framed && t.target && t.rows.round.length)) {
    view.frameTarget = t.status !== 'unreachable';
    view.setTask(t.target || t.body.target_mm || [0, 0, 0], t.rows, failedParts(t));
    t.framed = Boolean(t.target && t.rows.round.length);
  }
  plots.setRows(t.rows, t.id);
  if (full) {
    plots.setHeadingUnit(headingUnit(t));
    $('#base-hint').textContent = `x, y (mm) · heading θ (${headingUnit(t)}, right axis)`;
  }
  const slider = $('#slider');  // rounds 0..the task's round (the header's count)
  const its = t.rows.round;
  slider.max = Math.max(t.round, its.length ? its[its.length - 1] : 0);
  const following = $('#follow').checked;
  if (following || (full && !keepRound)) slider.value = slider.max;
  showFrame(Number(slider.value), following && !full);
  const sniffEmpty = !$('#sniffer .msg');
  const since = Date.now() - sniffedAt;
  if (full || ($('#sn-follow').checked && since > 1000) || (sniffEmpty && since > 300)) refreshSniffer();
}

/** An unreachable target's reason under the toolbar of its task (cleared when another task is opened):
 * the reach lines of the summary (as `momas run` prints them). */
function showRefusal(t) {
  if (t.status !== 'unreachable' || !t.summary) return;
  const reasons = t.summary.split('\n').filter((l) => /^\s+reach\s/.test(l)).map((l) => l.trim().replace(/^reach\s+/, ''));
  const target = t.target || t.body.target_mm || [];
  $('#sel-message').textContent = `target (${target.join(', ')}) mm is out of reach: ${reasons.join('; ')}`;
}

/** The simulator controls of the shown task (pause / resume, step, pace, stop, delete). */
function renderControls(t) {
  const running = t.state === 'running';
  const paused = Boolean(t.entry.paused);
  const pause = $('#pause');
  pause.disabled = !running;
  pause.textContent = paused ? '▶ Resume' : '❚❚ Pause';
  pause.classList.toggle('active', paused);
  $('#step').disabled = !running || !paused;
  const pace = $('#pace');
  pace.disabled = !running;
  const value = t.entry.pace_rounds_per_s == null ? '' : String(t.entry.pace_rounds_per_s);
  if (document.activeElement !== pace) {
    if (![...pace.options].some((o) => o.value === value)) pace.add(new Option(`${value} rounds/s`, value));
    pace.value = value;
  }
  $('#stop').disabled = !running || Boolean(t.stopping);
  $('#stop').textContent = t.stopping && running ? '■ Stopping…' : '■ Stop';
  $('#delete').disabled = running;
}

/** POST a control of the shown task; its answer (round and controls) is shown at once. Pause and
 * Resume flip their button on the click itself (the server answers later when many tasks run),
 * and flip it back if the server refuses. */
async function control(action, body) {
  const t = tasks.get(selected);
  if (!t) return;
  const before = t.entry;
  if (action === 'pause' || action === 'resume') {
    t.entry = { ...t.entry, paused: action === 'pause' };
    renderControls(t);
  }
  try {
    const answer = await api(`/api/tasks/${t.id}/${action}`, { method: 'POST', ...(body ? { body: JSON.stringify(body) } : {}) });
    if (action === 'stop') t.stopping = true;
    // What the click changed, at once (`held` comes with the live connection, which may be ahead).
    else t.entry = { ...t.entry, paused: answer.paused, pace_rounds_per_s: answer.pace_rounds_per_s };
    if (selected === t.id) { renderControls(t); renderCard(t); }
  } catch (e) {
    if (t.entry.paused !== before.paused) t.entry = { ...t.entry, paused: before.paused };
    if (selected === t.id) { renderControls(t); $('#sel-message').textContent = e.message; }  // under the toolbar clicked
  }
}

async function deleteSelected() {
  const t = tasks.get(selected);
  if (!t) return;
  try {
    await api(`/api/tasks/${t.id}`, { method: 'DELETE' });
    removeTask(t.id);
  } catch (e) {
    $('#sel-message').textContent = e.message;
  }
}

function fmt(v, d = 2) { return v == null ? '–' : Number(v).toFixed(d); }

function renderAgents(t) {
  const body = $('#agents-table tbody');
  const running = t.state === 'running';
  const n = t.rows.round.length;
  if (body.children.length !== t.agents.length) {
    body.innerHTML = '';
    for (const a of t.agents) {
      const tr = document.createElement('tr');
      tr.dataset.agent = a.name;
      tr.innerHTML = `<td class="name">${a.name}</td><td><span class="st"></span></td><td class="pos"></td><td class="move"></td>
        <td class="fobj"></td><td class="won"></td><td><button class="small danger break">break</button></td>`;
      $('.break', tr).addEventListener('click', () => breakPart(a.name));
      body.appendChild(tr);
    }
  }
  t.agents.forEach((a, k) => {
    const tr = body.children[k];
    const st = $('.st', tr);
    st.className = `st ${a.state}`;
    st.textContent = a.state;
    let pos = '–';
    if (n) {
      const i = n - 1;
      pos = a.name === 'base' ? `${fmt(t.rows.base[i][0], 0)}, ${fmt(t.rows.base[i][1], 0)}, ${fmt(t.rows.base[i][2], 1)}`
        : `${fmt(t.rows.joints_deg[i][Number(a.name.slice(5)) - 1], 1)}°`;
    }
    $('.pos', tr).textContent = pos;
    $('.move', tr).textContent = a.last_move || '–';
    $('.fobj', tr).textContent = fmt(a.last_f_obj_mm, 3);
    $('.won', tr).textContent = `${a.won}/${a.proposals}`;
    $('.break', tr).disabled = !running || a.state === 'failed';
  });
}

async function breakPart(part) {
  try {
    await api(`/api/tasks/${selected}/faults`, { method: 'POST', body: JSON.stringify({ part }) });
  } catch (e) {
    $('#sel-message').textContent = e.message;
  }
}

/** The index of the last state kept at or before `round` (states are at their round). */
function rowAt(t, round) {
  const its = t.rows.round;
  let lo = 0, hi = its.length - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (its[mid] <= round) lo = mid; else hi = mid - 1; }
  return lo;
}

/** The unit of a task's base heading on the surfaces (scene.py: deg, or the thesis's plain numbers as rad). */
function headingUnit(t) { return t.body.compat ? 'rad, thesis units' : '°'; }

/** Show the state at the end of `round` (0: the start): the 3-D view, the overlay, the plots' marker.
 * `live`: a live run's newest state (the views draw it at their live rate), not a user's choice. */
function showFrame(round, live = false) {
  const t = tasks.get(selected);
  if (!t) return;
  const n = t.rows.round.length;
  if (!n) { view.show(0); $('#slider-label').textContent = '–'; $('#overlay').textContent = ''; return; }
  const i = rowAt(t, round);
  view.show(i, live);
  const e = t.rows.error_mm[i], q = t.rows.joints_deg[i], b = t.rows.base[i];
  const target = t.rows.target_mm[i] || t.target || [];
  $('#slider-label').textContent = `round ${round} / ${$('#slider').max}`;
  $('#overlay').textContent = `round ${round}\nerror  ${e.toFixed(4)} mm\n` +
    `base   ${b[0].toFixed(1)}, ${b[1].toFixed(1)} mm, θ ${b[2].toFixed(2)} ${headingUnit(t)}\n` +
    `joints ${q.map((v) => v.toFixed(1)).join('  ')} °\ntarget ${target.map((v) => v.toFixed(1)).join(', ')} mm`;
  plots.setMarker(round, live);
}

/** Show the state of `round` (a plot's point: a kept state's round) in the 3-D view. */
function pickRound(round) {
  const t = tasks.get(selected);
  if (!t || !t.rows.round.length) return;
  $('#follow').checked = false;
  stopPlaying();
  $('#slider').value = round;
  showFrame(Number($('#slider').value));
}

function stopPlaying() {
  if (playing) { clearInterval(playing); playing = null; $('#play').textContent = '▶'; }
}

function togglePlay() {
  if (playing) return stopPlaying();
  const slider = $('#slider');
  $('#follow').checked = false;
  if (Number(slider.value) >= Number(slider.max)) slider.value = 0;
  $('#play').textContent = '❚❚';
  const step = Math.max(1, Math.round(Number(slider.max) / 300));
  playing = setInterval(() => {
    const next = Math.min(Number(slider.value) + step, Number(slider.max));
    slider.value = next;
    showFrame(next);
    if (next >= Number(slider.max)) stopPlaying();
  }, 33);
}

// ---- a second run on the plots -------------------------------------------------------------
/** The choices of "compare with": the ended tasks (done) other than the one shown, newest first. */
function fillCompare() {
  const select = $('#compare'), chosen = select.value;
  const others = [...tasks.values()].filter((t) => t.id !== selected && t.state === 'done').reverse();
  const wanted = ['', ...others.map((t) => t.id)];
  if ([...select.options].map((o) => o.value).join() !== wanted.join()) {
    select.length = 1;
    for (const t of others) select.add(new Option(`${taskTitle(t)} · ${t.body.compat ? 'thesis' : 'normal'}`, t.id));
  }
  select.value = wanted.includes(chosen) ? chosen : '';
}

/** Draw the task chosen in "compare with" on the error and joint plots (its states fetched once). */
async function compareWith(id) {
  const other = tasks.get(id);
  if (!other) { plots.setComparison(null); return; }
  try {
    other.compareRows = other.compareRows || await api(`/api/tasks/${id}/trajectory`);
    if ($('#compare').value === id) plots.setComparison(other.compareRows, `#${other.number}`);
  } catch (e) {
    $('#sel-message').textContent = e.message;
  }
}

// ---- sniffer --------------------------------------------------------------------------------
/** The sniffer's window on an ended task's last two rounds. */
function sniffLastRounds(t) {
  sniffAtStart = false;
  const last = Math.max(1, t.round);
  $('#sn-first').value = Math.max(1, last - 1); $('#sn-last').value = last;
}

async function refreshSniffer() {
  const t = tasks.get(selected), file = sniffer.fileName;
  if (!t && !file) return;
  sniffedAt = Date.now();
  let first = Math.max(0, Number($('#sn-first').value) || 1), last = Math.max(first, Number($('#sn-last').value) || first);
  if ($('#sn-follow').checked && !file && t.round) { last = t.round; first = Math.max(1, last - 1); }
  last = Math.min(last, first + 49);
  $('#sn-first').value = first; $('#sn-last').value = last;
  if (file) return sniffer.setWindow(first, last);  // a loaded file: its rounds first..last
  const id = t.id, asked = ++sniffAsked;
  const response = await fetch(`/api/tasks/${id}/sniff.jsonl?first_round=${first}&last_round=${last}`);
  const text = await response.text();
  if (id !== selected || !response.ok || asked !== sniffAsked) return;  // a later window was asked since
  const names = t.agents.length ? t.agents.map((a) => a.name) : ['joint1', 'joint2', 'joint3', 'joint4', 'joint5', 'joint6', 'base'];
  sniffer.showTask(text, names, first, last, `momas-${id}-sniff-rounds-${first}-${last}.jsonl`);
}

function shiftSniffer(delta) {
  const first = Math.max(1, Number($('#sn-first').value) + delta), width = Number($('#sn-last').value) - Number($('#sn-first').value);
  $('#sn-first').value = first; $('#sn-last').value = first + width;
  $('#sn-follow').checked = false;
  refreshSniffer();
}

// ---- start ----------------------------------------------------------------------------------
async function main() {
  const names = await api('/api/robots');
  const geometries = await Promise.all(names.map((r) => api(`/api/robot?name=${encodeURIComponent(r.name)}`)));
  geometries.forEach((g) => { robots[g.name] = g; });
  scenarios = await api('/api/scenarios');
  examples = await api('/api/examples');
  taskSchema = await api('/api/schema/task-body');
  $('#health').classList.add('ok');
  const robotSelect = $('#f-robot');
  for (const r of names) {
    const option = new Option(r.name, r.name, r.name === 'robuter_ulm', r.name === 'robuter_ulm');
    option.title = r.description;
    robotSelect.add(option);
  }
  view = new RobotView($('#scene'), robots.robuter_ulm);
  view.setTask([-330, -630, 1080], emptyRows(), []);
  window.momasView = view;  // for the end-to-end tests: the marker's position, screen points
  plots = new Plots({ error: $('#plot-error'), joints: $('#plot-joints'), base: $('#plot-base') }, pickRound);
  window.momasPlots = plots;  // for the end-to-end tests: the plots' scales
  const form = $('#task-form');
  schemaChoices(form.step_policy, 'step_policy');
  schemaChoices(form.trajectory, 'trajectory');
  schemaChoices(form.robot_backend, 'robot_backend');
  const installed = taskSchema.properties.robot_backend['x-installed'];  // the simulators of this server
  for (const option of form.robot_backend.options) option.disabled = !installed.includes(option.value);
  schemaDefaults();
  form.scenario.addEventListener('change', fillScenario);
  form.robot.addEventListener('change', fillRobot);
  for (const e of examples) {
    const option = new Option(e.name, e.name);
    option.title = e.description;
    form.example.add(option);
  }
  form.example.addEventListener('change', () => {
    const e = examples.find((x) => x.name === form.example.value);
    if (e) fillFromBody(e.body);
  });
  floorMap = new FloorMap($('#floor-map'), addObstacle);
  form.addEventListener('input', drawFloorMap);
  form.addEventListener('change', drawFloorMap);
  $('#beyond').addEventListener('toggle', drawFloorMap);
  $('#clear-obstacles').addEventListener('click', () => { form.obstacles.value = ''; drawFloorMap(); });
  $('#map-tool').addEventListener('change', (e) => { floorMap.tool = e.target.value; });
  $('#close-polygon').addEventListener('click', () => floorMap.closePolygon());
  const thetaUnit = () => { $('#theta-unit').textContent = form.compat.value ? '(thesis units: rad)' : '(deg)'; };
  form.compat.addEventListener('change', thetaUnit);
  thetaUnit();
  fillRobot();
  form.addEventListener('submit', startTask);
  form.addEventListener('invalid', showInvalid, true);
  $('#stop').addEventListener('click', () => control('stop'));
  $('#pause').addEventListener('click', () => control(tasks.get(selected).entry.paused ? 'resume' : 'pause'));
  $('#step').addEventListener('click', () => control('step'));
  $('#pace').addEventListener('change', (e) => control('pace', { rounds_per_s: e.target.value ? Number(e.target.value) : null }));
  $('#delete').addEventListener('click', deleteSelected);
  $('#fig-format').addEventListener('change', () => renderSelected(false));
  $('#compare').addEventListener('change', (e) => compareWith(e.target.value));
  $('#slider').addEventListener('input', (e) => { $('#follow').checked = false; stopPlaying(); showFrame(Number(e.target.value)); });
  $('#play').addEventListener('click', togglePlay);
  $('#reframe').addEventListener('click', () => view.frame());
  for (const idn of ['#sn-first', '#sn-last']) $(idn).addEventListener('change', () => { $('#sn-follow').checked = false; sniffAtStart = false; refreshSniffer(); });
  $('#sn-prev').addEventListener('click', () => shiftSniffer(-1));
  $('#sn-next').addEventListener('click', () => shiftSniffer(1));
  $('#sn-follow').addEventListener('change', refreshSniffer);
  sniffer = new SnifferPanel($('.card.sniffer'), $('#tooltip'));
  sniffer.onUnload = refreshSniffer;
  document.querySelectorAll('.tab[data-page]').forEach((tab) => tab.addEventListener('click', () => {
    document.querySelectorAll('.tab[data-page]').forEach((x) => x.classList.toggle('active', x === tab));
    document.querySelectorAll('.page').forEach((p) => p.classList.toggle('hidden', p.id !== tab.dataset.page));
    if (tab.dataset.page === 'tasks-page') { view.resize(); plots.resize(); }
  }));
  await initSweeps(api);
  // Every task on the server comes with the live connection's first frame (then the page is ready);
  // a task's states are fetched when it is opened.
  live = new LiveStream({
    onFrame,
    onOpen: () => { for (const t of tasks.values()) t.console = []; $('#health').classList.replace('down', 'ok'); },
    onClose: () => { $('#health').classList.replace('ok', 'down'); },
  });
}

main().catch((e) => { $('#health').classList.add('down'); $('#form-error').textContent = e.message; });
