// Settings: the running app's typed options table, drawn from the server's schema, and every
// control the running source reports (camera_controls). An option change is sent at once: a key
// the table marks live is taken by the running app, any other makes the app anew with it (the
// reply says which; a refused value shows the app's own message). A camera control is set on
// the running source as the slider moves (one request in flight, the newest value next). Save
// writes both to one YAML file (`handsight run APP --config FILE`).
import { Studio, navigation, statsLine, showError } from './studio.js';
navigation('settings.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));
const state = { controls: [], lastControl: null };
window.settingsState = state;

function ok(text) { $('msg').className = 'ok'; $('msg').textContent = text; }

function input(row) {
  let el;
  if (row.type === 'bool') {
    el = document.createElement('input'); el.type = 'checkbox'; el.checked = row.current === 'true';
  } else if (row.type === 'choice') {
    el = document.createElement('select');
    for (const c of row.range.split('|')) { const o = document.createElement('option'); o.textContent = c; el.appendChild(o); }
    el.value = row.current;
  } else {
    el = document.createElement('input'); el.value = row.current;
    if (row.type === 'int' || row.type === 'number') { el.type = 'number'; el.step = row.type === 'int' ? '1' : 'any'; }
  }
  el.dataset.key = row.key;
  el.onchange = () => {
    const value = row.type === 'bool' ? (el.checked ? 'true' : 'false') : el.value;
    if (drawing || value === row.current) return;  // redrawing the table blurs the old input: no second request
    $('msg').className = 'stats'; $('msg').textContent = `setting ${row.key} = ${value} …`;
    studio.command('set', { values: { [row.key]: value } })
      .then((r) => {
        ok(r.applied === 'live' ? `${row.key} = ${value}: applied live` : `${row.key} = ${value}: app restarted (${r.app} made anew with it)`);
        draw(r.options);
        loadCamera();
      })
      .catch((e) => { showError($('msg'), e); load(); });
  };
  return el;
}
let drawing = false;
function draw(rows) {
  const body = $('options').querySelector('tbody');
  drawing = true;
  body.innerHTML = '';
  drawing = false;
  for (const row of rows) {
    const tr = document.createElement('tr');
    const cells = [row.key, null, row.range, row.unit, row.live ? 'live' : 'restart', row.doc];
    cells.forEach((c, i) => {
      const td = document.createElement('td');
      if (i === 1) td.appendChild(input(row)); else td.textContent = c;
      if (i === 0 && row.changed) td.style.fontWeight = 'bold';
      if (i === 4) td.className = 'stats';
      tr.appendChild(td);
    });
    body.appendChild(tr);
  }
}
function load() { studio.command('options').then((r) => draw(r.options)).catch((e) => showError($('msg'), e)); }

// ---------------------------------------------------------------- camera controls
const number = (v, step) => (step && step >= 1 ? String(Math.round(v)) : Number(v).toFixed(2));
/** Sends the newest value of a control; a value chosen while one is in flight goes next. */
function sender(ctl, show) {
  let busy = false, next = null;
  const send = (value) => {
    if (busy) { next = value; return; }
    busy = true;
    studio.command('set_camera_control', { name: ctl.name, value })
      .then((r) => {
        ctl.value = r.value;
        state.lastControl = { name: ctl.name, value: r.value };
        if (next === null) show(r.value);  // the slider has moved on: leave it where the person put it
        ok(`${ctl.label} = ${number(r.value, ctl.step)}${ctl.unit ? ' ' + ctl.unit : ''} (live)`);
      })
      .catch((e) => { showError($('msg'), e); if (next === null) show(ctl.value); })
      .finally(() => { busy = false; if (next !== null) { const v = next; next = null; send(v); } });
  };
  return send;
}
function drawCamera(r) {
  state.controls = r.controls;
  $('camera-source').textContent = r.controls.length ? `${r.source || 'the app\u2019s default source'}: ${r.controls.length} controls`
    : `${r.source || 'this source'} reports no controls`;
  const body = $('camera').querySelector('tbody');
  body.innerHTML = '';
  for (const ctl of r.controls) {
    const tr = document.createElement('tr');
    const label = document.createElement('td'); label.textContent = ctl.label;
    const cell = document.createElement('td'), shown = document.createElement('td'), range = document.createElement('td'), reset = document.createElement('td');
    shown.className = 'stats'; range.className = 'stats';
    let el;
    if (ctl.kind === 'toggle') {
      el = document.createElement('input'); el.type = 'checkbox'; el.checked = ctl.value !== 0;
    } else {
      el = document.createElement('input'); el.type = 'range';
      el.min = ctl.min; el.max = ctl.max; el.step = ctl.step || 'any'; el.value = ctl.value;
      range.textContent = `${ctl.min} … ${ctl.max}${ctl.unit ? ' ' + ctl.unit : ''}`;
    }
    el.dataset.control = ctl.name;
    const show = (v) => {
      if (ctl.kind === 'toggle') { el.checked = v !== 0; shown.textContent = v !== 0 ? 'on' : 'off'; } else { el.value = v; shown.textContent = number(v, ctl.step); }
    };
    show(ctl.value);
    const send = sender(ctl, show);
    if (ctl.kind === 'toggle') el.onchange = () => send(el.checked ? 1 : 0);
    else { el.oninput = () => { shown.textContent = number(el.value, ctl.step); send(Number(el.value)); }; }
    const b = document.createElement('button'); b.textContent = 'default'; b.title = `back to ${ctl.default}`;
    b.onclick = () => { show(ctl.default); send(ctl.default); };
    reset.appendChild(b);
    cell.appendChild(el);
    for (const td of [label, cell, shown, range, reset]) tr.appendChild(td);
    body.appendChild(tr);
  }
}
function loadCamera() { studio.command('camera_controls').then(drawCamera).catch((e) => showError($('msg'), e)); }

studio.ready.then(load);
studio.on('hello', () => { load(); loadCamera(); });  // the first hello too: the controls are drawn once
$('save').onclick = () => studio.command('save_settings', { name: $('name').value })
  .then((r) => { const n = Object.keys(r.camera || {}).length; ok(`saved ${r.path} (options: ${r.keys}, camera controls: ${n})`); })
  .catch((e) => showError($('msg'), e));
