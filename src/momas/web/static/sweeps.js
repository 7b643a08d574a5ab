// The sweep page: a form made from GET /api/sweeps/options (the options of `momas sweep`), every
// sweep of the server (those of earlier servers too) with its progress through the runs and the
// report, Cancel, and the report and figures of the one selected.

const $ = (sel, root = document) => root.querySelector(sel);
const ACTIVE = ['running', 'reporting'];
let api, options = [], selected = null;
const sweeps = new Map();  // id -> its card

/** The form: a select for a single choice, a checkbox per value for a list of choices, a text field for numbers. */
function buildForm(form) {
  for (const o of options) {
    const row = document.createElement('div');
    row.className = 'row';
    row.title = `${o.option}: ${o.help}`;
    const label = document.createElement('span');
    label.className = 'lbl';
    label.textContent = `${o.title} (${o.option})`;
    row.appendChild(label);
    if (o.choices && o.many) {
      const checks = document.createElement('div');
      checks.className = 'checks';
      checks.dataset.choice = o.name;
      o.choices.forEach((value, k) => {
        const check = document.createElement('label');
        check.className = 'check';
        check.innerHTML = '<input type="checkbox"> <span></span>';
        $('input', check).value = String(value);
        $('input', check).checked = o.default.includes(value);
        $('span', check).textContent = o.labels[k];
        checks.appendChild(check);
      });
      row.appendChild(checks);
    } else if (o.choices) {
      const select = document.createElement('select');
      select.dataset.choice = o.name;
      select.setAttribute('aria-label', label.textContent);
      o.choices.forEach((value, k) => select.add(new Option(o.labels[k], value ?? '', value === o.default, value === o.default)));
      row.appendChild(select);
    } else {
      const input = document.createElement('input');
      input.dataset.choice = o.name;
      input.setAttribute('aria-label', label.textContent);
      input.value = o.default.join(',');
      input.placeholder = 'e.g. 1,5,10';
      row.appendChild(input);
    }
    form.appendChild(row);
  }
  form.appendChild(varyRow());
  form.addEventListener('input', showCount);
  showCount();
}

/** The row of `vary` (momas sweep --vary): task fields and their values as JSON, e.g. {"step_policy": ["fixed", "exact"]}. */
function varyRow() {
  const row = document.createElement('div');
  row.className = 'row';
  row.title = '--vary: also run every value of these task fields (the runs: their product); docs/thesis.md, Sweeping any task field';
  row.innerHTML = '<span class="lbl">varied fields (--vary)</span><input id="sweep-vary" class="mono">';
  $('input', row).setAttribute('aria-label', 'varied fields (--vary), as JSON');
  $('input', row).placeholder = '{"step_policy": ["fixed", "exact"], "tolerance_mm": [1, 0.1]}';
  return row;
}

/** The varied fields typed in the form ({} when none; undefined when the text is not a JSON object). */
function vary() {
  const text = $('#sweep-vary').value.trim();
  if (!text) return {};
  try {
    const value = JSON.parse(text);
    return value && typeof value === 'object' && !Array.isArray(value) ? value : undefined;
  } catch { return undefined; }
}

/** The body of POST /api/sweeps from the form (numbers as numbers; null: the default). */
function body() {
  const out = {};
  for (const o of options) {
    const el = $(`[data-choice=${o.name}]`);
    if (o.choices && o.many) {
      const values = [...el.querySelectorAll('input:checked')].map((i) => i.value);
      out[o.name] = values.map((v) => (typeof o.choices[0] === 'number' ? Number(v) : v));
    } else if (o.choices) out[o.name] = el.value || null;
    else out[o.name] = el.value.split(',').map((v) => v.trim()).filter((v) => v).map(Number);
  }
  const varied = vary();
  if (varied === undefined || Object.keys(varied).length) out.vary = varied ?? $('#sweep-vary').value;  // text: the server's 422
  if (varied?.scenario) delete out.scenarios;  // the axis varied replaces its own option, as in momas sweep
  if (varied?.steps) delete out.steps_set;
  return out;
}

/** "2 scenarios × 3 fault cases × 27 step triples = 162 runs" under the form. */
function showCount() {
  const b = body(), varied = Object.entries(vary() ?? {}).filter(([, v]) => Array.isArray(v));
  const own = Object.fromEntries(varied), others = varied.filter(([name]) => !['scenario', 'steps'].includes(name));
  const scenarios = own.scenario?.length ?? b.scenarios.length;
  const triples = own.steps?.length ?? new Set(b.steps_set).size ** 3;  // a repeated value counts once, as in momas sweep
  const product = others.reduce((n, [, v]) => n * v.length, 1);
  $('#sweep-runs').textContent = `${scenarios} scenarios × ${b.faults.length} fault cases × ${triples} step triples`
    + others.map(([name, v]) => ` × ${v.length} ${name}`).join('') + ` = ${scenarios * b.faults.length * triples * product} runs`;
}

async function start() {
  $('#sweep-error').textContent = '';
  try {
    const { id } = await api('/api/sweeps', { method: 'POST', body: JSON.stringify(body()) });
    selected = id;
    await poll(id);
  } catch (e) { $('#sweep-error').textContent = e.message; }
}

