// The diagnosis timed in the page itself (scripts/bench.sh, when dist/ holds
// a build): headless Chromium loads the page, and window.quadlab.diagnose
// runs the workload log against its baseline, the page drawing meanwhile
// (slices of its stages between frames, as a user sees it). Prints one
// JSON line: {"runs": [wall seconds...], "median": .., "busy": [seconds the
// stages took together...], "busy_median": .., "verdict": .., "gain": ..};
// the wall time holds the frames drawn meanwhile, which headless Chromium
// renders in software (SwiftShader), far slower than a GPU.
//
//   node tests/e2e/bench_page.mjs http://127.0.0.1:PORT/ LOG.csv PARAMS.json [RUNS]
import { chromium } from 'playwright-core';
import { readFileSync } from 'node:fs';

const [url, logFile, paramsFile, runsArg] = process.argv.slice(2);
if (!url || !logFile || !paramsFile) {
  console.error('usage: node tests/e2e/bench_page.mjs URL LOG.csv PARAMS.json [RUNS]');
  process.exit(2);
}
const runs = Number(runsArg || 3);
const log = readFileSync(logFile, 'utf8');
const params = readFileSync(paramsFile, 'utf8');

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--disable-background-networking', '--no-first-run'],
});
try {
  const page = await (await browser.newContext({ viewport: { width: 1280, height: 800 } })).newPage();
  await page.goto(url);
  await page.waitForFunction(() => window.quadlab && JSON.parse(window.quadlab.status()).frames >= 5, null, { timeout: 120000 });
  const times = [];
  const busy = [];
  let last = null;
  for (let i = 0; i < runs; i++) {
    const out = await page.evaluate(async ([l, p]) => {
      const t0 = performance.now();
      const r = await window.quadlab.diagnose(l, p);
      const s = (performance.now() - t0) / 1000;
      const d = JSON.parse(window.quadlab.status()).last_diagnosis;
      return { s, busy: d ? d.busy_ms / 1000 : NaN, r };
    }, [log, params]);
    times.push(out.s);
    busy.push(out.busy);
    last = JSON.parse(out.r);
  }
  const median = (v) => +[...v].sort((a, b) => a - b)[Math.floor(v.length / 2)].toFixed(3);
  console.log(JSON.stringify({
    runs: times.map((s) => +s.toFixed(3)),
    median: median(times),
    busy: busy.map((s) => +s.toFixed(3)),
    busy_median: median(busy),
    verdict: last.verdict,
    gain: +last.gain.toFixed(4),
  }));
} finally {
  await browser.close();
}
