// Gestures: the last recognised gesture big, the hand's posture this frame (what the grammar
// reads), and the app's events listed.
import { Studio, navigation, statsLine, showError } from './studio.js';
navigation('gestures.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));
const lines = [];
studio.on('events', (m) => {
  for (const e of m.events) {
    if (e.type === 'pose') $('posture').textContent = e.label;  // the frame's hand posture the grammar reads
    if (e.type === 'warning') $('posture').textContent = e.label;
    if (e.type === 'gesture') { $('gesture').textContent = e.label; $('detail').textContent = `frame ${e.frame}${e.score !== undefined ? ` · score ${e.score.toFixed(3)}` : ''}`; }
    lines.push(JSON.stringify(e));
  }
  while (lines.length > 100) lines.shift();
  $('log').textContent = lines.join('\n');
});
studio.ensureApp('gestures').catch((e) => showError($('msg'), e));
