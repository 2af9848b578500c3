#!/usr/bin/env python3
"""Run quadlab diagnose on independently generated logs; print a confusion matrix.

  python3 tests/independent/run.py [--quadlab PATH] [--keep DIR] [--only SUBSTR] [-v]
                                   [--groups v1|all|GROUP,GROUP,...] [--list]

Every case is a recipe for gen.py (printed as its command line on a wrong verdict).
Exit status: 0 when every verdict is right but the known misses, 1 otherwise. A
known miss is a case that carries its reason (`known`): its wrong verdict is
counted as wrong and printed with the reason, but it does not fail the run
(`--strict` makes it fail too); one that comes right is printed as such.

Groups (`--groups`, default v1; CI runs all):
  v1          the original 67 (FORMATS v1 effects)
  v2-effects  each FORMATS v2 effect alone (rotor_drag, com_offset, input_delay),
              free flight, gimbal (rotor_drag, input_delay; com_offset is free flight only)
  x           the v2 effects in the x layout
  pairs       look-alikes (issue 14 item 3): rotor_drag vs linear_drag, com_offset vs
              motor_imbalance, input_delay vs motor_lag; each with its look-alike in the
              baseline model, matched pairs on the same seed, and both hidden together
  weak        effects at 2-3x the noise floor (gen.signature; issue 13 item 6), short logs
              11-20 s at 50-250 Hz, gimbal and x layout
  short       moderate effects in short logs (11-20 s) at 50-250 Hz
  two         two unrelated effects hidden at once
  none        more logs with nothing hidden: seeds, rates, short logs, v2 baselines

A case hides one effect (`effect`: its name) or several (`a+b`). With one, the
verdict must name it; with several, the verdict must be one of them and the
others must follow it at the top of `effects` (or be in `extended_effects`),
FORMATS §5. A `weak` case gives `snr` instead of `mag`: the magnitude
is scaled until gen.signature() (the baseline's 0.5 s open-loop error against
the truth, RMS over the measured channels' samples, in units of each channel's
noise sigma, the largest channel) equals it; the printed recipe holds the mag.
"""
import argparse
import atexit
import json
import os
import shlex
import shutil
import signal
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
    # ======== group v1: the original 67 (the default CI set) ========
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
for _c in CASES:
    _c["group"] = "v1"


def G(group, *cases):
    for c in cases:
        c["group"] = group
    return list(cases)


