import { Studio, navigation } from './studio.js';
navigation('index.html');
const studio = new Studio();
studio.ready.then((h) => {
  document.getElementById('running').textContent =
    `running: ${h.app} on ${h.status.source || h.source || '(default source)'} · saves to ${h.out_dir}`;
});
