// End-to-end test of the built page (dist/) in headless Chromium.
//
//   node tests/e2e/e2e.mjs http://127.0.0.1:PORT/ [--screenshot docs/screenshot.png] [--measure out.json]
//
// Fails (exit 1) on any console error, page error, failed request, or request
// for anything but the page's own files. scripts/e2e.sh builds, serves and
// runs this.
import { chromium } from 'playwright-core';
import { writeFileSync, readFileSync, mkdtempSync, existsSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { gzipSync } from 'node:zlib';
import { execFileSync } from 'node:child_process';

const args = process.argv.slice(2);
const BASE = args.find((a) => a.startsWith('http')) || 'http://127.0.0.1:8765/';
const opt = (name) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : undefined;
};
const SHOT = opt('--screenshot');
const MEASURE = opt('--measure');
const ORIGIN = new URL(BASE).origin;
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
// The CLI that reads the page's downloads back (scripts/e2e.sh builds it).
const QUADLAB = process.env.QUADLAB_BIN
  || ['release', 'debug'].map((p) => join(process.env.CARGO_TARGET_DIR || 'target', p, 'quadlab')).find((p) => existsSync(p));

const problems = [];
const notes = [];
let checks = 0;
function check(cond, what) {
  checks++;
  if (!cond) {
    problems.push(what);
    console.log(`  FAIL ${what}`);
  } else {
    console.log(`  ok   ${what}`);
  }
}

// Playwright gives the browser a fresh temporary profile (--user-data-dir).
const browser = await chromium.launch({
  executablePath: CHROMIUM,
  headless: true,
  args: [
    '--no-sandbox',
    '--enable-unsafe-swiftshader',
    '--disable-background-networking',
    '--disable-component-update',
    '--disable-sync',
    '--no-first-run',
    '--disable-quic',
  ],
});

/** A fresh context (empty storage), watched for errors and foreign requests. */
async function newPage(label, context) {
  const ctx = context || (await browser.newContext({ viewport: { width: 1280, height: 800 } }));
  const page = await ctx.newPage();
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`[${label}] console error: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`[${label}] page error: ${e.message}`));
  page.on('request', (r) => {
    const u = r.url();
    if (u.startsWith('data:') || u.startsWith('blob:')) return;
    if (!u.startsWith(ORIGIN + '/')) problems.push(`[${label}] request for a foreign resource: ${u}`);
  });
  page.on('requestfailed', (r) => problems.push(`[${label}] request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => {
    if (r.status() >= 400) problems.push(`[${label}] HTTP ${r.status()} for ${r.url()}`);
  });
  return { ctx, page };
}

/** Wait until window.quadlab exists and `frames` frames were drawn. */
async function ready(page, frames = 5) {
  await page.waitForFunction(
    (n) => window.quadlab && JSON.parse(window.quadlab.status()).frames >= n,
    frames,
    { timeout: 60000, polling: 100 },
  );
}

const status = (page) => page.evaluate(() => JSON.parse(window.quadlab.status()));
// Whether one of the page's recent notices (the current one or those it
// replaced) satisfies `pred`: a later notice does not hide an earlier one.
const saw = (s, pred) => (s.recent_notices || []).some(pred);
const params = (page) => page.evaluate(() => JSON.parse(window.quadlab.params()));

/** Pixel statistics of a PNG over a rectangle (CSS px), decoded in a blank page. */
async function pixelStats(png, rect) {
  const { page } = await newPage('pixels');
  const b64 = png.toString('base64');
  const out = await page.evaluate(
    async ({ b64, rect }) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const bmp = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
      const c = new OffscreenCanvas(bmp.width, bmp.height);
      const g = c.getContext('2d');
      g.drawImage(bmp, 0, 0);
      const [x, y, w, h] = rect.map(Math.round);
      const d = g.getImageData(x, y, w, h).data;
      const n = w * h;
      let sum = [0, 0, 0], sum2 = [0, 0, 0];
      const colors = new Set();
      const bg = [28, 32, 40];
      let notBg = 0, warm = 0;
      for (let i = 0; i < d.length; i += 4) {
        for (let k = 0; k < 3; k++) {
          sum[k] += d[i + k];
          sum2[k] += d[i + k] * d[i + k];
        }
        colors.add((d[i] >> 3) << 10 | (d[i + 1] >> 3) << 5 | (d[i + 2] >> 3));
        if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 30) notBg++;
        if (d[i] > 150 && d[i] > d[i + 2] + 60) warm++;
      }
      const std = sum.map((s, k) => Math.sqrt(sum2[k] / n - (s / n) ** 2));
      return { n, std, colors: colors.size, notBgFrac: notBg / n, warm };
    },
    { b64, rect },
  );
  await page.context().close();
  return out;
}

