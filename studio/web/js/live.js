import { Studio, navigation, statsLine, showError } from './studio.js';
navigation('live.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));
const log = $('log');
const lines = [];
studio.on('events', (m) => {
  for (const e of m.events) lines.push(JSON.stringify(e));
  while (lines.length > 200) lines.shift();
  log.textContent = lines.join('\n');
  log.scrollTop = log.scrollHeight;
});
function fill(h) {
  $('app').innerHTML = h.apps.filter((a) => a.built).map((a) => `<option ${a.name === h.app ? 'selected' : ''}>${a.name}</option>`).join('');
  $('source').value = h.source || '';
  $('stage').innerHTML = '<option value="">annotated</option>' +
    h.stages.map((s) => `<option ${s === h.stage ? 'selected' : ''}>${s}</option>`).join('');
  $('msg').textContent = `running ${h.app} on ${h.status.source || '(default)'}`;
}
studio.ready.then(fill);
studio.on('hello', fill);
studio.on('status', (m) => { if (m.status.error) showError($('msg'), m.status.error); });
$('switch').onclick = () => studio.command('switch', { app: $('app').value, source: $('source').value })
  .catch((e) => showError($('msg'), e));
$('stage').onchange = () => studio.command('stage', { name: $('stage').value }).catch((e) => showError($('msg'), e));
$('capture').onclick = () => studio.command('capture').then((r) => { $('msg').textContent = `saved ${r.frame}`; })
  .catch((e) => showError($('msg'), e));
