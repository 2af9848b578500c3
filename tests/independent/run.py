#!/usr/bin/env python3
"""Run quadlab diagnose on independently generated logs; print a confusion matrix.

  python3 tests/independent/run.py [--quadlab PATH] [--keep DIR] [--only SUBSTR] [-v]

Every case is a recipe for gen.py (printed as its command line on a wrong verdict).
Exit status: 0 when every verdict is right, 1 otherwise.
"""
import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import gen  # noqa: E402


def C(vehicle, rig, effect, **kw):
    d = {"vehicle": vehicle, "rig": rig, "effect": effect}
    d.update(kw)
    return d


CASES = [
    # ---- none: the plant is exactly the model ----
    C("v450", "free", "none", seed=1, rate=200, duration=30),
    C("v450drag", "free", "none", seed=2, rate=100, duration=25, no_vel=True),
    C("heavy", "free", "none", seed=3, rate=500, duration=20),
    C("v450", "free", "none", seed=4, rate=250, duration=30, yaw_spin=True),
    C("v450x", "free", "none", seed=5, rate=200, duration=30),
    C("v450", "hinge-x", "none", seed=6, rate=200, duration=30),
    C("heavy", "hinge-y", "none", seed=7, rate=100, duration=30),
    C("v450", "gimbal", "none", seed=8, rate=250, duration=30),
    C("v450", "free", "none", seed=9, rate=100, duration=40, jitter=0.2, t0=12.5),
    # ---- free flight ----
    C("v450", "free", "linear_drag", seed=11, rate=200, duration=30, mag=1.0),
    C("heavy", "free", "linear_drag", seed=12, rate=100, duration=30, mag=0.6, no_vel=True),
    C("v450", "free", "quadratic_drag", seed=13, rate=200, duration=30, mag=1.0),
    C("v450drag", "free", "quadratic_drag", seed=14, rate=100, duration=30, mag=1.5, no_vel=True),
    C("v450", "free", "rotational_drag", seed=15, rate=250, duration=30, mag=2.0, exc=1.5),
    C("heavy", "free", "rotational_drag", seed=16, rate=200, duration=30, mag=3.0, exc=1.5),
    C("v450", "free", "gyroscopic", seed=17, rate=200, duration=30, mag=4.0, exc=1.5),
    C("v450", "free", "motor_lag", seed=18, rate=200, duration=30, mag=1.0),
    C("heavy", "free", "motor_lag", seed=19, rate=100, duration=30, mag=0.6, no_vel=True),
    C("v450", "free", "ground_effect", seed=20, rate=200, duration=30, mag=1.0),
    C("v450drag", "free", "ground_effect", seed=21, rate=100, duration=30, mag=1.0, no_vel=True),
    C("v450", "free", "battery_sag", seed=22, rate=200, duration=30, mag=1.0),
    C("heavy", "free", "battery_sag", seed=23, rate=500, duration=25, mag=1.5, t0=100.0),
    C("v450", "free", "wind", seed=24, rate=200, duration=30, mag=1.0),
    C("v450drag", "free", "wind", seed=25, rate=100, duration=30, mag=1.0, no_vel=True,
      effect_params={"F_w": [-0.1, 0.2, 0.15]}),
    C("v450", "free", "motor_imbalance", seed=26, rate=200, duration=30, mag=1.0),
    C("heavy", "free", "motor_imbalance", seed=27, rate=100, duration=30, mag=1.0,
      effect_params={"motor": 3, "delta": 0.06}),
    # ---- benches ----
    C("v450", "hinge-x", "pendulum_offset", seed=31, rate=200, duration=30, mag=1.0),
    C("heavy", "hinge-y", "pendulum_offset", seed=32, rate=100, duration=30, mag=-0.5),
    C("v450", "gimbal", "pendulum_offset", seed=33, rate=250, duration=30, mag=1.0),
    C("v450", "hinge-x", "bearing_friction", seed=34, rate=200, duration=30, mag=1.0),
    C("heavy", "hinge-y", "bearing_friction", seed=35, rate=100, duration=30, mag=1.0),
    C("v450", "gimbal", "bearing_friction", seed=36, rate=250, duration=30, mag=1.0),
    C("v450", "gimbal", "gyroscopic", seed=37, rate=200, duration=30, mag=1.0),
    C("heavy", "gimbal", "gyroscopic", seed=38, rate=100, duration=30, mag=1.0),
    C("v450", "hinge-x", "rotational_drag", seed=39, rate=200, duration=30, mag=1.0),
    C("v450", "gimbal", "rotational_drag", seed=40, rate=250, duration=30, mag=1.0),
    C("v450", "hinge-x", "motor_lag", seed=41, rate=200, duration=30, mag=1.0),
    C("v450", "gimbal", "motor_lag", seed=42, rate=100, duration=30, mag=0.8),
    C("v450", "hinge-x", "motor_imbalance", seed=43, rate=200, duration=30, mag=1.0),
    C("heavy", "hinge-y", "motor_imbalance", seed=44, rate=100, duration=30, mag=1.0,
      effect_params={"motor": 1, "delta": 0.05}),
    C("v450", "hinge-x", "battery_sag", seed=45, rate=200, duration=30, mag=2.0),
    # ---- benches driven by external moments only (no rotor columns) ----
    C("v450", "hinge-x", "none", seed=80, rate=200, duration=30, rotors_off=True),
    C("v450", "gimbal", "none", seed=80, rate=200, duration=30, rotors_off=True),
    C("v450", "hinge-x", "pendulum_offset", seed=80, rate=200, duration=30, rotors_off=True),
    C("v450", "hinge-y", "pendulum_offset", seed=80, rate=200, duration=30, mag=-0.5, rotors_off=True),
    C("v450", "hinge-x", "bearing_friction", seed=80, rate=200, duration=30, rotors_off=True),
    C("v450", "gimbal", "rotational_drag", seed=80, rate=200, duration=30, rotors_off=True),
    # ---- x layout, sparse columns, wrapped yaw ----
    C("v450x", "free", "motor_imbalance", seed=51, rate=200, duration=30, effect_params={"motor": 1, "delta": -0.05}),
    C("v450x", "free", "gyroscopic", seed=54, rate=200, duration=30, mag=4, exc=1.5),
    C("v450", "free", "none", seed=90, rate=200, duration=30, drop="x,y,z,vx,vy,vz"),
    C("v450", "free", "motor_lag", seed=92, rate=200, duration=30, drop="x,y,z,vx,vy,vz"),
    C("v450", "free", "wind", seed=93, rate=200, duration=30, drop="vx,vy,vz,p,q,r"),
    C("v450", "free", "motor_imbalance", seed=95, rate=200, duration=30, yaw_spin=True,
      effect_params={"motor": 4, "delta": 0.05}),
    C("v450", "hinge-x", "pendulum_offset", seed=65, rate=200, duration=30, mag=0.3, no_rates=True),
    # ---- ground effect: low hover ----
    C("v450", "free", "ground_effect", seed=1, rate=200, duration=30, mag=1.0),
    C("heavy", "free", "ground_effect", seed=98, rate=200, duration=30, effect_params={"R_p": 0.2}, zc=0.35, zamp=0.25),
    C("heavy", "free", "ground_effect", seed=97, rate=200, duration=30, effect_params={"R_p": 0.2}),
    # ---- moderate effects in logs without velocity (or rate) columns at 100 Hz ----
    C("v450", "free", "linear_drag", seed=56, rate=100, duration=20, mag=0.3, no_vel=True),
    C("v450", "free", "quadratic_drag", seed=57, rate=100, duration=20, mag=0.5, no_vel=True),
    C("v450", "free", "motor_lag", seed=58, rate=100, duration=20, mag=0.4, no_vel=True),
    C("v450", "free", "battery_sag", seed=59, rate=100, duration=20, mag=0.5, no_vel=True),
    C("v450", "free", "wind", seed=60, rate=100, duration=20, mag=0.3, no_vel=True),
    C("v450", "hinge-x", "bearing_friction", seed=66, rate=100, duration=30, mag=0.5, no_rates=True),
    # the same recipes with the velocity / rate columns (control)
    C("v450", "free", "linear_drag", seed=56, rate=100, duration=20, mag=0.3),
    C("v450", "free", "motor_lag", seed=58, rate=100, duration=20, mag=0.4),
    C("v450", "free", "battery_sag", seed=59, rate=100, duration=20, mag=0.5),
    C("v450", "hinge-x", "bearing_friction", seed=66, rate=100, duration=30, mag=0.5),
]

