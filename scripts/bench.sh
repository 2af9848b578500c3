#!/usr/bin/env bash
# quadlab's measured speed (issue 8): the workloads of
# crates/quadlab-core/src/workloads.rs timed natively by criterion and in
# wasm under Node by the same runner (examples/bench_wasm.rs built for
# wasm32-unknown-unknown with the page's profile, wasm-bindgen --target
# nodejs), printed as ONE table (native, wasm, wasm speed / native speed);
# then the peak resident memory (/usr/bin/time -v) of `quadlab diagnose` on
# a 60 s, 1 kHz log, of `quadlab fit` on a 1 M-row file and of `quadlab fly
# --monte-carlo 1000`, with input files made at bench time in a temporary
# directory; and, if dist/ holds a build of the page, its wasm size
# (scripts/wasm-size.sh) and the 50 s, 500 Hz diagnosis timed in the page in
# headless Chromium (tests/e2e/bench_page.mjs; needs Chromium and
# tests/e2e's npm packages, as scripts/e2e.sh installs them).
#
# Usage: scripts/bench.sh [--quick]
#   --quick: natively the runner (median of a few runs) instead of criterion.
# The machine is named in the output (lscpu); timings on a shared machine are
# noisy: the load average is printed before and after.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
quick=0
[ "${1:-}" = "--quick" ] && quick=1
target=${CARGO_TARGET_DIR:-target}
case "$target" in /*) ;; *) target="$PWD/$target" ;; esac
export CARGO_TARGET_DIR="$target"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

say() { printf '%s\n' "$*" >&2; }
need() { command -v "$1" >/dev/null || { say "bench.sh: $1 not found ($2)"; exit 2; }; }
need node "Node.js runs the wasm build"
source scripts/versions.sh
need wasm-bindgen "cargo install wasm-bindgen-cli --version $WASM_BINDGEN_VERSION"
[ -x /usr/bin/time ] || { say "bench.sh: /usr/bin/time not found (apt-get install time)"; exit 2; }

model=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
cores=$(nproc)
say "machine: $model, $cores cores; $(date -u '+%Y-%m-%d %H:%M UTC'); load $(cut -d' ' -f1-3 /proc/loadavg)"

# --- native: criterion (or the runner with --quick) ---------------------------
say "building and running the native benchmarks..."
if [ "$quick" = 1 ]; then
  cargo build --release -q -p quadlab-core --example bench_wasm
  "$target/release/examples/bench_wasm" > "$tmp/native.json"
else
  rm -rf "$target/criterion"
  cargo bench -q -p quadlab-core --bench sim --bench fit --bench diagnose >&2
  node - "$target/criterion" > "$tmp/native.json" <<'EOF'
const fs = require("fs"), path = require("path");
const dir = process.argv[2];
// criterion id -> runner name, and the divisor to one repetition's unit.
const map = [
  ["sim/rk4_steps", "rk4_step", 10000],
  ["sim/rk4_batch_steps", "rk4_batch_step", 10000],
  ["sim/rk4_batch_steps_sse2", "rk4_batch_step_sse2", 10000],
  ["sim/simulate_10s", "simulate_10s", 1],
  ["sim/fly_10s", "fly_10s", 1],
  ["fit_1M_rows/parse_csv", "fit_parse_1m", 1],
  ["fit_1M_rows/thrust_speed", "fit_1m", 1],
  ["diagnose/diagnose_30s_250hz", "diagnose_30s", 1],
  ["diagnose/diagnose_50s_500hz", "diagnose_50s", 1],
  ["montecarlo/montecarlo_1000", "montecarlo_1000", 1],
  ["montecarlo/montecarlo_1000_1t", "montecarlo_1000_1t", 1],
];
const results = [];
for (const [id, name, div] of map) {
  const f = path.join(dir, id, "new", "estimates.json");
  if (!fs.existsSync(f)) continue;
  const e = JSON.parse(fs.readFileSync(f, "utf8"));
  results.push({ name, seconds: e.median.point_estimate * 1e-9 / div });
}
console.log(JSON.stringify({ runner: "native (criterion, median)", results }));
EOF
fi

# --- wasm in Node ---------------------------------------------------------------
say "building the wasm runner and running it in Node..."
# The page's profile (Cargo.toml [profile.web]: the numerics at opt-level 3,
# the rest for size, whole-program LTO), so that these are the page's speeds.
cargo build --profile web -q --target wasm32-unknown-unknown -p quadlab-core --example bench_wasm
wasm-bindgen --target nodejs --out-dir "$tmp/wasm" \
  "$target/wasm32-unknown-unknown/web/examples/bench_wasm.wasm"
node -e 'process.stdout.write(require(process.argv[1]).run(""))' "$tmp/wasm/bench_wasm.js" > "$tmp/wasm.json"

# --- memory and the CLI ---------------------------------------------------------
say "building the CLI and the input files..."
cargo build --release -q -p quadlab-cli
cargo build --release -q -p quadlab-core --example bench_files
"$target/release/examples/bench_files" "$tmp" >&2
q="$target/release/quadlab"
measure() { # name, command...: peak RSS (kB) and wall time (s) as JSON
  local name=$1; shift
  /usr/bin/time -v -o "$tmp/time.txt" "$@" > "$tmp/out.txt" 2> "$tmp/err.txt" || {
    say "bench.sh: '$*' failed:"; cat "$tmp/err.txt" >&2; exit 1; }
  local rss wall
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$tmp/time.txt")
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$tmp/time.txt")
  printf '{"name":"%s","rss_kb":%s,"wall":"%s"}\n' "$name" "$rss" "$wall"
}
{
  measure "quadlab diagnose, 60 s at 1 kHz (60001 rows)" \
    "$q" diagnose "$tmp/log_60s_1khz.csv" --params luukkonen-450-nodrag --json
  cp "$tmp/out.txt" "$tmp/diagnose.json"
  measure "quadlab fit --kind thrust-speed, 1 M rows" \
    "$q" fit "$tmp/bench_1m.csv" --kind thrust-speed --json
  cp "$tmp/out.txt" "$tmp/fit.json"
  measure "quadlab fly --monte-carlo 1000 (5 s, 1 kHz, fit above)" \
    "$q" fly --params luukkonen-450 --scenario step-z --duration 5 --rate 1000 \
    --out "$tmp/mc.csv" --monte-carlo 1000 --fit "$tmp/fit.json"
} > "$tmp/mem.jsonl"
verdict=$(node -e 'const d=JSON.parse(require("fs").readFileSync(process.argv[1],"utf8")); console.log(d.verdict + ", gain " + d.gain.toFixed(3))' "$tmp/diagnose.json")

size=""
page=""
if ls dist/*.wasm >/dev/null 2>&1; then
  size=$(scripts/wasm-size.sh | tail -1)
  # The diagnosis in the page itself, when a browser and Playwright are here.
  if [ -x "${CHROMIUM:-/usr/bin/chromium}" ] && [ -d tests/e2e/node_modules/playwright-core ]; then
    say "timing the diagnosis in the page (headless Chromium)..."
    port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
    python3 -m http.server "$port" --bind 127.0.0.1 --directory dist >/dev/null 2>&1 &
    server=$!
    sleep 1
    page=$(node tests/e2e/bench_page.mjs "http://127.0.0.1:$port/" "$tmp/log_50s_500hz.csv" "$tmp/nominal.json" 3 || true)
    kill "$server" 2>/dev/null || true
  fi
fi

# --- the table ------------------------------------------------------------------
node - "$tmp/native.json" "$tmp/wasm.json" "$tmp/mem.jsonl" "$verdict" "$size" "$model" "$cores" "$page" <<'EOF'
const fs = require("fs");
const [nf, wf, mf, verdict, size, model, cores, page] = process.argv.slice(2);
const nat = JSON.parse(fs.readFileSync(nf, "utf8"));
const wasm = JSON.parse(fs.readFileSync(wf, "utf8"));
const label = {
  rk4_step: "RK4 step, full model (every effect)",
  rk4_batch_step: "  the same, 4 vehicles in lockstep (AVX2), per step",
  rk4_batch_step_sse2: "  the same without AVX2 (SSE2, as wide as simd128)",
  simulate_10s: "simulate 10 s at 1 kHz (open loop)",
  fly_10s: "fly 10 s, controller and RK4 at 1 kHz",
  fit_parse_1m: "bench CSV parse, 1 M rows",
  fit_1m: "fit thrust-speed (QR), 1 M rows",
  diagnose_30s: "diagnose 30 s log at 250 Hz",
  diagnose_50s: "diagnose 50 s log at 500 Hz",
  montecarlo_1000: "Monte Carlo 1000 x 5 s at 1 kHz + bands",
  montecarlo_1000_1t: "  the same on one thread",
};
// wasm is single-threaded: its Monte Carlo is compared with one native
// thread (and the native run on every core has no wasm twin).
// The batch has one code in wasm (simd128, two f64 wide), compared with
// both native codes (AVX2 is four wide, SSE2 two).
const wasmOf = {
  montecarlo_1000: null,
  montecarlo_1000_1t: "montecarlo_1000",
  rk4_batch_step_sse2: "rk4_batch_step",
};
const fmt = (s) => s === undefined ? "-" :
  s < 1e-6 ? (s * 1e9).toFixed(1) + " ns" :
  s < 1e-3 ? (s * 1e6).toFixed(1) + " us" :
  s < 1 ? (s * 1e3).toFixed(1) + " ms" : s.toFixed(2) + " s";
const by = (d) => Object.fromEntries(d.results.map((r) => [r.name, r.seconds]));
const n = by(nat), w = by(wasm);
const rows = [["workload", "native", "wasm (Node)", "wasm/native speed"]];
for (const k of Object.keys(label)) {
  if (n[k] === undefined && w[k] === undefined) continue;
  let extra = "";
  if (k.startsWith("rk4_") && n[k]) extra = ` (${(1 / n[k] / 1e6).toFixed(1)} M/s)`;
  const wk = k in wasmOf ? (wasmOf[k] ? w[wasmOf[k]] : undefined) : w[k];
  rows.push([label[k], fmt(n[k]) + extra, fmt(wk), n[k] && wk ? (n[k] / wk).toFixed(2) : "-"]);
}
const wid = rows[0].map((_, j) => Math.max(...rows.map((r) => r[j].length)));
const line = (r) => "| " + r.map((c, j) => c.padEnd(wid[j])).join(" | ") + " |";
console.log(`machine: ${model}, ${cores} cores; ${new Date().toISOString().slice(0, 16)}Z; load now ${fs.readFileSync("/proc/loadavg", "utf8").split(" ").slice(0, 3).join(" ")}`);
console.log(`native: ${nat.runner}; wasm: ${wasm.runner}, the page's profile, single-threaded (the Monte Carlo natively uses every core)`);
console.log(line(rows[0]));
console.log("|" + wid.map((x) => "-".repeat(x + 2)).join("|") + "|");
for (const r of rows.slice(1)) console.log(line(r));
console.log("");
console.log("peak resident memory (/usr/bin/time -v):");
for (const l of fs.readFileSync(mf, "utf8").trim().split("\n")) {
  const m = JSON.parse(l);
  console.log(`  ${m.name}: ${(m.rss_kb / 1024).toFixed(1)} MB, wall ${m.wall}`);
}
console.log(`  (diagnose verdict on that log: ${verdict})`);
if (size) {
  const s = JSON.parse(size);
  console.log(`page wasm (dist/): ${(s.wasm_raw_bytes / 1048576).toFixed(2)} MB raw, ${(s.wasm_gzip_bytes / 1048576).toFixed(2)} MB gzipped`);
} else {
  console.log("page wasm: no dist/*.wasm (build the page first, e.g. scripts/serve.sh)");
}
if (page) {
  const p = JSON.parse(page);
  console.log(`diagnose 50 s log at 500 Hz in the page (headless Chromium): its stages ${p.busy_median.toFixed(2)} s (median of ${p.busy.join(", ")} s); wall ${p.median.toFixed(2)} s with the frames drawn between them in software (${p.verdict}, gain ${p.gain})`);
}
EOF
say "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