# Magnitudes: --mag 1 is gen.default_effect's value (rotor_drag: k_d = 8.1e-5 kg/rad
# on v450, a linear drag of 0.2 kg/s at hover; com_offset: |r_c| = 4.3 mm; input_delay:
# 20 ms). The seeds 101.. are new, so no v2 case repeats a v1 log.
CASES += G(
    "v2-effects",
    C("v450", "free", "rotor_drag", seed=101, rate=200, duration=30, mag=1.0),
    C("heavy", "free", "rotor_drag", seed=102, rate=100, duration=30, mag=1.0, no_vel=True),
    # fast yaw: rotor drag's yaw moment -k_d L^2 r sum(w) (test_gen.py) stands out
    C("v450", "free", "rotor_drag", seed=103, rate=250, duration=30, mag=1.0, exc=1.5, yaw_spin=True),
    C("v450", "gimbal", "rotor_drag", seed=104, rate=200, duration=30, mag=1.0),
    C("v450", "free", "com_offset", seed=105, rate=200, duration=30, mag=1.0),
    C("heavy", "free", "com_offset", seed=106, rate=100, duration=30, effect_params={"r_c": [-0.003, 0.004]}),
    C("v450", "free", "com_offset", seed=107, rate=200, duration=30, mag=0.5, yaw_spin=True, no_vel=True),
    C("v450", "free", "input_delay", seed=108, rate=200, duration=30, mag=1.0),
    C("heavy", "free", "input_delay", seed=109, rate=100, duration=30, mag=1.5, no_vel=True),
    C("v450", "gimbal", "input_delay", seed=110, rate=250, duration=30, mag=1.0),
    C("v450", "hinge-x", "input_delay", seed=111, rate=200, duration=30, mag=1.0),
    # the delay also holds back the logged external moments (bench, rotors off)
    C("v450", "gimbal", "input_delay", seed=112, rate=200, duration=30, mag=1.5, rotors_off=True),
)
CASES += G(
    "x",
    C("v450x", "free", "rotor_drag", seed=131, rate=200, duration=30, mag=1.0),
    C("v450x", "free", "com_offset", seed=132, rate=200, duration=30, mag=1.0),
    C("v450x", "free", "input_delay", seed=133, rate=200, duration=30, mag=1.0),
)
# What tells each pair apart (FORMATS §4): rotor_drag grows with rotor speed,
# acts in the body frame and adds moments in rotations (yaw damping -k_d L^2 r sum(w),
# roll/pitch damping through k_z), linear_drag is a fixed inertial A; com_offset keeps
# the yaw balance and the total thrust, motor_imbalance changes both; input_delay
# shifts the response, motor_lag smooths it.
CASES += G(
    "pairs",
    # look-alike in the baseline model (and the plant), the other one hidden
    C("v450drag", "free", "rotor_drag", seed=141, rate=200, duration=30, mag=1.0),
    C("v450rd", "free", "linear_drag", seed=142, rate=200, duration=30, mag=1.0),
    C("v450imb", "free", "com_offset", seed=143, rate=200, duration=30, mag=1.0),
    C("v450com", "free", "motor_imbalance", seed=144, rate=200, duration=30, mag=1.0),
    C("v450lag", "free", "input_delay", seed=145, rate=200, duration=30, mag=1.0),
    C("v450delay", "free", "motor_lag", seed=146, rate=200, duration=30, mag=1.0),
    # matched pairs, same seed: the same hover moment / the same drag at hover / the same time scale
    # com_offset dx = -4.5 mm: tau_y = dx*T = -0.021 N*m; motor 3 at delta -8 %: tau_y = L(f3 - f1) = -0.021 N*m
    C("v450", "free", "com_offset", seed=147, rate=200, duration=30, effect_params={"r_c": [-0.0045, 0.0]}),
    C("v450", "free", "motor_imbalance", seed=147, rate=200, duration=30, effect_params={"motor": 3, "delta": -0.08}),
    # rotor_drag mag 1 is 0.2 kg/s at hover in x, y and 0.1 in z: linear_drag A = [0.2, 0.2, 0.1]
    C("v450", "free", "rotor_drag", seed=148, rate=200, duration=30, mag=1.0),
    C("v450", "free", "linear_drag", seed=148, rate=200, duration=30, effect_params={"A": [0.2, 0.2, 0.1]}),
    # 30 ms each
    C("v450", "free", "input_delay", seed=149, rate=200, duration=30, effect_params={"delay": 0.03}),
    C("v450", "free", "motor_lag", seed=149, rate=200, duration=30, effect_params={"tau_m": 0.03}),
    C("v450", "gimbal", "input_delay", seed=150, rate=200, duration=30, effect_params={"delay": 0.03}),
    C("v450", "gimbal", "motor_lag", seed=150, rate=200, duration=30, effect_params={"tau_m": 0.03}),
    # both hidden together
    C("v450", "free", "rotor_drag+linear_drag", seed=151, rate=200, duration=30, mag=1.0),
    C("v450", "free", "com_offset+motor_imbalance", seed=152, rate=200, duration=30, mag=1.0,
      effect_params={"motor_imbalance": {"motor": 3}}),
    C("v450", "free", "input_delay+motor_lag", seed=153, rate=200, duration=30, mag=1.0),
    # a weaker look-alike in the baseline than the vehicles v450*'s: the hidden one on top
    C("v450", "free", "rotor_drag", seed=154, rate=100, duration=20, mag=0.5,
      baseline_effects={"linear_drag": {"A": [0.1, 0.1, 0.05]}}),
    C("v450", "gimbal", "input_delay", seed=155, rate=200, duration=20, mag=1.0,
      baseline_effects={"motor_lag": {"tau_m": 0.03}}),
)
# weak: snr = 2.5 (or 2-3) in the units of gen.signature; magnitudes at snr 2.5 on
# v450, 100 Hz, 15 s (seed 5) were: rotor_drag 0.16, com_offset 0.013 (0.06 mm: a
# constant moment shows fast in an open-loop 0.5 s), input_delay 0.17 (3.4 ms),
# linear_drag 0.35, motor_lag 0.065, motor_imbalance 0.015, wind 0.16, battery_sag 0.25.
CASES += G(
    "weak",
    C("v450", "free", "rotor_drag", seed=161, rate=100, duration=20, snr=2.5),
    C("v450", "free", "rotor_drag", seed=162, rate=250, duration=12, snr=3.0, yaw_spin=True),
    C("v450", "free", "com_offset", seed=163, rate=100, duration=15, snr=2.5),
    C("v450", "free", "com_offset", seed=164, rate=50, duration=20, snr=3.0),
    C("v450", "free", "input_delay", seed=165, rate=200, duration=15, snr=2.5),
    # A 2.0 ms delay at 150 Hz is a third of a sample: to first order a lag tau
    # and a delay d both shift the thrust by -tau*dT/dt, and they part only at
    # second order (tau^2 against d^2/2 times the thrust's second derivative);
    # quadlab fits a lag of 2.04 ms, 0.001 apart in gain, and says the log
    # cannot tell the two apart. Kept in the suite and printed, not hidden.
    C("v450", "free", "input_delay", seed=166, rate=150, duration=11, snr=3.0,
      known="a delay of a third of a sample, which this log does not tell from a lag"),
    C("v450", "free", "linear_drag", seed=167, rate=100, duration=20, snr=2.5),
    C("v450", "free", "motor_lag", seed=168, rate=200, duration=15, snr=2.5),
    C("v450", "free", "motor_imbalance", seed=169, rate=50, duration=20, snr=2.5),
    C("v450", "free", "wind", seed=170, rate=100, duration=15, snr=2.5),
    C("v450", "free", "battery_sag", seed=171, rate=100, duration=20, snr=3.0),
    C("v450drag", "free", "rotor_drag", seed=172, rate=100, duration=20, snr=3.0),
    C("v450lag", "free", "input_delay", seed=173, rate=200, duration=15, snr=3.0),
    C("v450imb", "free", "com_offset", seed=174, rate=100, duration=15, snr=3.0),
    C("v450", "gimbal", "rotor_drag", seed=175, rate=200, duration=15, snr=2.5),
    C("v450", "gimbal", "input_delay", seed=176, rate=100, duration=15, snr=2.5),
    C("v450", "gimbal", "motor_lag", seed=177, rate=100, duration=15, snr=2.5),
    C("v450x", "free", "com_offset", seed=178, rate=100, duration=15, snr=2.5),
    # (effect_params of a weak case must leave the magnitude to snr: here only the rotor)
    C("v450x", "free", "motor_imbalance", seed=179, rate=100, duration=15, snr=2.5,
      effect_params={"motor": 1}),
    C("v450", "free", "input_delay+rotor_drag", seed=180, rate=100, duration=20, snr=3.0),
)
CASES += G(
    "short",
    C("v450", "free", "rotor_drag", seed=181, rate=50, duration=12, mag=1.0),
    C("v450", "free", "com_offset", seed=182, rate=50, duration=11, mag=1.0),
    C("v450", "free", "input_delay", seed=183, rate=250, duration=11, mag=1.0),
    C("v450", "free", "input_delay", seed=184, rate=50, duration=15, mag=1.5),
    C("heavy", "free", "rotor_drag", seed=185, rate=150, duration=15, mag=1.0),
    C("v450", "gimbal", "input_delay", seed=186, rate=50, duration=20, mag=1.0),
)
CASES += G(
    "two",
    C("v450", "free", "rotor_drag+wind", seed=191, rate=200, duration=30, mag=1.0),
    C("v450", "free", "input_delay+motor_imbalance", seed=192, rate=200, duration=30, mag=1.0),
    C("v450", "free", "com_offset+linear_drag", seed=193, rate=100, duration=20, mag=1.0),
    C("v450x", "free", "rotor_drag+motor_lag", seed=194, rate=200, duration=20, mag=1.0),
    C("v450", "gimbal", "input_delay+bearing_friction", seed=195, rate=200, duration=30, mag=1.0),
    C("heavy", "free", "com_offset+battery_sag", seed=196, rate=100, duration=30, mag="1,1.5"),
)
CASES += G(
    "none",
    C("v450", "free", "none", seed=201, rate=50, duration=20),
    C("v450", "free", "none", seed=202, rate=150, duration=11),
    C("v450", "free", "none", seed=203, rate=250, duration=15, yaw_spin=True),
    C("heavy", "free", "none", seed=204, rate=100, duration=12, no_vel=True),
    C("v450x", "free", "none", seed=205, rate=100, duration=15),
    C("v450", "gimbal", "none", seed=206, rate=100, duration=15),
    C("v450", "gimbal", "none", seed=207, rate=50, duration=20),
    C("v450drag", "free", "none", seed=208, rate=200, duration=15),
    # the v2 effects in the baseline, nothing hidden
    C("v450rd", "free", "none", seed=209, rate=100, duration=20),
    C("v450lag", "free", "none", seed=210, rate=200, duration=15),
    C("v450delay", "free", "none", seed=211, rate=100, duration=20),
    C("v450com", "free", "none", seed=212, rate=100, duration=15),
    C("v450imb", "free", "none", seed=213, rate=200, duration=15),
    C("v450", "free", "none", seed=214, rate=100, duration=18, jitter=0.2, t0=3.0),
)
GROUPS = ["v1", "v2-effects", "x", "pairs", "weak", "short", "two", "none"]

