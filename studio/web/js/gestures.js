// Gestures: the last recognised gesture big, the app's events (joints, grammar state) listed.
import { Studio, navigation, statsLine, showError } from './studio.js';
navigation('gestures.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));
const lines = [];
studio.on('events', (m) => {
  for (const e of m.events) {
    if (e.type === 'gesture') { $('gesture').textContent = e.label; $('detail').textContent = `frame ${e.frame}${e.score !== undefined ? ` · score ${e.score.toFixed(3)}` : ''}`; }
    lines.push(JSON.stringify(e));
  }
  while (lines.length > 100) lines.shift();
  $('log').textContent = lines.join('\n');
});
studio.ensureApp('gestures').catch((e) => showError($('msg'), e));
