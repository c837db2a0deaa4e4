// Stereo: the chessboard rig of the simulator through the view app; Capture saves the pair.
import { Studio, navigation, statsLine, showError } from './studio.js';
navigation('stereo.html');
const studio = new Studio();
const $ = (id) => document.getElementById(id);
studio.showFrames($('frame'));
statsLine(studio, $('stats'));
let views = 0;
studio.on('events', (m) => { $('log').textContent = m.events.map((e) => JSON.stringify(e)).join('\n'); });
$('capture').onclick = () => studio.command('capture').then((r) => { views++; $('views').textContent = views; $('msg').textContent = `saved ${r.frame}`; })
  .catch((e) => showError($('msg'), e));
studio.ensureApp('view', 'sim:chessboard?stereo=1').catch((e) => showError($('msg'), e));