OPTS = ["vehicle", "rig", "effect", "mag", "effect_params", "seed", "rate", "duration", "no_vel", "no_rates",
        "yaw_spin", "jitter", "exc", "t0", "zc", "zamp", "rotors_off", "drop", "baseline_effects"]


SNR_HORIZON = [0.5]  # s; --snr-horizon


def make_log(c):
    """gen.generate for a case; a case with `snr` has its magnitude scaled (the
    same for each of its effects) until gen.signature() equals snr, within 10 %.
    Returns (model, rows, hidden, info, snr or None); sets c["mag"] for the recipe."""
    kw = {k: c[k] for k in OPTS if k in c and k not in ("vehicle", "rig", "effect", "drop")}
    if "snr" not in c:
        model, rows, hidden, info = gen.generate(c["vehicle"], c["rig"], c["effect"], **kw)
        return model, rows, hidden, info, None
    mag = c.get("mag", 1.0)
    for _ in range(4):
        kw["mag"] = mag
        model, rows, hidden, info = gen.generate(c["vehicle"], c["rig"], c["effect"], **kw)
        snr, _ = gen.signature(model, c["rig"], info, horizon=SNR_HORIZON[0], no_vel=c.get("no_vel", False),
                               no_rates=c.get("no_rates", False))
        if abs(snr / c["snr"] - 1) < 0.1 or snr <= 0:
            break
        mag = float("%.3g" % (mag * c["snr"] / snr))  # the error is near linear in a small magnitude
    c["mag"] = mag
    return model, rows, hidden, info, snr


