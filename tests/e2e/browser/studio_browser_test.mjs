// The studio in a real browser: Debian's chromium (headless) driven by playwright-core against
// `handsight studio` on sim: sources. Each check does what a person at the desk would do on a
// page and reads back what the server and the files say; each page's screenshot is saved.
//   node studio_browser_test.mjs --handsight BIN --chromium BIN --artefacts DIR --work DIR
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';

const args = Object.fromEntries(process.argv.slice(2).reduce((a, v, i, all) => (v.startsWith('--') ? [...a, [v.slice(2), all[i + 1]]] : a), []));
for (const k of ['handsight', 'chromium', 'artefacts', 'work']) if (!args[k]) { console.error(`missing --${k}`); process.exit(2); }
fs.rmSync(args.work, { recursive: true, force: true });
fs.mkdirSync(args.work, { recursive: true });
fs.mkdirSync(args.artefacts, { recursive: true });

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
async function until(what, fn, timeoutMs) {
  const t0 = Date.now();
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() - t0 > timeoutMs) throw new Error(`timed out (${timeoutMs / 1000} s) waiting for ${what}`);
    await sleep(200);
  }
}

// The studio on any free port; it prints its address on stderr.
const studio = spawn(args.handsight, ['studio', '--port', '0', '--app', 'glove', '--source', 'sim:glove?frames=-1', '--out', args.work],
  { stdio: ['ignore', 'ignore', 'pipe'] });