let diagMs = null;
try {
  // 1. The page loads, the UI and the 3D view render.
  console.log('page renders');
  const t0 = Date.now();
  const { ctx: ctx1, page } = await newPage('main');
  await page.goto(BASE, { waitUntil: 'load' });
  await ready(page, 10);
  const firstFrame = await page.evaluate(() => JSON.parse(window.quadlab.status()).first_frame_ms);
  notes.push(`time to first frame: ${firstFrame} ms after navigation start (wall ${Date.now() - t0} ms incl. launch)`);
  const st = await status(page);
  check(st.running === true && st.t > 0, `the flight runs (t = ${st.t})`);
  check(Array.isArray(st.view3d) && st.view3d[2] > 200 && st.view3d[3] > 150, `the 3D view has a size (${st.view3d})`);
  await page.waitForTimeout(500);
  const shot = await page.screenshot();
  const v = await pixelStats(shot, st.view3d);
  check(v.notBgFrac > 0.3 && v.colors > 30, `3D view drew the scene (${(v.notBgFrac * 100).toFixed(0)} % not background, ${v.colors} colours)`);
  check(v.warm > 20, `3D view shows the vehicle's warm colours (${v.warm} px)`);
  const ui = await pixelStats(shot, [0, 0, 1280, 40]);
  check(ui.std.some((s) => s > 10) && ui.colors > 5, `the top bar drew widgets (${ui.colors} colours)`);

  // 2. set_params: bad JSON throws the CLI's message and keeps the model.
  console.log('set_params');
  const before = await page.evaluate(() => window.quadlab.params());
  const bad = await page.evaluate(() => {
    try {
      window.quadlab.set_params('{"mass": -1, "arm": 0.2, "k": 3e-6, "b": 1e-7, "inertia": [0.01, 0.01, 0.02]}');
      return null;
    } catch (e) {
      return { isError: e instanceof Error, message: e.message };
    }
  });
  check(bad && bad.isError && bad.message === "params: key 'mass': must be finite and > 0, found -1",
    `bad parameters throw the CLI's message (${bad && bad.message})`);
  const syntax = await page.evaluate(() => {
    try { window.quadlab.set_params('{"mass": '); return null; } catch (e) { return e.message; }
  });
  check(syntax && /^params:1:\d+: invalid JSON/.test(syntax), `invalid JSON throws with line and column (${syntax})`);
  check((await page.evaluate(() => window.quadlab.params())) === before, 'the model is kept after a bad load');
  const mod = JSON.parse(before);
  mod.mass = 0.5123456789012345;
  mod.inertia = [0.1 + 0.2, 0.004856, 0.008801];
  await page.evaluate((t) => window.quadlab.set_params(t), JSON.stringify(mod));
  const back = await params(page);
  check(back.mass === mod.mass && back.inertia[0] === mod.inertia[0], 'good parameters load and read back exactly');

  // 3. Share: the URL reopens the same model, controller and scenario.
  console.log('share');
  const url = await page.evaluate(() => window.quadlab.share());
  check(url.startsWith(BASE.split('#')[0]) && url.includes('#s='), `share() gives a URL (${url.slice(0, 60)}…)`);
  {
    const { ctx, page: p2 } = await newPage('shared');
    await p2.goto(url, { waitUntil: 'load' });
    await ready(p2);
    const p = await params(p2);
    check(JSON.stringify(p) === JSON.stringify(back), 'the shared URL restores the parameters exactly');
    await ctx.close();
  }

  // 4. A preset URL.
  console.log('preset URL');
  {
    const { ctx, page: p3 } = await newPage('preset');
    await p3.goto(BASE + '#preset=testbench-1200', { waitUntil: 'load' });
    await ready(p3);
    const p = await params(p3);
    check(p.name === 'testbench-1200' && p.mass === 1.2 && p.inertia[2] === 0.031 && p.pwm && p.pwm.kHa === 0.0099,
      `#preset=testbench-1200 loads it (mass ${p.mass})`);
    await ctx.close();
  }

  // 5. A broken or hostile URL: a message, the defaults, no crash.
  console.log('hostile URL');
  {
    const { ctx, page: p4 } = await newPage('hostile');
    await p4.goto(BASE + '#s=%3Cscript%3Ealert(1)%3C/script%3E', { waitUntil: 'load' });
    await ready(p4);
    const s = await status(p4);
    const p = await params(p4);
    check(s.notice && s.notice.error && /shared link/.test(s.notice.text), `a message is shown (${s.notice && s.notice.text})`);
    check(p.name === 'luukkonen-450', 'the defaults are loaded');
    await ctx.close();
  }

  // 6. The working state survives a reload (eframe storage).
  console.log('reload');
  {
    const p = await params(page);
    await page.waitForTimeout(1500);
    await page.reload({ waitUntil: 'load' });
    await ready(page);
    const q = await params(page);
    check(JSON.stringify(p) === JSON.stringify(q), `the model survives a reload (mass ${q.mass})`);
  }

  // 6b. After an edit, a reload keeps the working state, not the old link.
  console.log('reload after a shared link');
  {
    const { ctx, page: p5 } = await newPage('relink');
    await p5.goto(BASE + '#preset=testbench-1200', { waitUntil: 'load' });
    await ready(p5);
    const p = await params(p5);
    p.mass = 1.4;
    await p5.evaluate((t) => window.quadlab.set_params(t), JSON.stringify(p));
    await p5.waitForFunction(() => location.hash === '', null, { timeout: 10000, polling: 100 }).catch(() => {});
    check((await p5.evaluate(() => location.hash)) === '', 'an edit drops the stale link from the address bar');
    await p5.waitForTimeout(1500);
    await p5.reload({ waitUntil: 'load' });
    await ready(p5);
    const q = await params(p5);
    check(q.mass === 1.4 && q.name === 'testbench-1200', `the edited model survives the reload (mass ${q.mass})`);
    await ctx.close();
  }

  // 7. Manual flight from the keyboard, through the attitude controller.
  console.log('manual flight');
  {
    await page.evaluate(() => window.quadlab.set_scenario('hover'));
    await page.mouse.click(st.view3d[0] + st.view3d[2] / 2, st.view3d[1] + st.view3d[3] / 2);
    await page.keyboard.down('KeyW');
    await page.waitForFunction(() => JSON.parse(window.quadlab.status()).state[7] > 0.05, null, { timeout: 20000, polling: 100 })
      .catch(() => {});
    const s = await status(page);
    await page.keyboard.up('KeyW');
    check(s.state[7] > 0.05, `W pitches the vehicle forward (pitch ${s.state[7].toFixed(3)} rad)`);
    check(saw(s, (n) => /manual flight/.test(n.text)), 'the sticks took over (manual flight)');
  }

  // 7b. A gamepad (the Gamepad API, stood in by a script): right stick
  // forward pitches forward.
  console.log('gamepad');
  {
    const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    await ctx.addInitScript(() => {
      const pad = {
        id: 'test pad', index: 0, connected: true, mapping: 'standard', timestamp: 0,
        axes: [0, 0, 0, -0.8],
        buttons: Array.from({ length: 17 }, () => ({ pressed: false, touched: false, value: 0 })),
      };
      navigator.getGamepads = () => [pad, null, null, null];
    });
    const { page: pg } = await newPage('gamepad', ctx);
    await pg.goto(BASE + '#preset=luukkonen-450', { waitUntil: 'load' });
    await ready(pg);
    await pg.waitForFunction(() => JSON.parse(window.quadlab.status()).state[7] > 0.05, null, { timeout: 20000, polling: 100 }).catch(() => {});
    const s = await status(pg);
    check(s.state[7] > 0.05 && saw(s, (n) => /manual flight/.test(n.text)), `the gamepad's right stick pitches the vehicle (pitch ${s.state[7].toFixed(3)} rad)`);
    await ctx.close();
  }

  // 7c. A shared link pasted into the open page (only the fragment changes).
  console.log('hashchange');
  {
    const before = await params(page);
    await page.evaluate(() => { location.hash = 'preset=testbench-1200'; });
    await page.waitForFunction(() => JSON.parse(window.quadlab.params()).name === 'testbench-1200', null, { timeout: 10000, polling: 100 }).catch(() => {});
    const p = await params(page);
    check(p.name === 'testbench-1200', `the new fragment is restored without a reload (${before.name} → ${p.name})`);
  }

  // 8. Bench fits through the hook: a file with a known least-squares
  // answer (computed here), and a real RCbenchmark export.
  console.log('fit');
  {
    const pwm = [], thrust = [];
    for (let i = 0; i < 40; i++) {
      const p = 1100 + 20 * i;
      pwm.push(p);
      thrust.push(0.0099 * p - 10.8766 + 0.05 * Math.sin(1.7 * i));
    }
    const csv = 'pwm,thrust\n' + pwm.map((p, i) => `${p},${thrust[i]}`).join('\n') + '\n';
    const n = pwm.length;
    const mx = pwm.reduce((a, b) => a + b) / n, my = thrust.reduce((a, b) => a + b) / n;
    let sxy = 0, sxx = 0;
    for (let i = 0; i < n; i++) { sxy += (pwm[i] - mx) * (thrust[i] - my); sxx += (pwm[i] - mx) ** 2; }
    const kHa = sxy / sxx, kHb = my - kHa * mx;
    const fit = JSON.parse(await page.evaluate(([c]) => window.quadlab.fit(c, 'thrust-pwm'), [csv]));
    check(Math.abs(fit.params.kHa - kHa) <= 1e-9 * Math.abs(kHa) && Math.abs(fit.params.kHb - kHb) <= 1e-9 * Math.abs(kHb) && fit.n === n,
      `fit(csv, 'thrust-pwm') gives the least-squares line (kHa ${fit.params.kHa} vs ${kHa})`);
    check(fit.stderr.kHa > 0 && fit.stderr.kHa < 0.05 * kHa, `with a standard error (${fit.stderr.kHa})`);
    const real = readFileSync(new URL('../../web/examples/rcbenchmark-a1_11.csv', import.meta.url), 'utf8');
    const rf = JSON.parse(await page.evaluate(([c]) => window.quadlab.fit(c, 'thrust-pwm'), [real]));
    check(rf.params.kHa > 0 && rf.n >= 8, `a real RCbenchmark export fits (kHa ${rf.params.kHa} N/µs, n ${rf.n})`);
    // Drag and drop onto the page: a bench export, a broken file (the one
    // before is kept), a parameters file.
    const drop = async (text, name) => {
      const dt = await page.evaluateHandle(([t, n]) => {
        const d = new DataTransfer();
        d.items.add(new File([t], n, { type: n.endsWith('.json') ? 'application/json' : 'text/csv' }));
        return d;
      }, [text, name]);
      await page.dispatchEvent('#quadlab_canvas', 'drop', { dataTransfer: dt });
      await page.waitForFunction((n) => JSON.parse(window.quadlab.status()).recent_notices.some((x) => x.text.includes(n)), name, { timeout: 10000, polling: 100 }).catch(() => {});
      return (await status(page)).recent_notices.filter((x) => x.text.includes(name)).pop();
    };
    let n1 = await drop(real, 'a1_11.csv');
    check(n1 && !n1.error && /loaded a1_11.csv/.test(n1.text), `a dropped RCbenchmark export loads in the bench workshop (${n1 && n1.text})`);
    n1 = await drop('ESC signal (µs),Thrust (gf)\n1100,abc\n', 'broken.csv');
    check(n1 && n1.error && /broken.csv:2/.test(n1.text) && /kept/.test(n1.text), `a broken drop names its line and keeps the file before (${n1 && n1.text})`);
    const pj = JSON.parse(await page.evaluate(() => window.quadlab.params()));
    pj.mass = 0.611;
    n1 = await drop(JSON.stringify(pj), 'mine.json');
    check((await params(page)).mass === 0.611, 'a dropped parameters file loads');
    const badFit = await page.evaluate(() => { try { window.quadlab.fit('pwm,thrust\n1,x\n', 'thrust-pwm'); return null; } catch (e) { return e.message; } });
    check(badFit && /csv:2/.test(badFit), `a bad CSV throws with its line (${badFit})`);
  }

  // 9. Diagnosis through the hook: a Promise, the page drawing meanwhile.
  console.log('diagnose');
  {
    const log = await page.evaluate(() => window.quadlab.example_log('gimbal'));
    const f0 = (await status(page)).frames;
    const t0 = Date.now();
    const out = await page.evaluate(async (l) => {
      const frames = [];
      const p = window.quadlab.diagnose(l, window.quadlab.params());
      const timer = setInterval(() => frames.push(JSON.parse(window.quadlab.status()).frames), 200);
      const r = await p;
      clearInterval(timer);
      return { r, frames };
    }, log);
    const d = JSON.parse(out.r);
    const took = Date.now() - t0;
    diagMs = took;
    const ds = (await status(page)).last_diagnosis;
    notes.push(`diagnosis of the gimbal example: ${took} ms in ${ds && ds.stages} stages (${ds && ds.busy_ms} ms of them), the longest ${ds && ds.longest_stage_ms} ms`);
    check(d.verdict === 'motor_lag' && d.gain > 0.2, `diagnose() names the hidden motor_lag (verdict ${d.verdict}, gain ${d.gain.toFixed(3)})`);
    const drawn = out.frames.length ? out.frames[out.frames.length - 1] - f0 : 0;
    check(out.frames.length === 0 || drawn > 0, `the page kept drawing during the diagnosis (${drawn} frames in ${took} ms)`);
    // A helper worker built the same job and did a share of it, unless it
    // fell so far behind (a page drawn in software takes the second core)
    // that the page did its share itself; the report is the one the page
    // makes alone, to the bit.
    check(ds && ds.helper_started && (ds.helper_candidates > 0 || /fell behind/.test(ds.helper_failure)),
      `a helper worker started and fitted ${ds && ds.helper_candidates} of the candidates (${ds && ds.taken_back} taken back; failure: ${ds && ds.helper_failure})`);
    const alone = await page.evaluate((l) => window.quadlab.diagnose(l, window.quadlab.params(), true), log);
    const ds1 = (await status(page)).last_diagnosis;
    check(alone === out.r && ds1.helper_candidates === 0, `the page alone makes the same report (${alone === out.r}, ${ds1.helper_candidates} by a helper)`);
    const bad = await page.evaluate(async () => { try { await window.quadlab.diagnose('t\n0\n', window.quadlab.params()); return null; } catch (e) { return e.message; } });
    check(bad && bad.length > 0, `a bad log rejects the Promise (${bad})`);
  }

  // 10. Measurements while flying the room tour (and the README's picture).
  console.log('measurements');
  {
    await page.evaluate(() => { window.quadlab.set_scenario('room-tour'); window.quadlab.show('flight'); });
    await page.waitForTimeout(1000);
    const a = await status(page);
    const ta = Date.now();
    await page.waitForTimeout(12000);
    const b = await status(page);
    const tb = Date.now();
    const interval = (tb - ta) / Math.max(1, b.frames - a.frames);
    const simRate = (b.t - a.t) / ((tb - ta) / 1000);
    notes.push(`flying room-tour: ${(1000 / interval).toFixed(1)} fps, mean frame interval ${interval.toFixed(1)} ms, app CPU per frame ${b.cpu_ms} ms, ${simRate.toFixed(2)} simulated s per s`);
    check(b.running && b.t > a.t, `the room tour flies (t ${a.t.toFixed(2)} → ${b.t.toFixed(2)} s)`);
    if (SHOT) writeFileSync(SHOT, await page.screenshot());
    if (MEASURE) {
      writeFileSync(MEASURE, JSON.stringify({
        first_frame_ms: firstFrame,
        frame_interval_ms: +interval.toFixed(1),
        fps: +(1000 / interval).toFixed(1),
        app_cpu_ms_per_frame: b.cpu_ms,
        sim_seconds_per_second: +simRate.toFixed(2),
        diagnosis_gimbal_ms: diagMs,
        viewport: [1280, 800],
        renderer: 'wgpu GL backend on WebGL2 (ANGLE/SwiftShader, headless Chromium)',
      }, null, 2) + '\n');
    }
  }
  // 11. Monte Carlo from a bench fit: a thrust-speed fit of the bundled
  // RCbenchmark export, the step-z scenario flown N times with k drawn from
  // the fit's covariance, a few runs a frame; the bands through the hook.
  console.log('monte carlo');
  {
    await page.evaluate(() => { window.quadlab.set_scenario('step-z'); window.quadlab.show('bench'); });
    const real = readFileSync(new URL('../../web/examples/rcbenchmark-a1_11.csv', import.meta.url), 'utf8');
    const fitJson = await page.evaluate(([c]) => window.quadlab.fit(c, 'thrust-speed'), [real]);
    const fk = JSON.parse(fitJson);
    check(fk.params.k > 0 && Array.isArray(fk.covariance), `a thrust-speed fit with a covariance (k ${fk.params.k})`);
    const badMc = await page.evaluate(() => {
      try { window.quadlab.monte_carlo('{"kind":"thrust-pwm","params":{"kHa":1,"kHb":0},"stderr":{"kHa":0,"kHb":0}}', 5); return null; } catch (e) { return e.message; }
    });
    check(badMc && /thrust-pwm/.test(badMc) && /thrust-speed/.test(badMc), `a fit that does not map onto the vehicle is refused (${badMc})`);
    const badN = await page.evaluate((f) => { try { window.quadlab.monte_carlo(f, 'many'); return null; } catch (e) { return e.message; } }, fitJson);
    check(badN && /number of runs/.test(badN), `a bad number of runs is refused (${badN})`);
    const RUNS = 8;
    const f0 = (await status(page)).frames;
    const t0 = Date.now();
    await page.evaluate(([f, n]) => window.quadlab.monte_carlo(f, n), [fitJson, RUNS]);
    const during = await status(page);
    check(during.monte_carlo.running === true && during.monte_carlo.runs === RUNS, `the Monte Carlo starts (${JSON.stringify(during.monte_carlo)})`);
    await page.waitForFunction(() => { const m = JSON.parse(window.quadlab.status()).monte_carlo; return !m.running; }, null, { timeout: 120000, polling: 200 }).catch(() => {});
    const took = Date.now() - t0;
    const s = await status(page);
    const drawn = s.frames - f0;
    notes.push(`Monte Carlo of ${RUNS} step-z runs: ${took} ms over ${drawn} frames`);
    check(s.monte_carlo.result && s.monte_carlo.result.runs === RUNS && !s.notice.error, `it finishes with ${RUNS} runs (${s.notice && s.notice.text})`);
    check(drawn >= 2, `the page kept drawing while it flew (${drawn} frames)`);
    const b = JSON.parse(await page.evaluate(() => window.quadlab.bands()));
    const n = b.t.length;
    const z = b.bands.z;
    const ordered = z && z.p05.length === n && z.p95.length === n
      && z.p05.every((lo, i) => lo <= z.p50[i] + 1e-12 && z.p50[i] <= z.p95[i] + 1e-12);
    check(n > 10 && ordered, `bands of z: ${n} points, p05 <= p50 <= p95`);
    const width = z ? Math.max(...z.p95.map((h, i) => h - z.p05[i])) : 0;
    const zEnd = z ? z.p50[n - 1] : NaN;
    check(width > 1e-5 && Math.abs(zEnd - 2) < 0.2, `the z band opens after the step (width ${width.toExponential(2)} m, median end ${zEnd && zEnd.toFixed(3)} m)`);
    check(['x', 'vz', 'roll', 'w1'].every((c) => b.bands[c] && b.bands[c].p50.length === n), 'every channel has its bands');
    await page.evaluate(() => window.quadlab.show('flight'));
    await page.waitForTimeout(1500);
    if (process.env.E2E_SHOTS) writeFileSync(join(process.env.E2E_SHOTS, 'monte-carlo.png'), await page.screenshot());
    // A new model drops the bands.
    await page.evaluate(() => window.quadlab.set_params(window.quadlab.params()));
    const after = await status(page);
    check(after.monte_carlo.result === null, 'a new model drops the bands');
  }
  await ctx1.close();

  // 12. Downloads: every file the page offers (exports()), its content
  // (export(name)) read back (the trajectory through `quadlab simulate
  // --inputs`, the parameters through set_params), and each tab's download
  // buttons clicked once (a Blob URL, an <a download> with the name).
  console.log('downloads');
  {
    const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
    await ctx.addInitScript(() => {
      window.__blobs = [];
      const create = URL.createObjectURL.bind(URL);
      URL.createObjectURL = (b) => {
        const u = create(b);
        window.__blobs.push({ url: u, type: b && b.type, size: b && b.size });
        return u;
      };
    });
    const { page: pd } = await newPage('downloads', ctx);
    await pd.goto(BASE + '#preset=luukkonen-450', { waitUntil: 'load' });
    await ready(pd);
    const exportsNow = async () => JSON.parse(await pd.evaluate(() => window.quadlab.exports()));
    const first = await exportsNow();
    check(['params.json', 'trajectory.csv', 'plot.png', 'view.png'].every((n) => first.includes(n))
      && !first.includes('fit.json') && !first.includes('diagnosis.json') && !first.includes('bands.csv'),
      `a fresh page offers the model, the flight and the images only (${first.join(', ')})`);
    const notOffered = await pd.evaluate(() => { try { window.quadlab.export('fit.json'); return null; } catch (e) { return e.message; } });
    check(notOffered && /fit\.json/.test(notOffered) && /not offered/.test(notOffered), `export of a name not offered throws (${notOffered})`);
    const unknown = await pd.evaluate(() => { try { window.quadlab.export('passwd'); return null; } catch (e) { return e.message; } });
    check(unknown && /not a download/.test(unknown), `export of an unknown name throws (${unknown})`);

    const drop = async (bytes, name, type) => {
      const dt = await pd.evaluateHandle(([b, n, t]) => {
        const d = new DataTransfer();
        d.items.add(new File([Uint8Array.from(b)], n, { type: t }));
        return d;
      }, [Array.from(bytes), name, type]);
      await pd.dispatchEvent('#quadlab_canvas', 'drop', { dataTransfer: dt });
    };
    // A bench file in the Bench tab: its fit (thrust-pwm) is fit.json.
    await pd.evaluate(() => window.quadlab.show('bench'));
    await pd.waitForTimeout(300);
    const real = readFileSync(new URL('../../web/examples/rcbenchmark-a1_11.csv', import.meta.url), 'utf8');
    await drop(Buffer.from(real), 'a1_11.csv', 'text/csv');
    await pd.waitForFunction(() => JSON.parse(window.quadlab.exports()).includes('fit.json'), null, { timeout: 10000, polling: 100 }).catch(() => {});
    // A Monte Carlo from a thrust-speed fit: bands.csv.
    const fitSpeed = await pd.evaluate(([c]) => window.quadlab.fit(c, 'thrust-speed'), [real]);
    await pd.evaluate(([f]) => window.quadlab.monte_carlo(f, 8), [fitSpeed]);
    await pd.waitForFunction(() => !JSON.parse(window.quadlab.status()).monte_carlo.running, null, { timeout: 120000, polling: 200 }).catch(() => {});
    // A gzipped log dropped on the Diagnosis tab, then a broken one (the
    // diagnosis is kept).
    await pd.evaluate(() => window.quadlab.show('diagnosis'));
    await pd.waitForTimeout(300);
    const log = await pd.evaluate(() => window.quadlab.example_log('gimbal'));
    await drop(gzipSync(Buffer.from(log)), 'gimbal.csv.gz', 'application/gzip');
    await pd.waitForFunction(() => JSON.parse(window.quadlab.exports()).includes('diagnosis.json'), null, { timeout: 120000, polling: 200 }).catch(() => {});
    const diag1 = JSON.parse(await pd.evaluate(() => window.quadlab.export('diagnosis.json')));
    check(diag1.verdict === 'motor_lag' && diag1.horizon && diag1.horizon.chosen > 0,
      `a dropped .csv.gz log is diagnosed in the workshop (verdict ${diag1.verdict}, horizon ${diag1.horizon && diag1.horizon.chosen} s)`);
    await drop(Buffer.from('t,roll\n0,abc\n'), 'broken-log.csv', 'text/csv');
    await pd.waitForFunction(() => JSON.parse(window.quadlab.status()).recent_notices.some((n) => n.text.includes('broken-log.csv')), null, { timeout: 10000, polling: 100 }).catch(() => {});
    const nb = (await status(pd)).recent_notices.filter((n) => n.text.includes('broken-log.csv')).pop();
    const diag2 = JSON.parse(await pd.evaluate(() => window.quadlab.export('diagnosis.json')));
    check(nb && nb.error && /kept/.test(nb.text) && diag2.verdict === diag1.verdict && diag2.gain === diag1.gain,
      `a broken log keeps the diagnosis before (${nb && nb.text})`);
    // Finish the flight (the Monte Carlo restarted it), so that the
    // trajectory no longer changes.
    await pd.evaluate(() => window.quadlab.fast_forward(30));
    await pd.waitForTimeout(300);

    const names = await exportsNow();
    check(['trajectory.csv', 'params.json', 'fit.json', 'diagnosis.json', 'extended.json', 'bands.csv', 'plot.png', 'view.png'].every((n) => names.includes(n)),
      `every download is offered once the page has it (${names.join(', ')})`);
    const dir = mkdtempSync(join(tmpdir(), 'quadlab-e2e-'));
    const content = {};
    for (const n of names) content[n] = await pd.evaluate((x) => window.quadlab.export(x), n);
    // The trajectory replays through the CLI as an inputs file.
    {
      const csv = content['trajectory.csv'];
      const lines = csv.trim().split('\n');
      const head = lines[0].split(',');
      check(head.join(',') === 't,x,y,z,vx,vy,vz,roll,pitch,yaw,p,q,r,w1,w2,w3,w4' && lines.length > 1000,
        `trajectory.csv is the fly --out file (${lines.length - 1} rows, ${head.length} columns)`);
      writeFileSync(join(dir, 'trajectory.csv'), csv);
      writeFileSync(join(dir, 'params.json'), content['params.json']);
      const row0 = lines[1].split(',').map(Number);
      const init = Object.fromEntries(head.slice(1, 13).map((c, i) => [c, row0[i + 1]]));
      writeFileSync(join(dir, 'init.json'), JSON.stringify(init));
      if (!QUADLAB) {
        check(false, 'the quadlab CLI is there to read the trajectory back (set QUADLAB_BIN)');
      } else {
        let ok = true, msg = '';
        try {
          execFileSync(QUADLAB, ['simulate', '--params', join(dir, 'params.json'), '--inputs', join(dir, 'trajectory.csv'),
            '--init', join(dir, 'init.json'), '--out', join(dir, 'replay.csv')], { stdio: 'pipe' });
        } catch (e) { ok = false; msg = String(e.stderr || e); }
        check(ok, `quadlab simulate --inputs trajectory.csv replays the flight ${msg}`);
        if (ok) {
          const rep = readFileSync(join(dir, 'replay.csv'), 'utf8').trim().split('\n');
          // Open loop, the replay follows the flight for a while.
          const t0 = row0[0];
          let worst = 0;
          for (let i = 1; i < Math.min(rep.length, lines.length); i++) {
            const a = lines[i].split(',').map(Number), b = rep[i].split(',').map(Number);
            if (a[0] - t0 > 1.0) break;
            worst = Math.max(worst, Math.abs(a[3] - b[3]), Math.abs(a[1] - b[1]));
          }
          check(rep.length === lines.length && worst < 1e-3, `the replay has a row per row and follows the first second within ${worst.toExponential(2)} m`);
        }
      }
      rmSync(dir, { recursive: true, force: true });
    }
    // The fit is the document fit --json gives.
    const fitPwm = JSON.parse(await pd.evaluate(([c]) => window.quadlab.fit(c, 'thrust-pwm'), [real]));
    const fitFile = JSON.parse(content['fit.json']);
    check(fitFile.source === 'a1_11.csv', `fit.json names the file fitted (${fitFile.source})`);
    delete fitFile.source;
    delete fitPwm.source;
    check(JSON.stringify(fitFile) === JSON.stringify(fitPwm), 'fit.json is the fit --json document of the bench workshop\'s fit');
    // The bands are fly --bands' CSV.
    {
      const lines = content['bands.csv'].trim().split('\n');
      const head = lines[0].split(',');
      const numeric = lines.slice(1).every((l) => l.split(',').length === head.length && l.split(',').every((x) => Number.isFinite(Number(x))));
      check(head[0] === 't' && head.includes('z_p05') && head.includes('z_p95') && lines.length > 10 && numeric,
        `bands.csv has t and c_p05, c_p50, c_p95 per channel (${lines.length - 1} rows, ${head.length} columns)`);
    }
    // The images are PNG of the regions' size.
    const st = await status(pd);
    const dpr = await pd.evaluate(() => window.devicePixelRatio);
    for (const n of ['plot.png', 'view.png']) {
      const url = content[n];
      const ok = typeof url === 'string' && url.startsWith('data:image/png;base64,');
      const png = ok ? Buffer.from(url.split(',')[1], 'base64') : Buffer.alloc(0);
      const sig = png.length > 24 && png.readUInt32BE(0) === 0x89504e47;
      const w = sig ? png.readUInt32BE(16) : 0, h = sig ? png.readUInt32BE(20) : 0;
      check(ok && sig && w > 100 && h > 100, `${n} is a PNG data URL (${w}×${h}, ${png.length} bytes)`);
      if (n === 'view.png' && sig) {
        check(Math.abs(w - st.view3d[2] * dpr) <= 2 && Math.abs(h - st.view3d[3] * dpr) <= 2, `view.png is the 3D view's size (${w}×${h} for ${st.view3d.slice(2).join('×')} CSS px)`);
        const v = await pixelStats(png, [0, 0, w, h]);
        check(v.notBgFrac > 0.3 && v.colors > 30, `view.png shows the scene (${(v.notBgFrac * 100).toFixed(0)} % not background, ${v.colors} colours)`);
      }
    }
    // Each tab's buttons, clicked once: a download of that name, from a Blob.
    const clicked = new Set();
    for (const tab of ['model', 'flight', 'bench', 'diagnosis']) {
      await pd.evaluate((t) => window.quadlab.show(t), tab);
      const f = (await status(pd)).frames;
      await pd.waitForFunction((n) => JSON.parse(window.quadlab.status()).frames >= n + 3, f, { timeout: 10000, polling: 50 }).catch(() => {});
      const buttons = (await status(pd)).download_buttons;
      for (const { name, rect } of buttons) {
        if (clicked.has(name)) continue;
        clicked.add(name);
        const blobs = (await pd.evaluate(() => window.__blobs.length));
        let dl = null;
        try {
          [dl] = await Promise.all([
            pd.waitForEvent('download', { timeout: 20000 }),
            pd.mouse.click(rect[0] + rect[2] / 2, rect[1] + rect[3] / 2),
          ]);
        } catch (e) { /* checked below */ }
        const made = await pd.evaluate((k) => window.__blobs.slice(k), blobs);
        if (!dl) { check(false, `[${tab}] the ${name} button starts a download`); continue; }
        const path = await dl.path();
        const got = readFileSync(path);
        const type = made.length ? made[made.length - 1].type : null;
        const sameAs = name.endsWith('.png')
          ? got.readUInt32BE(0) === 0x89504e47
          : got.toString('utf8') === content[name] || name === 'trajectory.csv' && got.toString('utf8').startsWith('t,x,y,z');
        check(dl.suggestedFilename() === name && dl.url().startsWith('blob:') && made.length > 0 && sameAs,
          `[${tab}] the ${name} button saves ${name} from a Blob (${type}, ${got.length} bytes)`);
      }
    }
    check(names.every((n) => clicked.has(n)), `every download has a button (${[...clicked].join(', ')})`);
    // The parameters files load back.
    for (const n of ['params.json', 'extended.json']) {
      const r = await pd.evaluate((t) => { try { window.quadlab.set_params(t); return JSON.parse(window.quadlab.params()); } catch (e) { return e.message; } }, content[n]);
      check(typeof r === 'object' && JSON.stringify(r) === JSON.stringify(JSON.parse(content[n])), `${n} loads back through set_params`);
    }
    const ext = JSON.parse(content['extended.json']);
    check(ext.effects && ext.effects.motor_lag, 'extended.json holds the diagnosed motor_lag');
    await ctx.close();
  }

  // 13. Memory: ten minutes of flight (manual, sticks centred) after a
  // minute's warm-up, drawn frame by frame in between, must not grow the
  // wasm memory (the records are bounded rings).
  console.log('memory');
  {
    const { ctx, page: pm } = await newPage('memory');
    await pm.goto(BASE + '#preset=luukkonen-450', { waitUntil: 'load' });
    await ready(pm);
    await pm.evaluate(() => { window.quadlab.set_scenario('manual'); window.quadlab.show('flight'); });
    const flyFor = async (seconds) => {
      let t = 0;
      for (let left = seconds; left > 0; left -= 20) {
        const f = (await status(pm)).frames;
        t = await pm.evaluate((d) => window.quadlab.fast_forward(d), Math.min(20, left));
        await pm.waitForFunction((n) => JSON.parse(window.quadlab.status()).frames >= n + 2, f, { timeout: 20000, polling: 50 }).catch(() => {});
      }
      return t;
    };
    const mib = (b) => (b / 1048576).toFixed(2);
    const m00 = (await status(pm)).wasm_memory_bytes;
    await flyFor(60);
    const s0 = await status(pm);
    const marks = [];
    let t1 = 0;
    for (let k = 0; k < 6; k++) {
      t1 = await flyFor(100);
      marks.push(`${t1.toFixed(0)} s ${mib((await status(pm)).wasm_memory_bytes)}`);
    }
    const s1 = await status(pm);
    const grew = s1.wasm_memory_bytes - s0.wasm_memory_bytes;
    notes.push(`wasm memory (MiB): ${mib(m00)} at load, ${mib(s0.wasm_memory_bytes)} after 60 s of flight, then ${marks.join(', ')} (${s1.frames - s0.frames} frames drawn)`);
    check(s1.running && t1 >= 659, `ten more minutes flown (t = ${t1.toFixed(1)} s, running ${s1.running})`);
    check(Number.isFinite(grew) && grew <= 1048576, `the wasm memory does not grow over them (+${grew} bytes, at most 1 MiB)`);
    await ctx.close();
  }
} catch (e) {
  problems.push(`test aborted: ${e.stack || e}`);
} finally {
  await browser.close();
}

for (const n of notes) console.log(`note: ${n}`);
if (problems.length) {
  console.log(`\nFAILED: ${problems.length} problem(s) in ${checks} checks:`);
  for (const p of problems) console.log(`  - ${p}`);
  process.exit(1);
}
console.log(`\nPASSED: ${checks} checks`);