OPTS = ["vehicle", "rig", "effect", "mag", "effect_params", "seed", "rate", "duration", "no_vel", "no_rates",
        "yaw_spin", "jitter", "exc", "t0", "zc", "zamp", "rotors_off", "drop"]


def recipe(c, out="LOG.csv", pout="P.json"):
    a = ["python3", "tests/independent/gen.py"]
    for k in OPTS:
        if k not in c:
            continue
        v = c[k]
        flag = "--" + k.replace("_", "-")
        if isinstance(v, bool):
            if v:
                a.append(flag)
        elif isinstance(v, dict):
            a += [flag, json.dumps(v)]
        else:
            a += [flag, str(v)]
    a += ["--out", out, "--params-out", pout]
    return " ".join(shlex.quote(x) for x in a)


def fmt(v):
    if isinstance(v, list):
        return "[" + ", ".join("%.3g" % x for x in v) + "]"
    if isinstance(v, float):
        return "%.3g" % v
    return str(v)


def main():
    ap = argparse.ArgumentParser()
    default_bin = os.path.join(os.environ.get("CARGO_TARGET_DIR", os.path.join(HERE, "..", "..", "target")), "debug", "quadlab")
    ap.add_argument("--quadlab", default=os.environ.get("QUADLAB", default_bin),
                    help="the quadlab binary (default: the target dir's debug build)")
    ap.add_argument("--keep", default=None, help="directory to keep the logs in")
    ap.add_argument("--only", default=None, help="run only cases whose label contains this")
    ap.add_argument("-v", action="store_true")
    a = ap.parse_args()
    d = a.keep or tempfile.mkdtemp(prefix="quadlab-indep-")
    os.makedirs(d, exist_ok=True)
    labels = ["none"] + gen.EFFECT_NAMES
    conf = {}
    wrong = []
    t_start = time.time()
    print("%-3s %-9s %-8s %-16s %5s %-6s | %-16s %6s | fitted vs truth" % (
        "#", "vehicle", "rig", "hidden", "Hz", "novel", "verdict", "gain"))
    for i, c in enumerate(CASES):
        label = "%s/%s/%s/%d" % (c["vehicle"], c["rig"], c["effect"], c.get("seed", 1))
        if a.only and a.only not in label:
            continue
        log = os.path.join(d, "case%02d.csv" % i)
        pf = os.path.join(d, "case%02d.json" % i)
        kw = {k: c[k] for k in OPTS if k in c and k not in ("vehicle", "rig", "effect", "drop")}
        model, rows, hidden, _ = gen.generate(c["vehicle"], c["rig"], c["effect"], **kw)
        for r in rows:
            r.pop("vbat", None)
            for col in c.get("drop", "").split(","):
                r.pop(col, None)
        gen.write_log(log, rows, c["rig"])
        json.dump(model, open(pf, "w"), indent=1)
        p = subprocess.run([a.quadlab, "diagnose", log, "--params", pf, "--json"], capture_output=True, text=True)
        if p.returncode != 0:
            verdict, res = "ERROR", {}
            print("   quadlab failed:", p.stderr.strip())
        else:
            res = json.loads(p.stdout)
            verdict = res.get("verdict")
        truth = c["effect"]
        conf[(truth, verdict)] = conf.get((truth, verdict), 0) + 1
        ok = verdict == truth
        # fitted parameters of the true effect's candidate
        fitted = ""
        if hidden:
            cand = [e for e in res.get("effects", []) if e.get("name") == truth]
            tp = hidden[truth]
            if cand:
                fp = cand[0].get("params", {})
                fitted = "; ".join("%s %s (true %s)" % (k, fmt(fp.get(k)), fmt(tp[k])) for k in tp)
                fitted += "  cand-gain %.3f" % cand[0].get("gain", float("nan"))
            else:
                fitted = "not among candidates; true %s" % json.dumps(tp)
        print("%-3d %-9s %-8s %-16s %5g %-6.6s | %-16s %6.3f | %s%s" % (
            i, c["vehicle"], c["rig"], truth, c.get("rate", 200), ("novel" if c.get("no_vel") else "") + ("norate" if c.get("no_rates") else "") + ("sparse" if c.get("drop") else ""),
            verdict, res.get("gain", float("nan")), fitted, "" if ok else "   <-- WRONG"))
        if a.v or not ok:
            top = res.get("effects", [])[:3]
            print("      top: " + ", ".join("%s(gain %.3f, score %.1f)" % (e["name"], e.get("gain", 0), e.get("score", 0))
                                         for e in top))
        if not ok:
            wrong.append((i, c, verdict, res))
    # confusion matrix
    print("\nconfusion matrix (rows: hidden effect, columns: verdict)")
    cols = [l for l in labels + ["ERROR"] if any(k[1] == l for k in conf)]
    extra = sorted(set(k[1] for k in conf) - set(cols))
    cols += extra
    short = {l: l[:8] for l in cols}
    print("%-16s " % "" + " ".join("%8s" % short[l] for l in cols))
    for r in labels:
        if not any(k[0] == r for k in conf):
            continue
        print("%-16s " % r + " ".join("%8s" % (conf.get((r, l), "") or ".") for l in cols))
    n = sum(conf.values())
    print("\n%d/%d verdicts right, %.0f s" % (n - len(wrong), n, time.time() - t_start))
    for i, c, v, res in wrong:
        print("\nWRONG case %d: hidden %s, verdict %s" % (i, c["effect"], v))
        print("  recipe: " + recipe(c))
        print("  then:   quadlab diagnose LOG.csv --params P.json --json")
        print("  explanation: " + str(res.get("explanation", ""))[:400])
    if not a.keep:
        import shutil
        shutil.rmtree(d, ignore_errors=True)
    return 1 if wrong else 0


if __name__ == "__main__":
    sys.exit(main())