let studioLog = '';
studio.stderr.on('data', (d) => { studioLog += d; });
const exited = new Promise((r) => studio.on('exit', (code, sig) => r(`exit ${code} ${sig}`)));
let base;
try {
  base = await until('the studio to listen', () => (studioLog.match(/http:\/\/127\.0\.0\.1:(\d+)\//) || [])[0], 30000);
} catch (e) { console.error(studioLog); throw e; }

const browser = await chromium.launch({
  executablePath: args.chromium, headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
const pageErrors = [];
page.on('pageerror', (e) => pageErrors.push(String(e)));
async function open(name) {
  await page.goto(`${base}${name}`);
  await page.waitForFunction(() => !window.studio || window.studio.hello, null, { timeout: 20000 });
}
const shot = (name) => page.screenshot({ path: path.join(args.artefacts, `${name}.png`) });

let passed = 0, failed = 0;
async function check(name, fn) {
  const t0 = Date.now();
  try {
    await fn();
    passed++;
    console.log(`ok    ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
  } catch (e) {
    failed++;
    console.log(`FAIL  ${name}: ${e.message}`);
    await shot(`${name}-failed`).catch(() => {});
  }
  if (pageErrors.length) { console.log(`      page errors: ${pageErrors.join(' | ')}`); pageErrors.length = 0; }
}

await check('live_frames_arrive_and_change', async () => {
  await open('live.html');
  await page.waitForFunction(() => window.studio.frames >= 5, null, { timeout: 20000 });
  const differ = await page.evaluate(async () => {
    const [a, b] = await Promise.all(window.studio.recent.map(async (blob) => new Uint8Array(await blob.arrayBuffer())));
    if (a[0] !== 0xff || a[1] !== 0xd8) return 'not JPEG';
    return a.length !== b.length || a.some((v, i) => v !== b[i]);
  });
  if (differ !== true) throw new Error(`consecutive frames ${differ === false ? 'are identical' : differ}`);
  await until('an event in the log', () => page.evaluate(() => document.getElementById('log').textContent.length > 0), 10000);
  await page.waitForFunction(() => document.getElementById('stats').textContent.includes('fps'), null, { timeout: 5000 });
  await shot('live');
});

// Pose events the page receives in `ms` milliseconds.
const poseEvents = (ms) => page.evaluate((ms) => new Promise((resolve) => {
  let n = 0;
  window.studio.on('events', (m) => { n += m.events.filter((e) => e.type === 'pose').length; });
  setTimeout(() => resolve(n), ms);
}), ms);

await check('settings_option_changes_behaviour', async () => {
  await open('settings.html');
  await page.waitForSelector('input[data-key="min_colors"]', { timeout: 10000 });
  await until('the glove to report poses', async () => (await poseEvents(1500)) > 0, 20000);
  // An impossible demand (all 11 colours of a glove that shows fewer): the glove is never "in view".
  await page.fill('input[data-key="min_colors"]', '11');
  await page.dispatchEvent('input[data-key="min_colors"]', 'change');
  await page.waitForFunction(() => document.getElementById('msg').className === 'ok', null, { timeout: 20000 });
  // min_colors is live in the glove's table: the running app takes it, the page says so.
  if (!(await page.textContent('#msg')).includes('applied live')) throw new Error(`min_colors: ${await page.textContent('#msg')}`);
  await sleep(500);  // frames already in flight
  const after = await poseEvents(2500);
  if (after !== 0) throw new Error(`min_colors=11 still gave ${after} pose events`);
  // A value out of range is refused with the table's message and the app keeps running.
  await page.fill('input[data-key="min_colors"]', '1');
  await page.dispatchEvent('input[data-key="min_colors"]', 'change');
  await page.waitForFunction(() => document.getElementById('msg').className === 'error', null, { timeout: 20000 });
  const msg = await page.textContent('#msg');
  if (!/min_colors must be in \[2, /.test(msg)) throw new Error(`the refusal does not give the key's range: ${msg}`);
  await shot('settings');
  await page.fill('input[data-key="min_colors"]', '3');
  await page.dispatchEvent('input[data-key="min_colors"]', 'change');
  await page.waitForFunction(() => document.getElementById('msg').className === 'ok', null, { timeout: 20000 });
  const saved = await page.evaluate(() => window.studio.command('save_settings', { name: 'e2e-settings' }));
  if (!/min_colors: 3/.test(fs.readFileSync(saved.path, 'utf8'))) throw new Error(`${saved.path} lacks min_colors: 3`);
  // A key the glove reads only when it is made: the app restarts with it, and the page says that
  // (last: the restart redraws the table, so no input of it is filled after this).
  await page.fill('input[data-key="background_frames"]', '20');
  await page.dispatchEvent('input[data-key="background_frames"]', 'change');
  await page.waitForFunction(() => document.getElementById('msg').className === 'ok' && document.getElementById('msg').textContent.includes('background_frames'), null, { timeout: 20000 });
  if (!(await page.textContent('#msg')).includes('app restarted')) throw new Error(`background_frames: ${await page.textContent('#msg')}`);
  await page.evaluate(() => window.studio.command('set', { values: { background_frames: null } }));
});

// The mean grey level of the next `n` JPEG frames the page receives (decoded in the page).
const meanOfFrames = (n) => page.evaluate((n) => new Promise((resolve) => {
  const values = [];
  const canvas = document.createElement('canvas'), ctx = canvas.getContext('2d', { willReadFrequently: true });
  const take = async (blob) => {
    if (values.length >= n) return;
    const bmp = await createImageBitmap(blob);
    canvas.width = bmp.width; canvas.height = bmp.height;
    ctx.drawImage(bmp, 0, 0);
    const d = ctx.getImageData(0, 0, canvas.width, canvas.height).data;
    let sum = 0;
    for (let i = 0; i < d.length; i += 4) sum += (d[i] + d[i + 1] + d[i + 2]) / 3;
    values.push(sum / (d.length / 4));
    if (values.length === n) resolve(values.reduce((a, b) => a + b, 0) / n);
  };
  window.studio.on('frame', take);
}), n);

await check('settings_camera_exposure_brightens_frames', async () => {
  await open('settings.html');
  // The simulator reports its camera's controls; the page draws one slider each.
  await page.waitForSelector('input[data-control="exposure"]', { timeout: 10000 });
  for (const c of ['gain', 'white_balance'])
    if (!(await page.locator(`input[data-control="${c}"]`).count())) throw new Error(`no ${c} control on the page`);
  const before = await meanOfFrames(6);
  // A person moves the slider: +3 EV in 30 steps of 0.1 (each sent live as it moves). 8x the
  // light: the mean rises well past the scene's own frame-to-frame changes (its lighting drifts,
  // the glove moves) even where bright parts clip.
  await page.focus('input[data-control="exposure"]');
  for (let i = 0; i < 30; ++i) await page.keyboard.press('ArrowRight');
  await until('the source to hold +3 EV', () => page.evaluate(() => {
    const c = window.settingsState.lastControl;
    return c && c.name === 'exposure' && Math.abs(c.value - 3) < 1e-6;
  }), 10000);
  await sleep(500);  // frames already in flight
  const after = await meanOfFrames(6);
  console.log(`      mean grey ${before.toFixed(1)} -> ${after.toFixed(1)} at +3 EV`);
  if (!(after > before * 1.4)) throw new Error(`exposure +3 EV: mean grey ${before.toFixed(1)} -> ${after.toFixed(1)}`);
  // Saved with the options: the YAML's camera map holds it.
  await page.fill('#name', 'e2e-camera');
  await page.click('#save');
  await page.waitForFunction(() => document.getElementById('msg').textContent.includes('camera controls'), null, { timeout: 10000 });
  const yaml = fs.readFileSync(path.join(args.work, 'e2e-camera.yaml'), 'utf8');
  if (!/camera:\s*\n\s*exposure: 3(\.|\s|$)/m.test(yaml)) throw new Error(`e2e-camera.yaml lacks the camera's exposure:\n${yaml}`);
  await shot('settings-camera');
  // Back to the default, for the checks that follow; the frames darken again.
  await page.click('#camera tr:has(input[data-control="exposure"]) button');
  await until('exposure back at 0', () => page.evaluate(() => window.settingsState.lastControl.value === 0), 10000);
  await sleep(500);
  const reset = await meanOfFrames(6);
  if (!(reset < after * 0.85)) throw new Error(`exposure back at 0 EV: mean grey ${reset.toFixed(1)} (was ${after.toFixed(1)})`);
});

await check('palette_box_saves_patch_colour', async () => {
  await open('palette.html');
  await page.evaluate(() => window.studio.command('set', { values: { min_colors: null } }));  // the default, whatever the settings check left
  // min_colors is live now: restart the glove so the check sees the scene from its start, as a
  // person opening the page on a fresh studio would.
  await page.evaluate(() => window.studio.command('switch', { app: 'glove', source: window.studio.hello.source }));
  await page.click('#start-empty');
  // Where the glove app saw its patches, per frame: the box goes on one of the glove's own patches.
  await page.evaluate(() => {
    window.poseCentroids = {};
    window.studio.on('events', (m) => { for (const e of m.events) if (e.type === 'pose') window.poseCentroids[e.frame] = e.data.centroids.filter(Boolean); });
  });
  await until('the glove to be matched', () => page.evaluate(() => Object.keys(window.poseCentroids).length > 3), 20000);
  await page.click('#freeze');
  await page.waitForFunction(() => window.paletteState.frozen !== false, null, { timeout: 15000 });
  // Find a patch on the frozen frame: the 10x10 cell whose pixels are most uniformly one
  // saturated hue (the hexcone HSV of src/segment/palette.hpp), and its circular mean hue.
  const patch = await page.evaluate(() => {
    const c = document.getElementById('frozen');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const hsv = (i) => {
      const r = d[i], g = d[i + 1], b = d[i + 2], mx = Math.max(r, g, b), mn = Math.min(r, g, b);
      if (mx === mn) return [0, 0, mx / 255];
      let h = mx === r ? (g - b) / (mx - mn) : mx === g ? 2 + (b - r) / (mx - mn) : 4 + (r - g) / (mx - mn);
      h = (h * 60 + 360) % 360;
      return [h, (mx - mn) / mx, mx / 255];
    };
    const S = 10;
    const centroids = window.poseCentroids[window.paletteState.frozen] || [];
    const onGlove = (x, y) => centroids.some(([cx, cy]) => Math.hypot(cx - x - S / 2, cy - y - S / 2) < 20);
    let best = null;
    for (let y = 0; y + S <= c.height; y += 2) for (let x = 0; x + S <= c.width; x += 2) {
      if (!onGlove(x, y)) continue;
      let sx = 0, sy = 0, n = 0;
      for (let j = 0; j < S; j++) for (let k = 0; k < S; k++) {
        const [h, s, v] = hsv(((y + j) * c.width + x + k) * 4);
        if (s < 0.5 || v < 0.35) continue;
        sx += Math.cos(h * Math.PI / 180); sy += Math.sin(h * Math.PI / 180); n++;
      }
      if (n < S * S) continue;
      const r = Math.hypot(sx, sy) / n;  // 1 = one hue everywhere in the cell
      if (!best || r > best.r) best = { x, y, r, hue: (Math.atan2(sy, sx) * 180 / Math.PI + 360) % 360 };
    }
    if (!best) return null;
    const b = c.getBoundingClientRect();
    return { ...best, size: S, scale: b.width / c.width, left: b.left, top: b.top };
  });
  if (!patch) throw new Error('no uniformly coloured glove patch on the frozen frame (no pose event for it?)');
  await page.fill('#name', 'e2e_patch');
  const at = (x, y) => [patch.left + x * patch.scale, patch.top + y * patch.scale];
  await page.mouse.move(...at(patch.x, patch.y));
  await page.mouse.down();
  await page.mouse.move(...at(patch.x + patch.size / 2, patch.y + patch.size / 2), { steps: 4 });
  await page.mouse.move(...at(patch.x + patch.size, patch.y + patch.size), { steps: 4 });
  await page.mouse.up();
  const sample = await until('the box to be measured', () => page.evaluate(() => window.paletteState.lastSample || (document.getElementById('msg').className === 'error' && document.getElementById('msg').textContent)), 10000);
  if (typeof sample === 'string') throw new Error(`box at ${patch.x},${patch.y}: ${sample}`);
  const dh = Math.abs(((sample.color.hue_mean - patch.hue + 540) % 360) - 180);
  if (dh > 6) throw new Error(`palette hue ${sample.color.hue_mean.toFixed(1)} vs patch ${patch.hue.toFixed(1)}`);
  await page.fill('#save-name', 'e2e_palette');
  await page.click('#save');
  const saved = await until('the palette to be saved', () => page.evaluate(() => window.paletteState.saved), 10000);
  const text = fs.readFileSync(saved.path, 'utf8');
  const m = text.match(/name:\s*e2e_patch,\s*hue_mean:\s*([-\d.e+]+)/);
  if (!m) throw new Error(`${saved.path} has no e2e_patch colour:\n${text}`);
  const dfile = Math.abs(((Number(m[1]) - patch.hue + 540) % 360) - 180);
  if (dfile > 6) throw new Error(`saved hue ${m[1]} vs patch ${patch.hue.toFixed(1)}`);
  await page.waitForFunction(() => document.getElementById('preview').complete, null, { timeout: 5000 });
  await shot('palette');
});

await check('library_arrows_change_pose_and_capture_writes_entry', async () => {
  await open('library.html');
  await page.evaluate(() => window.studio.command('set', { values: { min_colors: null } }));
  await page.waitForFunction(() => window.libraryState.pose !== '', null, { timeout: 15000 });
  const first = await page.evaluate(() => window.libraryState.pose);
  const canvasBefore = await page.locator('#hand canvas').screenshot();
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  const second = await page.evaluate(() => window.libraryState.pose);
  if (second === first) throw new Error(`the pose stayed ${first}`);
  if ((await page.textContent('#pose')) !== second) throw new Error('the page does not show the new pose name');
  const canvasAfter = await page.locator('#hand canvas').screenshot();
  if (canvasBefore.equals(canvasAfter)) throw new Error('the 3-D hand did not change');
  await until('the glove to be matched', () => page.evaluate(() => document.getElementById('matched').textContent.length > 0), 20000);
  await page.fill('#library', 'e2e_library');
  await page.click('#capture');
  const cap = await until('the capture', () => page.evaluate(() => window.libraryState.lastCapture || (document.getElementById('msg').className === 'error' && document.getElementById('msg').textContent)), 10000);
  if (typeof cap === 'string') throw new Error(cap);
  const text = fs.readFileSync(cap.path, 'utf8');
  if (cap.entries !== 1 || !text.includes(second)) throw new Error(`${cap.path}: ${cap.entries} entries, pose ${second} ${text.includes(second) ? '' : 'missing'}`);
  await shot('library');
});

await check('graph_node_follows_simulated_drag', async () => {
  await open('graph.html');
  // Watch every layout: a node under the touching finger, far from where it started, is a node
  // the finger is dragging (the desk grabs within graph_grab_px = 40 px of the touch).
  await page.evaluate(() => {
    window.followed = null;
    window.studio.on('events', () => {
      const s = window.graphState;
      if (window.followed || !s.touching || !s.finger || s.drags < 1) return;
      for (const [id, b] of Object.entries(s.nodes)) {
        const a = s.first[id];
        if (!a) continue;
        const toFinger = Math.hypot(b[0] - s.finger[0], b[1] - s.finger[1]), moved = Math.hypot(b[0] - a[0], b[1] - a[1]);
        if (toFinger < 45 && moved > 100) window.followed = { id, a, b, finger: s.finger, toFinger, moved };
      }
    });
  });
  const drag = await until('the drag demo to start', () => page.evaluate(() => window.graphState.drag), 60000);
  const f = await until('a node to follow the finger', () => page.evaluate(() => window.followed), 60000);
  console.log(`      node ${f.id}: (${f.a.map(Math.round)}) -> (${f.b.map(Math.round)}), ${f.toFinger.toFixed(0)} px from the touching finger; the drag goes ${drag.from.map(Math.round)} -> ${drag.to.map(Math.round)}`);
  await sleep(1500);
  await shot('graph');
});

await check('avatar_skeleton_live_and_bvh_take', async () => {
  await open('avatar.html');
  await until('the skeleton to be drawn', () => page.evaluate(() => window.avatarState.frames > 5), 30000);
  await page.click('#record');
  await page.waitForFunction(() => document.getElementById('record').textContent.startsWith('Stop'), null, { timeout: 20000 });
  await until('frames of the take', async () => { const n = await page.evaluate(() => window.avatarState.frames); await sleep(1500); return (await page.evaluate(() => window.avatarState.frames)) > n + 10; }, 20000);
  await page.click('#record');
  const rec = await until('the BVH file', () => page.evaluate(() => window.avatarState.recorded), 20000);
  const bvh = fs.readFileSync(rec.bvh, 'utf8');
  if (!bvh.startsWith('HIERARCHY') || !/Frames:\s*[1-9]/.test(bvh)) throw new Error(`${rec.bvh} is no BVH with frames`);
  await page.waitForFunction(() => document.getElementById('record').textContent.startsWith('Start'), null, { timeout: 20000 });
  await shot('avatar');
});

await check('stereo_wizard_captures_views_and_calibrates', async () => {
  await open('stereo.html');
  await page.waitForFunction(() => window.studio.hello.app === 'view' && window.studio.hello.source.includes('chessboard'), null, { timeout: 30000 });
  const n = await page.evaluate(() => window.studio.frames);
  await page.waitForFunction((n) => window.studio.frames > n + 3, n, { timeout: 20000 });
  await until('8 chessboard pairs', async () => {
    await page.click('#capture');
    await sleep(700);
    return (await page.evaluate(() => window.stereoState.pairs)) >= 8;
  }, 40000);
  await page.click('#calibrate');
  const r = await until('the calibration', () => page.evaluate(() => window.stereoState.report || (document.getElementById('msg').className === 'error' && document.getElementById('msg').textContent)), 60000);
  if (typeof r === 'string') throw new Error(r);
  console.log(`      ${r.pairs_used}/${r.pairs_total} pairs: RMS ${r.stereo_rms_px.toFixed(3)} px, epipolar ${r.epipolar_error_px.toFixed(3)} px, baseline ${r.baseline_mm.toFixed(1)} mm`);
  if (!(r.stereo_rms_px < 1.0) || !(r.epipolar_error_px < 1.0)) throw new Error('the simulator rig should calibrate below 1 px');
  if (!fs.existsSync(r.path)) throw new Error(`no ${r.path}`);
  // Matcher tuning on the rig just calibrated: a disparity picture; a bad range is refused.
  await page.click('#match');
  const d = await until('a disparity picture', () => page.evaluate(() => window.stereoState.disparity), 20000);
  if (d.rectified_with !== 'studio' || !(d.valid_fraction > 0.2)) throw new Error(`disparity: ${JSON.stringify({ ...d, jpeg: undefined })}`);
  await page.fill('#d-num_disparities', '100');
  await page.dispatchEvent('#d-num_disparities', 'change');
  await page.waitForFunction(() => document.getElementById('d-info').className === 'error', null, { timeout: 10000 });
  await page.fill('#d-num_disparities', '64');
  await page.dispatchEvent('#d-num_disparities', 'change');
  await page.waitForFunction(() => document.getElementById('d-info').className === 'stats', null, { timeout: 10000 });
  // Saved into the rig file the wizard wrote: its disparity map holds the tuned range.
  await page.fill('#d-block_size', '7');
  await page.click('#d-save');
  const saved = await until('the saved matcher', () => page.evaluate(() => window.stereoState.saved), 10000);
  if (saved.path !== r.path || saved.disparity.num_disparities !== 64 || saved.disparity.block_size !== 7) throw new Error(`saved: ${JSON.stringify(saved)}`);
  const rigText = fs.readFileSync(r.path, 'utf8');
  if (!/disparity:[\s\S]*num_disparities: 64/.test(rigText) || !/M1:/.test(rigText)) throw new Error(`${r.path} lacks the tuned matcher or the rig`);
  await shot('stereo');
});

await check('screen_calibration_runs_from_the_page', async () => {
  await open('screen.html');
  await page.fill('#screen-source', 'sim:desk?circles=1');
  await page.fill('#screen-name', 'browser-screen');
  await page.click('#run-screen');
  const r = await until('the screen calibration', () => page.evaluate(() => window.screenState.screen || window.screenState.error), 120000);
  if (typeof r === 'string') throw new Error(r);
  const steps = await page.evaluate(() => window.screenState.progress.filter((p) => p.kind === 'screen').length);
  console.log(`      ${r.found}/${r.circles.length} circles, residual ${r.residual_px.toFixed(3)} px, plane RMS ${r.plane_rms_mm.toFixed(3)} mm, ${steps} progress steps`);
  if (steps !== 10) throw new Error(`expected 10 progress steps (background + 9 circles), got ${steps}`);
  if (!(r.found >= 8) || !(r.residual_px < 1.5)) throw new Error(`screen calibration: ${JSON.stringify(r)}`);
  if (r.path !== path.join(args.work, 'browser-screen.yml') || !fs.existsSync(r.path)) throw new Error(`no ${r.path}`);
  if (!/residual/.test(fs.readFileSync(r.path, 'utf8'))) throw new Error(`${r.path} holds no residual`);
  if (!(await page.textContent('#msg')).includes('residual')) throw new Error('the page does not show the residual');
  await shot('screen-calibration');
});

await check('screen_calibration_cancel_from_the_page', async () => {
  await open('screen.html');
  // 60 frames per circle: long enough to press Cancel while it runs.
  await page.fill('#screen-source', 'sim:desk?circles=1&circle_frames=60');
  await page.fill('#screen-name', 'browser-cancelled');
  await page.click('#run-screen');
  await until('the first progress step', () => page.evaluate(() => window.screenState.progress.length > 0), 60000);
  await page.click('#cancel');
  const r = await until('the cancelled reply', () => page.evaluate(() => window.screenState.cancelled || window.screenState.screen || window.screenState.error), 60000);
  if (typeof r === 'string') throw new Error(r);
  if (r.status !== 'cancelled') throw new Error(`the calibration was not cancelled: ${JSON.stringify(r).slice(0, 200)}`);
  if (!(await page.textContent('#msg')).includes('cancelled')) throw new Error('the page does not say it was cancelled');
  if (fs.existsSync(path.join(args.work, 'browser-cancelled.yml'))) throw new Error('a cancelled calibration wrote its file');
  await page.fill('#screen-source', 'sim:desk?circles=1');
});

await check('corner_calibration_runs_from_the_page', async () => {
  await open('screen.html');
  await page.fill('#corners-source', 'sim:board');
  await page.fill('#corners-name', 'browser-corners');
  await page.click('#run-corners');
  const r = await until('the corner calibration', () => page.evaluate(() => window.screenState.corners || window.screenState.error), 60000);
  if (typeof r === 'string') throw new Error(r);
  const marked = await page.evaluate(() => window.screenState.progress.filter((p) => p.kind === 'corners' && p.marked).length);
  console.log(`      ${r.marks.length} corners (${marked} marked), homography corner error ${r.residual_px.toFixed(4)} px`);
  if (marked !== 4 || r.marks.length !== 4 || !(r.residual_px < 0.5)) throw new Error(`corner calibration: ${JSON.stringify(r)}`);
  if (r.path !== path.join(args.work, 'browser-corners.yml') || !fs.existsSync(r.path)) throw new Error(`no ${r.path}`);
  if (!/handsight.board_corners/.test(fs.readFileSync(r.path, 'utf8'))) throw new Error(`${r.path} is no corner calibration`);
  // A source that is no board: a clear error on the page, the studio keeps running.
  await page.fill('#corners-source', 'sim:nothing');
  await page.click('#run-corners');
  await page.waitForFunction(() => document.getElementById('msg').className === 'error', null, { timeout: 20000 });
  await page.fill('#corners-source', 'sim:board');
  await page.click('#run-corners');
  await until('the corner calibration again', () => page.evaluate(() => window.screenState.corners), 60000);
  await shot('corners-calibration');
});

for (const [name, app, wait] of [['gestures', 'gestures', 3000], ['screen', '', 500], ['index', '', 500]])
  await check(`page_${name}_shows`, async () => {
    await open(`${name === 'index' ? '' : name + '.html'}`);
    if (app) {
      // The page switches the studio to its app; frames of that app follow.
      await page.waitForFunction((app) => window.studio.hello.app === app, app, { timeout: 30000 });
      const n = await page.evaluate(() => window.studio.frames);
      await page.waitForFunction((n) => window.studio.frames > n + 3, n, { timeout: 20000 });
      const msg = await page.textContent('#msg');
      if (/error|unknown|failed/i.test(msg)) throw new Error(msg);
    }
    await sleep(wait);
    if (name === 'index' && (await page.locator('a[href]').count()) < 10) throw new Error('the index links fewer than 10 pages');
    await shot(name);
  });

await browser.close();
const alive = studio.exitCode === null;
studio.kill('SIGTERM');
console.log(await Promise.race([exited, sleep(5000).then(() => 'did not stop')]));
if (!alive) { failed++; console.log('FAIL  the studio died during the run'); }
console.log(`screenshots in ${args.artefacts}`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