function summary(o) {
  const parts = [o.compat ? `${o.compat} mode` : 'normal mode'];
  if (o.scenarios) parts.push(`scenarios ${o.scenarios.join(',')}`);
  if (o.faults) parts.push(`faults ${o.faults.join(',')}`);
  if (o.steps_set) parts.push(`steps ${o.steps_set.join(',')}`);
  if (o.step_policy) parts.push(`policy ${o.step_policy}`);
  for (const [name, values] of Object.entries(o.vary ?? {})) parts.push(`${name} ${values.map((v) => JSON.stringify(v)).join(',')}`);
  return parts.join(' · ');
}

function card(id) {
  let c = sweeps.get(id);
  if (c) return c;
  c = document.createElement('div');
  c.className = 'sweep-card';
  c.dataset.sweep = id;
  c.innerHTML = `<div class="head"><span class="name mono"></span><span class="state"></span>
    <button class="small danger cancel">Cancel</button></div>
    <div class="line options"></div>
    <div class="lbl">runs</div><div class="progress"><div class="runs-bar"></div></div>
    <div class="lbl">report</div><div class="progress"><div class="report-bar"></div></div>
    <div class="line counts mono"></div>`;
  $('.name', c).textContent = id;
  $('.cancel', c).addEventListener('click', async (e) => {
    e.stopPropagation();
    e.target.disabled = true;
    try { await api(`/api/sweeps/${id}/cancel`, { method: 'POST' }); } catch (err) { $('#sweep-error').textContent = err.message; }
    poll(id);
  });
  c.addEventListener('click', () => { selected = id; poll(id); });
  sweeps.set(id, c);
  $('#sweep-list').prepend(c);  // newest first
  return c;
}

function show(s) {
  const c = card(s.id), r = s.report_progress;
  c.dataset.state = s.state;
  $('.state', c).textContent = s.state;
  $('.state', c).className = `state ${s.state}`;
  $('.options', c).textContent = summary(s.options);
  $('.runs-bar', c).style.width = `${s.total ? (100 * s.done) / s.total : 0}%`;
  $('.report-bar', c).style.width = `${r.steps ? (100 * r.step) / r.steps : 0}%`;
  const runs = s.total ? `${s.done} / ${s.total} runs` : 'starting…';
  const report = r.stage ? ` · report ${r.step} / ${r.steps}${r.stage === 'done' ? '' : `: ${r.stage}`}`
    : (s.state === 'running' ? ' · report after the runs' : '');
  $('.counts', c).textContent = runs + report + (s.error ? ` · ${s.error}` : '');
  $('.cancel', c).classList.toggle('hidden', !ACTIVE.includes(s.state));
  $('.cancel', c).disabled = !ACTIVE.includes(s.state);
  for (const other of sweeps.values()) other.classList.toggle('selected', other.dataset.sweep === selected);
  $('#sweep-start').disabled = [...sweeps.values()].some((x) => ACTIVE.includes(x.dataset.state));
  if (s.id === selected) showResults(s);
}

/** The report link and the figures of the selected sweep (images load when the tab shows them). */
function showResults(s) {
  $('#sweep-report').innerHTML = s.report
    ? `<a class="button" target="_blank" href="/api/sweeps/${s.id}/report.html">open the report of ${s.id}</a>` : '';
  const figs = $('#sweep-figures');
  if (figs.dataset.sweep === s.id && figs.children.length === s.figures.length) return;
  figs.dataset.sweep = s.id;
  figs.innerHTML = '';
  for (const name of s.figures) {
    const fig = document.createElement('figure');
    fig.innerHTML = '<a target="_blank"><img alt="" loading="lazy"></a><figcaption><span></span> · ' +
      '<a class="png" download>PNG</a> · <a class="svg" download>SVG</a></figcaption>';
    const url = `/api/sweeps/${s.id}/figures/${encodeURIComponent(name)}`, title = name.replace(/\.\w+$/, '');
    $('a', fig).href = $('img', fig).src = $('a.png', fig).href = url;
    $('a.svg', fig).href = url.replace(/\.png$/, '.svg');  // momas report writes each figure as both
    $('img', fig).alt = `figure ${title.replace(/[_-]+/g, ' ')} of sweep ${s.id}`;
    $('a.png', fig).setAttribute('aria-label', `${title} as PNG`);
    $('a.svg', fig).setAttribute('aria-label', `${title} as SVG`);
    $('figcaption span', fig).textContent = name;
    figs.appendChild(fig);
  }
}

async function poll(id) {
  const s = await api(`/api/sweeps/${id}`);
  show(s);
  if (ACTIVE.includes(s.state) && !sweeps.get(id).dataset.polling) {
    sweeps.get(id).dataset.polling = 'yes';
    setTimeout(() => { delete sweeps.get(id).dataset.polling; poll(id); }, 1000);
  }
}

/** Make the form, list the server's sweeps (the newest selected), wire Start. */
export async function initSweeps(apiCall) {
  api = apiCall;
  options = await api('/api/sweeps/options');
  buildForm($('#sweep-form'));
  $('#sweep-start').addEventListener('click', start);
  const all = await api('/api/sweeps');
  if (all.length) selected = all[all.length - 1].id;
  for (const s of all) {
    show(s);
    if (ACTIVE.includes(s.state)) poll(s.id);
  }
}
