// Settings: the running app's typed options table, drawn from the server's schema; a change is
// sent at once (the app is made anew with it; a refused value shows the app's own message).
import { Studio, navigation, statsLine, showError } from './studio.js';
navigation('settings.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));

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
      .then((r) => { $('msg').className = 'ok'; $('msg').textContent = `${row.key} = ${value}: ${r.app} restarted with it`; draw(r.options); })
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
    const cells = [row.key, null, row.range, row.unit, row.doc];
    cells.forEach((c, i) => {
      const td = document.createElement('td');
      if (i === 1) td.appendChild(input(row)); else td.textContent = c;
      if (i === 0 && row.changed) td.style.fontWeight = 'bold';
      tr.appendChild(td);
    });
    body.appendChild(tr);
  }
}
function load() { studio.command('options').then((r) => draw(r.options)).catch((e) => showError($('msg'), e)); }
studio.ready.then(load);
studio.on('hello', load);
$('save').onclick = () => studio.command('save_settings', { name: $('name').value })
  .then((r) => { $('msg').className = 'ok'; $('msg').textContent = `saved ${r.path}`; })
  .catch((e) => showError($('msg'), e));