def names_of(effect):
    return gen.split_effects(effect)


def judge(c, res):
    """Right verdict? One hidden effect: it. Several: the verdict is one of them and
    the others follow it at the top of `effects` or are in `extended_effects`."""
    verdict = res.get("verdict")
    want = names_of(c["effect"])
    if not want:
        return verdict == "none"
    if len(want) == 1:
        return verdict == want[0]
    if verdict not in want:
        return False
    top = [e.get("name") for e in res.get("effects", [])[:len(want)]]
    ext = res.get("extended_effects", []) or []
    return all(n in top or n in ext for n in want)


def evidence(e):
    """The score a verdict thresholds: the robust score of the held-out predictions or,
    where the equation error judges the candidate (`eq_judges`), its held-out equation
    error's robust score, whichever is higher (FORMATS §5); `score` from a quadlab
    without those keys."""
    if "robust_score" not in e:
        return e.get("score")
    r = e["robust_score"]
    if e.get("eq_judges"):
        r = max(r, e.get("eq_robust_score", r))
    return r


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
        elif isinstance(v, (list, tuple)):
            a += [flag, ",".join(str(x) for x in v)]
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
    ap.add_argument("--groups", default="v1",
                    help="comma-separated case groups, or all (default v1; CI runs all): " + ", ".join(GROUPS))
    ap.add_argument("--list", action="store_true", help="list the selected cases' recipes and exit")
    ap.add_argument("--snr", action="store_true", help="print gen.signature() for every case, not only weak ones")
    ap.add_argument("--snr-horizon", type=float, default=0.5,
                    help="horizon (s) of gen.signature, which sets the weak cases' magnitudes (default 0.5)")
    ap.add_argument("--strict", action="store_true",
                    help="fail on the known misses too (cases with a `known` reason)")
    ap.add_argument("-v", action="store_true")
    a = ap.parse_args()
    SNR_HORIZON[0] = a.snr_horizon
    groups = GROUPS if a.groups == "all" else [g for g in a.groups.split(",") if g]
    bad = [g for g in groups if g not in GROUPS]
    if bad:
        ap.error("unknown group(s) %s; groups: %s, all" % (", ".join(bad), ", ".join(GROUPS)))
    if a.list:
        for i, c in enumerate(CASES):
            if c["group"] in groups:
                print("%-3d %-10s %s" % (i, c["group"], recipe(c) + ("   # snr %g" % c["snr"] if "snr" in c else "")))
        return 0
    d = a.keep or tempfile.mkdtemp(prefix="quadlab-indep-")
    os.makedirs(d, exist_ok=True)
    if not a.keep:
        # Removed however the run ends (interrupted or stopped included).
        atexit.register(shutil.rmtree, d, ignore_errors=True)
        signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    labels = ["none"] + gen.EFFECT_NAMES
    conf = {}
    wrong = []
    known = []   # (case, reason, right?) of the known misses run
    trues = []   # (score, gain, case, name, snr) of each hidden effect's candidate
    falses = []  # (score, gain, case, name) of the strongest candidate on a `none` log
    t_start = time.time()
    print("%-3s %-9s %-8s %-16s %5s %-6s | %-16s %6s | fitted vs truth" % (
        "#", "vehicle", "rig", "hidden", "Hz", "novel", "verdict", "gain"))
    for i, c in enumerate(CASES):
        if c["group"] not in groups:
            continue
        label = "%s/%s/%s/%d" % (c["vehicle"], c["rig"], c["effect"], c.get("seed", 1))
        if a.only and a.only not in label:
            continue
        log = os.path.join(d, "case%02d.csv" % i)
        pf = os.path.join(d, "case%02d.json" % i)
        model, rows, hidden, info, snr = make_log(c)
        if snr is None and a.snr:
            snr, _ = gen.signature(model, c["rig"], info, horizon=SNR_HORIZON[0], no_vel=c.get("no_vel", False),
                                   no_rates=c.get("no_rates", False))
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
        ok = verdict != "ERROR" and judge(c, res)
        # fitted parameters of the true effects' candidates
        fitted = ""
        cands = {}
        for e in res.get("effects", []):
            cands.setdefault(e.get("name"), e)
        if hidden:
            parts = []
            for name, tp in hidden.items():
                cand = cands.get(name)
                if cand:
                    fp = cand.get("params", {})
                    parts.append("; ".join("%s %s (true %s)" % (k, fmt(fp.get(k)), fmt(tp[k])) for k in tp)
                                 + "  cand-gain %.3f" % cand.get("gain", float("nan")))
                    trues.append((evidence(cand), cand.get("gain"), i, name, snr))
                else:
                    parts.append("%s not among candidates; true %s" % (name, json.dumps(tp)))
                    trues.append((None, None, i, name, snr))
            fitted = " | ".join(parts)
        elif res.get("effects"):
            # the strongest false candidate on a log with nothing hidden (of those that
            # predict better at all, where there are any: the verdict needs a gain)
            pool = [e for e in res["effects"] if e.get("gain", 0) > 0] or res["effects"]
            best = max(pool, key=lambda e: (evidence(e) if evidence(e) is not None else -1e300,
                                            e.get("gain", -1e300)))
            falses.append((evidence(best), best.get("gain"), i, best.get("name")))
        print("%-3d %-9s %-8s %-16s %5g %-6.6s | %-16s %6.3f | %s%s%s" % (
            i, c["vehicle"], c["rig"], truth, c.get("rate", 200), ("novel" if c.get("no_vel") else "") + ("norate" if c.get("no_rates") else "") + ("sparse" if c.get("drop") else ""),
            verdict, res.get("gain", float("nan")), ("snr %.2f mag %s  " % (snr, fmt(c.get("mag", 1.0)))) if snr is not None else "",
            fitted, "" if ok else "   <-- WRONG" + (" (known miss: %s)" % c["known"] if c.get("known") else "")))
        if a.v or not ok:
            top = res.get("effects", [])[:3]
            print("      top: " + ", ".join("%s(gain %.3f, score %.1f)" % (e["name"], e.get("gain", 0), e.get("score", 0) or 0)
                                         for e in top))
        if c.get("known"):
            known.append((i, c["known"], ok))
        if not ok:
            wrong.append((i, c, verdict, res))
    # confusion matrix (rows: hidden, columns: verdict)
    print("\nconfusion matrix (rows: hidden effect, columns: verdict)")
    rows_l = [l for l in labels if any(k[0] == l for k in conf)]
    rows_l += sorted(set(k[0] for k in conf) - set(rows_l))  # several hidden at once: a+b
    cols = [l for l in labels + ["ERROR"] if any(k[1] == l for k in conf)]
    extra = sorted(set(str(k[1]) for k in conf) - set(cols))
    cols += extra
    short = {l: str(l)[:8] for l in cols}
    wr = max([16] + [len(r) for r in rows_l])
    print("%-*s " % (wr, "") + " ".join("%8s" % short[l] for l in cols))
    for r in rows_l:
        print("%-*s " % (wr, r) + " ".join("%8s" % (conf.get((r, l), "") or ".") for l in cols))
    n = sum(conf.values())
    # margin: the weakest true effect against the strongest false one on `none` logs
    if trues and falses:
        weak_ids = set(i for i, c in enumerate(CASES) if c["group"] == "weak")
        pool = [t for t in trues if t[2] in weak_ids] or trues
        what = "weak cases" if any(t[2] in weak_ids for t in trues) else "all cases with hidden effects"
        have_score = all(t[0] is not None for t in pool) and all(f[0] is not None for f in falses)
        key = 0 if have_score else 1
        wt = min(pool, key=lambda t: -1e300 if t[key] is None else t[key])
        sf = max(falses, key=lambda f: -1e300 if f[key] is None else f[key])
        print("\nmargin (%s, by %s): weakest true effect %s in case %d: score %s, gain %s%s;"
              % (what, "the verdict's score" if have_score else "gain", wt[3], wt[2], fmt(wt[0]), fmt(wt[1]),
                 "" if wt[4] is None else ", snr %.2f" % wt[4]))
        print("  strongest false candidate on none logs: %s in case %d: score %s, gain %s"
              % (sf[3], sf[2], fmt(sf[0]), fmt(sf[1])))
        if wt[key] is not None and sf[key] is not None:
            ratio = ("  ratio %.3g" % (wt[key] / sf[key])) if sf[key] > 0 else ""
            print("  margin %s (%s)%s" % (fmt(wt[key] - sf[key]),
                                          "separable" if wt[key] > sf[key] else "NOT separable by one threshold", ratio))
        else:
            print("  margin: a true effect is not among the candidates")
    print("\n%d/%d verdicts right (groups %s), %.0f s" % (n - len(wrong), n, ",".join(groups), time.time() - t_start))
    for i, why, ok in known:
        print("known miss, case %d (%s): %s" % (i, why, "right this time" if ok else "wrong, as known"))
    for i, c, v, res in wrong:
        print("\nWRONG case %d (%s): hidden %s, verdict %s%s" % (i, c["group"], c["effect"], v,
                                                              " (a known miss)" if c.get("known") else ""))
        print("  recipe: " + recipe(c))
        print("  then:   quadlab diagnose LOG.csv --params P.json --json")
        print("  explanation: " + str(res.get("explanation", ""))[:400])
    failing = [w for w in wrong if a.strict or not w[1].get("known")]
    return 1 if failing else 0


if __name__ == "__main__":
    sys.exit(main())
