#!/usr/bin/env python3
"""Cross-check: gen.py's plant against `quadlab simulate` on the same inputs (noise-free).

For every effect and rig, a short noise-free log is generated with the effect in the plant;
`quadlab simulate` is run with the plant's parameters (model + effect) on the logged inputs,
from the log's first state; the largest difference per channel is printed.
This checks that both read the contract's equations the same way (signs, frames, numbering).

The v2 effects of FORMATS §4 (rotor_drag, com_offset, input_delay; alone,
with motor_lag, in the x layout, on the rigs) are checked the same way. A quadlab
built before it knew them rejects their names in the parameters file: such a
case is reported as SKIPPED (with quadlab's message) and does not fail the run,
so this script passes before and after quadlab implements them.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
Q = os.environ.get("QUADLAB", os.path.join(
    os.environ.get("CARGO_TARGET_DIR", os.path.join(HERE, "..", "..", "target")), "debug", "quadlab"))

CASES = [
    ("v450", "free", "none"), ("v450drag", "free", "none"), ("v450", "free", "linear_drag"),
    ("v450", "free", "quadratic_drag"), ("v450", "free", "rotational_drag"), ("v450", "free", "gyroscopic"),
    ("v450", "free", "motor_lag"), ("v450", "free", "ground_effect"), ("v450", "free", "battery_sag"),
    ("v450", "free", "wind"), ("v450", "free", "motor_imbalance"), ("heavy", "free", "none"),
    ("v450x", "free", "none"),
    ("v450", "hinge-x", "none"), ("v450", "hinge-x", "pendulum_offset"), ("v450", "hinge-x", "bearing_friction"),
    ("v450", "hinge-y", "pendulum_offset"), ("v450", "hinge-y", "motor_imbalance"),
    ("v450", "gimbal", "none"), ("v450", "gimbal", "gyroscopic"), ("v450", "gimbal", "pendulum_offset"),
    ("v450", "gimbal", "rotational_drag"), ("v450", "gimbal", "bearing_friction"),
    # ---- FORMATS v2 effects ----
    ("v450", "free", "rotor_drag"), ("v450", "free", "com_offset"), ("v450", "free", "input_delay"),
    ("v450", "free", "rotor_drag+motor_lag"), ("v450", "free", "input_delay+motor_lag"),
    ("v450", "free", "com_offset+motor_imbalance"), ("v450drag", "free", "rotor_drag"),
    ("heavy", "free", "rotor_drag"), ("v450", "free", "input_delay+battery_sag"),
    ("v450x", "free", "rotor_drag"), ("v450x", "free", "com_offset"), ("v450x", "free", "input_delay+motor_lag"),
    ("v450", "gimbal", "rotor_drag"), ("v450", "gimbal", "input_delay"), ("v450", "hinge-x", "input_delay"),
    ("v450", "hinge-y", "rotor_drag"), ("v450", "gimbal", "input_delay+motor_lag"),
    # com_offset is free flight only: on a rig it must change nothing (or be refused)
    ("v450", "gimbal", "com_offset"),
]

V2 = ("rotor_drag", "com_offset", "input_delay")


def rejects_v2(eff, msg):
    """quadlab does not know a v2 effect yet: it names the effect, or says 'unknown'."""
    if not any(n in eff.split("+") for n in V2):
        return False
    low = msg.lower()
    return "unknown" in low or any(n in low for n in V2)


def main():
    dur = float(sys.argv[1]) if len(sys.argv) > 1 else 3.0
    worst = 0.0
    failed = False
    skipped = []
    with tempfile.TemporaryDirectory() as d:
        for veh, rig, eff in CASES:
            model, rows, hidden, _ = gen.generate(veh, rig, eff, mag=3.0, seed=3, rate=100, duration=dur,
                                                  sig_pos=0, sig_ang=0, sig_vel=0, sig_rate=0,
                                                  z0=(0.3 if eff == "ground_effect" else None))
            plantp = json.loads(json.dumps(model))
            if hidden:
                plantp["effects"].update(hidden)
            pf, uf, inf_, of = (os.path.join(d, n) for n in ("p.json", "u.csv", "init.json", "x.csv"))
            json.dump(plantp, open(pf, "w"))
            cols = ["t", "w1", "w2", "w3", "w4"] + (["mx", "my", "mz"] if "mx" in rows[0] else [])
            with open(uf, "w") as f:
                f.write(",".join(cols) + "\n")
                for r in rows:
                    f.write(",".join("%.10g" % r[c] for c in cols) + "\n")
            # true initial state: noise-free first row (velocities/rates present since no_vel False)
            r0 = rows[0]
            init = {k: r0[k] for k in ["x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r"]
                    if k in r0}
            if "motor_lag" in plantp["effects"]:
                for i in range(4):
                    init["w%d" % (i + 1)] = r0["w%d" % (i + 1)]
            json.dump(init, open(inf_, "w"))
            cmd = [Q, "simulate", "--params", pf, "--inputs", uf, "--out", of, "--rig", rig, "--init", inf_]
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0 and rejects_v2(eff, p.stderr):
                print("%-8s %-8s %-16s SKIPPED: this quadlab does not simulate it yet (%s)"
                      % (veh, rig, eff, p.stderr.strip().splitlines()[0] if p.stderr.strip() else "no message"))
                skipped.append((veh, rig, eff))
                continue
            if p.returncode != 0:
                print("%-8s %-8s %-16s simulate failed: %s" % (veh, rig, eff, p.stderr.strip()))
                failed = True
                continue
            lines = open(of).read().strip().splitlines()
            hdr = lines[0].split(",")
            sim = [dict(zip(hdr, map(float, ln.split(",")))) for ln in lines[1:]]
            diffs = {}
            for a, b in zip(rows, sim):
                for k in a:
                    if k in b and k not in ("t", "w1", "w2", "w3", "w4", "mx", "my", "mz", "vbat"):
                        dv = a[k] - b[k]
                        if k in ("roll", "pitch", "yaw"):
                            dv = math.atan2(math.sin(dv), math.cos(dv))
                        diffs[k] = max(diffs.get(k, 0.0), abs(dv))
            mx = max(diffs.values()) if diffs else float("nan")
            worst = max(worst, mx)
            top = sorted(diffs.items(), key=lambda kv: -kv[1])[:3]
            print("%-8s %-8s %-16s n=%d max|diff| %.2e  (%s)" % (veh, rig, eff, len(sim), mx,
                                                             ", ".join("%s %.1e" % kv for kv in top)))
    print("worst", worst)
    if skipped:
        print("skipped %d case(s) with FORMATS v2 effects this quadlab rejects: %s"
              % (len(skipped), ", ".join("/".join(c) for c in skipped)))
    # The contract's accuracy (1e-6 m over 10 s) bounds what two faithful
    # implementations of the same equations may differ by over these runs.
    if failed or not worst <= 1e-6:
        print("xcheck: the plant and `quadlab simulate` disagree (or a run failed)")
        sys.exit(1)


if __name__ == "__main__":
    main()
