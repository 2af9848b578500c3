#!/usr/bin/env python3
"""Independent log generator for `quadlab diagnose` (built from docs/FORMATS.md only).

A 6-DOF quadcopter plant (quaternion attitude, fixed-step RK4 with sub-steps
inside each zero-order-hold input interval), its own closed-loop controller
(position PD + altitude PID -> tilt set-points -> attitude PD -> mixer
inverse), bench rigs (hinge-x, hinge-y, gimbal) with a closed-loop attitude
controller and known external moments, and hidden effects in the plant that
the parameters file handed to quadlab does not contain: one, or several
joined by '+' (`--effect rotor_drag+motor_lag`). The vehicle's own effects
(e.g. v450drag's linear drag) are in both the model and the plant, so a
look-alike can sit in the baseline while the other one is hidden.

The v2 effects of FORMATS §4 (rotor_drag, com_offset, input_delay)
are written from the contract's text alone; tests/independent/test_gen.py
checks their defining properties.

Pure Python 3, no numpy.

Usage (one log):
  python3 gen.py --vehicle v450 --rig free --effect motor_lag --mag 1 \
      --seed 1 --rate 200 --duration 30 [--no-vel] [--no-rates] \
      --out LOG.csv --params-out P.json [--truth-out T.json]
  python3 gen.py ... --effect-params '{"tau_m": 0.08}'   # explicit effect parameters
  python3 gen.py ... --effect com_offset+motor_imbalance --mag 1,0.5 \
      --effect-params '{"motor_imbalance": {"motor": 3}}'   # two hidden effects

Vehicles: v450 (450-class, no drag in the model), v450drag (450-class with its
linear drag A=0.25 in the model AND in the plant), heavy (1.2 kg test-bench
vehicle of the test-benches paper, R_H = 0.0185 m), v450x (x layout). Look-alike
baselines (FORMATS v2 section 4; the effect is in the model AND the plant, at
its --mag 1 default): v450rd (rotor_drag), v450lag (motor_lag), v450delay
(input_delay), v450com (com_offset), v450imb (motor_imbalance).
"""
import argparse
import bisect
import json
import math
import random
import sys

# --------------------------------------------------------------------------
# vehicles (FORMATS §2 form)

VEHICLES = {
    "v450": {
        "name": "indep-450", "g": 9.81, "mass": 0.468, "arm": 0.225,
        "k": 2.98e-6, "b": 1.14e-7, "inertia": [4.856e-3, 4.856e-3, 8.801e-3],
        "layout": "plus", "effects": {},
    },
    "v450drag": {
        "name": "indep-450-drag", "g": 9.81, "mass": 0.468, "arm": 0.225,
        "k": 2.98e-6, "b": 1.14e-7, "inertia": [4.856e-3, 4.856e-3, 8.801e-3],
        "layout": "plus", "effects": {"linear_drag": {"A": [0.25, 0.25, 0.25]}},
    },
    "heavy": {
        "name": "indep-1200", "g": 9.81, "mass": 1.2, "arm": 0.225,
        "k": 8.0e-6, "b": 1.48e-7, "inertia": [0.015, 0.015, 0.031],
        "layout": "plus", "effects": {},
    },
    "v450x": {
        "name": "indep-450-x", "g": 9.81, "mass": 0.468, "arm": 0.225,
        "k": 2.98e-6, "b": 1.14e-7, "inertia": [4.856e-3, 4.856e-3, 8.801e-3],
        "layout": "x", "effects": {},
    },
}


def _variant(base, name, effect):
    v = json.loads(json.dumps(VEHICLES[base]))
    v["name"] = name
    v["effects"] = {effect: default_effect(effect, v, 1.0)}
    return v

# default magnitude of each hidden effect at --mag 1 (scaled by vehicle where it matters)
def default_effect(name, veh, mag):
    m = veh["mass"]
    Ixx = veh["inertia"][0]
    s = Ixx / 4.856e-3  # inertia scale
    if name == "linear_drag":
        return {"A": [0.25 * mag * m / 0.468, 0.25 * mag * m / 0.468, 0.15 * mag * m / 0.468]}
    if name == "quadratic_drag":
        return {"K": [0.12 * mag * m / 0.468, 0.12 * mag * m / 0.468, 0.2 * mag * m / 0.468]}
    if name == "rotational_drag":
        return {"K_eta": [1.0e-3 * mag * s, 1.0e-3 * mag * s, 1.5e-3 * mag * s]}
    if name == "gyroscopic":
        return {"J_r": 3.357e-5 * mag * s}
    if name == "motor_lag":
        return {"tau_m": 0.05 * mag}
    if name == "ground_effect":
        return {"R_p": 0.12 * mag}
    if name == "battery_sag":
        return {"sigma": 0.004 * mag}
    if name == "wind":
        return {"F_w": [0.25 * mag * m / 0.468, -0.15 * mag * m / 0.468, 0.0]}
    if name == "motor_imbalance":
        return {"motor": 2, "delta": -0.05 * mag}
    if name == "pendulum_offset":
        return {"d": 0.01 * mag}
    if name == "bearing_friction":
        return {"c": 3.0e-3 * mag * s}
    if name == "rotor_drag":
        # (v2) k_d such that at hover the four rotors' drag 4*w_hover*k_d equals a
        # linear drag of 0.2 kg/s on the 468 g vehicle (issue 13: a Crazyflie's
        # 1e-6 kg/rad at ~2300 rad/s is 0.01 kg/s for 35 g; 450-class vehicles
        # 0.1-0.25 kg/s), scaled with the mass; k_z = k_d/2 (RotorPy's
        # Hummingbird has k_z < k_d).  v450: k_d = 8.1e-5, k_z = 4.0e-5 kg/rad.
        wh = math.sqrt(m * veh.get("g", 9.81) / (4 * veh["k"]))
        kd = 0.2 * (m / 0.468) / (4 * wh) * mag
        return {"k_d": kd, "k_z": 0.5 * kd}
    if name == "com_offset":
        # (v2) 1.6 % / 1.1 % of the 0.225 m arm: |r_c| = 4.3 mm, a moment
        # |r_c|*m*g = 0.020 N*m at hover on v450, a little above the default
        # motor_imbalance (delta -5 % on one rotor: 0.013 N*m)
        L = veh["arm"] / 0.225
        return {"r_c": [0.0035 * mag * L, -0.0025 * mag * L]}
    if name == "input_delay":
        # (v2) 20 ms: radio + ESC + filter latency (issue 14: 2-30 ms on real vehicles)
        return {"delay": 0.02 * mag}
    raise SystemExit("unknown effect " + name)


EFFECT_NAMES = ["linear_drag", "quadratic_drag", "rotational_drag", "gyroscopic",
                "motor_lag", "ground_effect", "battery_sag", "wind",
                "motor_imbalance", "pendulum_offset", "bearing_friction",
                "rotor_drag", "com_offset", "input_delay"]  # the last three: FORMATS v2

VEHICLES["v450rd"] = _variant("v450", "indep-450-rotor-drag", "rotor_drag")
VEHICLES["v450lag"] = _variant("v450", "indep-450-lag", "motor_lag")
VEHICLES["v450delay"] = _variant("v450", "indep-450-delay", "input_delay")
VEHICLES["v450com"] = _variant("v450", "indep-450-com", "com_offset")
VEHICLES["v450imb"] = _variant("v450", "indep-450-imbalance", "motor_imbalance")


def split_effects(effect):
    """'none' -> [], 'a+b' -> ['a', 'b'] (each checked against EFFECT_NAMES)."""
    if effect in (None, "", "none"):
        return []
    names = effect.split("+")
    for n in names:
        if n not in EFFECT_NAMES:
            raise SystemExit("unknown effect " + n)
    if len(set(names)) != len(names):
        raise SystemExit("effect named twice in " + effect)
    return names

# --------------------------------------------------------------------------
# small vector / quaternion helpers (quaternion q = (w, x, y, z), body->inertial)

def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def q_from_euler(roll, pitch, yaw):
    # R = Rz(yaw) Ry(pitch) Rx(roll)  ->  q = qz * qy * qx
    qx = (math.cos(roll / 2), math.sin(roll / 2), 0.0, 0.0)
    qy = (math.cos(pitch / 2), 0.0, math.sin(pitch / 2), 0.0)
    qz = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
    return qmul(qz, qmul(qy, qx))


def q_to_R(q):
    w, x, y, z = q
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))


def R_to_euler(R):
    s = -R[2][0]
    s = max(-1.0, min(1.0, s))
    pitch = math.asin(s)
    roll = math.atan2(R[2][1], R[2][2])
    yaw = math.atan2(R[1][0], R[0][0])
    return roll, pitch, yaw


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


# --------------------------------------------------------------------------
# plant

class Plant:
    """Equations of FORMATS §1 and 4, written independently."""

    def __init__(self, veh, effects, rig):
        self.m = veh["mass"]
        self.g = veh.get("g", 9.81)
        self.L = veh["arm"]
        self.k = veh["k"]
        self.b = veh["b"]
        self.I = list(veh["inertia"])
        self.layout = veh.get("layout", "plus")
        self.eff = effects
        self.rig = rig
        self.spin = (1.0, -1.0, 1.0, -1.0)
        if self.layout == "plus":
            az = [0.0, 90.0, 180.0, 270.0]
        else:
            az = [45.0, 135.0, 225.0, 315.0]
        self.rpos = [(self.L * math.cos(math.radians(a)), self.L * math.sin(math.radians(a))) for a in az]
        # inertia about the pivot on a rig with pendulum offset
        if rig != "free" and "pendulum_offset" in effects:
            d = effects["pendulum_offset"]["d"]
            self.I[0] += self.m * d * d
            self.I[1] += self.m * d * d
        self.kmul = [1.0, 1.0, 1.0, 1.0]
        if "motor_imbalance" in effects:
            mi = effects["motor_imbalance"]
            self.kmul[int(mi["motor"]) - 1] = 1.0 + mi["delta"]
        self.lag = "motor_lag" in effects
        # (v2) com_offset: free flight only (FORMATS §4: on a rig,
        # pendulum_offset says where the centre of mass sits)
        self.com = effects["com_offset"]["r_c"] if (rig == "free" and "com_offset" in effects) else None
        self.rd = effects.get("rotor_drag")
        # (v2) input_delay: handled by advance(), which picks the command in force
        self.delay = effects["input_delay"]["delay"] if "input_delay" in effects else 0.0

    def rotor_drag(self, w, vb, nu):
        """(v2) Sum over the rotors of F_i = -w_i*(k_d*u_ix, k_d*u_iy, k_z*u_iz),
        u_i = v_b + nu x r_i, acting at r_i: returns (body force, body moment).
        r_i are section 1's rotor positions (z = 0, the rotor plane)."""
        kd, kz = self.rd["k_d"], self.rd["k_z"]
        Fb = [0.0, 0.0, 0.0]
        tq = [0.0, 0.0, 0.0]
        for i in range(4):
            ri = (self.rpos[i][0], self.rpos[i][1], 0.0)
            wr = cross(nu, ri)
            u = (vb[0] + wr[0], vb[1] + wr[1], vb[2] + wr[2])
            Fi = (-w[i] * kd * u[0], -w[i] * kd * u[1], -w[i] * kz * u[2])
            c = cross(ri, Fi)
            for j in range(3):
                Fb[j] += Fi[j]
                tq[j] += c[j]
        return Fb, tq

    # state: [x,y,z, vx,vy,vz, qw,qx,qy,qz, p,q,r, w1..w4]
    def deriv(self, t_rel, s, cmd, mext):
        eff = self.eff
        if self.lag:
            w = s[13:17]
        else:
            w = cmd
        sag = 1.0
        if "battery_sag" in eff:
            sag = max(0.0, 1.0 - eff["battery_sag"]["sigma"] * t_rel)
        kk = self.k * sag
        bb = self.b * sag
        f = [kk * self.kmul[i] * w[i] * w[i] for i in range(4)]
        if self.rig == "free" and "ground_effect" in eff:
            Rp = eff["ground_effect"]["R_p"]
            zz = max(s[2], Rp / 2.0)
            fac = 1.0 / (1.0 - (Rp / (4.0 * zz)) ** 2)
            f = [fi * fac for fi in f]
        T = f[0] + f[1] + f[2] + f[3]
        tx = sum(self.rpos[i][1] * f[i] for i in range(4))
        ty = -sum(self.rpos[i][0] * f[i] for i in range(4))
        tz = sum(-self.spin[i] * bb * w[i] * w[i] for i in range(4))
        q = (s[6], s[7], s[8], s[9])
        nu = (s[10], s[11], s[12])
        R = q_to_R(q)
        ds = [0.0] * len(s)
        tq_rd = None
        if self.rd is not None:
            # on a rig the position is fixed: v_b = 0, only nu x r_i moves the hubs
            if self.rig == "free":
                vb = [R[0][i] * s[3] + R[1][i] * s[4] + R[2][i] * s[5] for i in range(3)]
            else:
                vb = [0.0, 0.0, 0.0]
            Fb_rd, tq_rd = self.rotor_drag(w, vb, nu)
        if self.rig == "free":
            v = (s[3], s[4], s[5])
            F = [R[0][2] * T, R[1][2] * T, R[2][2] * T - self.m * self.g]
            if tq_rd is not None:
                for i in range(3):
                    F[i] += R[i][0] * Fb_rd[0] + R[i][1] * Fb_rd[1] + R[i][2] * Fb_rd[2]
            if "linear_drag" in eff:
                A = eff["linear_drag"]["A"]
                for i in range(3):
                    F[i] -= A[i] * v[i]
            if "quadratic_drag" in eff:
                K = eff["quadratic_drag"]["K"]
                vb = [R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2] for i in range(3)]
                Fb = [-K[i] * abs(vb[i]) * vb[i] for i in range(3)]
                for i in range(3):
                    F[i] += R[i][0] * Fb[0] + R[i][1] * Fb[1] + R[i][2] * Fb[2]
            if "wind" in eff:
                Fw = eff["wind"]["F_w"]
                for i in range(3):
                    F[i] += Fw[i]
            ds[0], ds[1], ds[2] = v
            ds[3], ds[4], ds[5] = F[0] / self.m, F[1] / self.m, F[2] / self.m
        tau = [tx + mext[0], ty + mext[1], tz + mext[2]]
        if tq_rd is not None:
            for i in range(3):
                tau[i] += tq_rd[i]
        if self.com is not None:
            # (v2) tau = -r_c x (0, 0, T) = (-dy*T, dx*T, 0), T the total thrust
            # with its factors (imbalance, sag, ground effect)
            dx, dy = self.com
            tau[0] -= dy * T
            tau[1] += dx * T
        if "rotational_drag" in eff:
            Ke = eff["rotational_drag"]["K_eta"]
            for i in range(3):
                tau[i] -= Ke[i] * abs(nu[i]) * nu[i]
        if "gyroscopic" in eff:
            Jr = eff["gyroscopic"]["J_r"]
            Om = w[0] - w[1] + w[2] - w[3]
            c = cross(nu, (0.0, 0.0, Om))
            for i in range(3):
                tau[i] -= Jr * c[i]
        if self.rig != "free":
            if "pendulum_offset" in eff:
                d = eff["pendulum_offset"]["d"]
                gb = (-self.m * self.g * R[2][0], -self.m * self.g * R[2][1], -self.m * self.g * R[2][2])
                c = cross((0.0, 0.0, -d), gb)
                for i in range(3):
                    tau[i] += c[i]
            if "bearing_friction" in eff:
                cc = eff["bearing_friction"]["c"]
                for i in range(3):
                    tau[i] -= cc * nu[i]
        I = self.I
        Inu = (I[0] * nu[0], I[1] * nu[1], I[2] * nu[2])
        gyro = cross(nu, Inu)
        dnu = [(tau[i] - gyro[i]) / I[i] for i in range(3)]
        if self.rig == "hinge-x":
            dnu[1] = dnu[2] = 0.0
        elif self.rig == "hinge-y":
            dnu[0] = dnu[2] = 0.0
        dq = qmul(q, (0.0, nu[0], nu[1], nu[2]))
        ds[6], ds[7], ds[8], ds[9] = 0.5 * dq[0], 0.5 * dq[1], 0.5 * dq[2], 0.5 * dq[3]
        ds[10], ds[11], ds[12] = dnu
        if self.lag:
            tm = eff["motor_lag"]["tau_m"]
            for i in range(4):
                ds[13 + i] = (cmd[i] - s[13 + i]) / tm
        return ds

    def step(self, t_rel, s, cmd, mext, h):
        n = len(s)
        k1 = self.deriv(t_rel, s, cmd, mext)
        s2 = [s[i] + 0.5 * h * k1[i] for i in range(n)]
        k2 = self.deriv(t_rel + 0.5 * h, s2, cmd, mext)
        s3 = [s[i] + 0.5 * h * k2[i] for i in range(n)]
        k3 = self.deriv(t_rel + 0.5 * h, s3, cmd, mext)
        s4 = [s[i] + h * k3[i] for i in range(n)]
        k4 = self.deriv(t_rel + h, s4, cmd, mext)
        out = [s[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(n)]
        qn = math.sqrt(sum(out[i] * out[i] for i in range(6, 10)))
        for i in range(6, 10):
            out[i] /= qn
        return out


class Inputs:
    """The logged command stream as the plant sees it (FORMATS 3.1 zero-order
    hold; v2 input_delay: each row's command acts `delay` s after its row's t,
    and before t0 + delay the first row's command holds).

    rows are (t, cmd, mext), appended in time order (a closed loop appends as it goes)."""

    def __init__(self, delay=0.0):
        self.delay = delay
        self.t = []
        self.te = []  # times at which each row's command takes effect
        self.cmd = []
        self.mext = []

    def append(self, t, cmd, mext):
        self.t.append(t)
        self.te.append(t + self.delay)
        self.cmd.append(list(cmd))
        self.mext.append(list(mext))

    def index_at(self, t):
        """Row in force at time t: the last row with t_j + delay <= t, else the first."""
        return max(0, bisect.bisect_right(self.te, t) - 1)

    def breaks(self, ta, tb):
        """Times in (ta, tb) at which the command in force changes."""
        i = bisect.bisect_right(self.te, ta)
        out = []
        while i < len(self.te) and self.te[i] < tb:
            out.append(self.te[i])
            i += 1
        return out


def advance(plant, s, ta, tb, inputs, hmax=0.002):
    """Integrate the plant from ta to tb (times from the first row, where
    battery_sag counts from), with RK4 sub-steps of at most hmax, splitting the
    interval where a (delayed) command takes effect."""
    edges = [ta] + inputs.breaks(ta, tb) + [tb]
    for a, b in zip(edges[:-1], edges[1:]):
        # t_j + delay can land an ulp away from a row's t (sample times are sums
        # of floats): a piece shorter than 1e-12 s is skipped, and the command in
        # force just after a piece's start drives it
        if b - a < 1e-12:
            continue
        j = inputs.index_at(a + 1e-12)
        cmd, mext = inputs.cmd[j], inputs.mext[j]
        n = max(1, int(math.ceil((b - a) / hmax - 1e-9)))
        h = (b - a) / n
        for k in range(n):
            s = plant.step(a + k * h, s, cmd, mext, h)
    return s


def simulate(veh, effects, rig, rows, s0, hmax=0.002):
    """Open loop: rows (t, cmd, mext) from t = 0, start state s0 (17 values);
    returns the state at every row's t (as `quadlab simulate` writes one row per input row)."""
    plant = Plant(veh, effects, rig)
    inp = Inputs(plant.delay)
    for r in rows:
        inp.append(*r)
    s = list(s0)
    out = [list(s)]
    for i in range(len(rows) - 1):
        s = advance(plant, s, rows[i][0], rows[i + 1][0], inp, hmax)
        out.append(list(s))
    return out


# --------------------------------------------------------------------------
# controller (uses the nominal model only: the params file handed to quadlab)

def mixer(veh, T, tx, ty, tz, wmax):
    k, b, L = veh["k"], veh["b"], veh["arm"]
    if veh.get("layout", "plus") == "plus":
        S = T / k
        A = tx / (L * k)
        B = ty / (L * k)
        C = tz / b if b > 0 else 0.0
        u1 = ((S - C) / 2 - B) / 2
        u3 = ((S - C) / 2 + B) / 2
        u2 = ((S + C) / 2 + A) / 2
        u4 = ((S + C) / 2 - A) / 2
    else:
        # x layout: tx = (L/sqrt2) k (u1 + u2 - u3 - u4), ty = (L/sqrt2) k (-u1 + u2 + u3 - u4)
        a = L / math.sqrt(2.0) * k
        S = T / k
        X = tx / a
        Y = ty / a
        C = tz / b if b > 0 else 0.0
        # solve u1+u2+u3+u4=S, u1+u2-u3-u4=X, -u1+u2+u3-u4=Y, -u1+u2-u3+u4=C
        u1 = (S + X - Y - C) / 4
        u2 = (S + X + Y + C) / 4
        u3 = (S - X + Y - C) / 4
        u4 = (S - X - Y + C) / 4
    return [min(wmax, math.sqrt(max(0.0, u))) for u in (u1, u2, u3, u4)]


class Multisine:
    def __init__(self, rng, amp, fmin, fmax, n=3):
        self.c = []
        for _ in range(n):
            f = rng.uniform(fmin, fmax)
            self.c.append((amp / n * rng.uniform(0.6, 1.4), 2 * math.pi * f, rng.uniform(0, 2 * math.pi)))

    def val(self, t):
        return sum(a * math.sin(w * t + ph) for a, w, ph in self.c)

    def der(self, t):
        return sum(a * w * math.cos(w * t + ph) for a, w, ph in self.c)


class Steps:
    """Random piecewise-constant dither, levels in [-amp, amp], held hmin..hmax s."""

    def __init__(self, rng, amp, hmin, hmax, T):
        self.times = []
        self.vals = []
        t = 0.0
        while t < T + 1:
            self.times.append(t)
            self.vals.append(rng.uniform(-amp, amp))
            t += rng.uniform(hmin, hmax)

    def val(self, t):
        # linear scan is fine (monotone queries): keep an index
        i = getattr(self, "_i", 0)
        while i + 1 < len(self.times) and self.times[i + 1] <= t:
            i += 1
        self._i = i
        return self.vals[i]


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


# --------------------------------------------------------------------------
# generation

def generate(vehicle="v450", rig="free", effect="none", mag=1.0, effect_params=None,
             seed=1, rate=200.0, duration=30.0, no_vel=False, no_rates=False,
             z0=None, yaw_spin=False, sig_pos=0.002, sig_ang=math.radians(0.2),
             sig_vel=0.01, sig_rate=0.005, jitter=0.0, exc=1.0, t0=0.0, zc=None, zamp=None, rotors_off=False,
             baseline_effects=None):
    """One log. baseline_effects ({name: params}) are added to the vehicle's own
    effects: in the model handed to quadlab AND in the plant (a look-alike in the
    baseline); the hidden `effect` is in the plant only."""
    rng = random.Random(seed * 7919 + 13)
    veh = json.loads(json.dumps(VEHICLES[vehicle]))
    if baseline_effects:
        veh["effects"].update(json.loads(json.dumps(baseline_effects)))
    model = json.loads(json.dumps(veh))  # what quadlab gets
    plant_eff = dict(veh["effects"])
    hidden = None
    names = split_effects(effect)
    # mag: one number for every hidden effect, or one per effect (list, or "1,0.5")
    if isinstance(mag, str):
        mag = [float(x) for x in mag.split(",")]
    mags = list(mag) if isinstance(mag, (list, tuple)) else [mag] * len(names)
    if names and len(mags) != len(names):
        raise SystemExit("--mag: %d values for %d effects" % (len(mags), len(names)))
    for name, mg in zip(names, mags):
        p = default_effect(name, veh, mg)
        if effect_params:
            # one effect: its parameters; several: {name: parameters}
            ep = effect_params.get(name, {}) if len(names) > 1 else effect_params
            p.update(ep)
        plant_eff[name] = p
        hidden = hidden or {}
        hidden[name] = p
    plant = Plant(veh, plant_eff, rig)
    inputs = Inputs(plant.delay)
    states = []  # true state at each row's t (for signature())
    m, g = veh["mass"], veh["g"]
    Ixx, Iyy, Izz = veh["inertia"]
    w_hover = math.sqrt(m * g / (4 * veh["k"]))
    wmax = 1.8 * w_hover

    # initial state
    s = [0.0] * 17
    if rig == "free":
        if zc is None:
            zc = 0.27 if "ground_effect" in names else 1.2
        if zamp is None:
            zamp = 0.15 if "ground_effect" in names else 0.35 * exc
        if z0 is None:
            z0 = zc
        s[2] = z0
    q0 = q_from_euler(0.0, 0.0, 0.0)
    s[6:10] = list(q0)

    # references
    T_end = duration
    if rig == "free":
        exs = Multisine(rng, 0.9 * exc, 0.06, 0.3)
        eys = Multisine(rng, 0.9 * exc, 0.06, 0.3)
        ezs = Multisine(rng, zamp, 0.05, 0.25 if "ground_effect" not in names else 0.2, n=2)
        eyaw = Multisine(rng, 0.4 * exc, 0.05, 0.2, n=2)
        dith_r = Steps(rng, 0.04 * exc, 0.15, 0.6, T_end)
        dith_p = Steps(rng, 0.04 * exc, 0.15, 0.6, T_end)
        dith_y = Steps(rng, 0.15 * exc, 0.3, 1.0, T_end)
        dith_t = Steps(rng, 0.04 * exc, 0.2, 0.8, T_end)  # thrust dither (fraction)
    else:
        base_w = 0.8 * w_hover
        ang_r = Multisine(rng, 0.35 * exc, 0.08, 0.6)
        ang_p = Multisine(rng, 0.35 * exc, 0.08, 0.6)
        ang_y = Multisine(rng, 0.5 * exc, 0.05, 0.3)
        dith_r = Steps(rng, 0.08 * exc, 0.2, 0.8, T_end)
        dith_p = Steps(rng, 0.08 * exc, 0.2, 0.8, T_end)
        dith_y = Steps(rng, 0.1 * exc, 0.3, 1.0, T_end)
        # known external moments: a small mass hung at a known lever, moved now and then
        mstep = Steps(rng, 0.02 * Ixx / 4.856e-3, 1.0, 3.0, T_end)
        base_w_steps = Steps(rng, 0.15, 2.0, 5.0, T_end)  # base rotor speed changes (fraction)
        # on the gimbal a constant yaw moment balanced by the rotors -> spin imbalance (Omega != 0)
        mz0 = 0.02 * Izz / 8.801e-3 if rig == "gimbal" else 0.0
    zint = 0.0

    # sample times
    times = []
    t = 0.0
    dt_nom = 1.0 / rate
    while t <= duration + 1e-9:
        times.append(t)
        if jitter > 0:
            t += dt_nom * (1.0 + rng.uniform(-jitter, jitter))
        else:
            t += dt_nom
    rows = []
    hmax = 0.002
    first_cmd = None
    for idx, t in enumerate(times):
        # current true state -> measurement
        R = q_to_R(s[6:10])
        roll, pitch, yaw = R_to_euler(R)
        # controller ------------------------------------------------------
        mext = [0.0, 0.0, 0.0]
        if rig == "free":
            xr, yr = exs.val(t), eys.val(t)
            vxr, vyr = exs.der(t), eys.der(t)
            zr = zc + ezs.val(t)
            vzr = ezs.der(t)
            yawr = eyaw.val(t) + dith_y.val(t)
            if yaw_spin:
                yawr += 0.35 * t
            ax = 3.0 * (xr - s[0]) + 3.0 * (vxr - s[3])
            ay = 3.0 * (yr - s[1]) + 3.0 * (vyr - s[4])
            ez = zr - s[2]
            zint += ez * dt_nom
            zint = max(-1.0, min(1.0, zint))
            az = 6.0 * ez + 4.0 * (vzr - s[5]) + 1.5 * zint
            # continuous yaw from the quaternion (unwrap against reference)
            yaw_c = yawr + wrap(yaw - yawr)
            cy, sy = math.cos(yaw_c), math.sin(yaw_c)
            axb = cy * ax + sy * ay
            ayb = -sy * ax + cy * ay
            thd = max(-0.4, min(0.4, axb / g)) + dith_p.val(t)
            phd = max(-0.4, min(0.4, -ayb / g)) + dith_r.val(t)
            T = m * (g + az) / max(0.5, math.cos(roll) * math.cos(pitch)) * (1.0 + dith_t.val(t))
            wn, zeta = 8.0, 0.8
            txd = Ixx * (wn * wn * (phd - roll) - 2 * zeta * wn * s[10])
            tyd = Iyy * (wn * wn * (thd - pitch) - 2 * zeta * wn * s[11])
            wy = 3.0
            tzd = Izz * (wy * wy * wrap(yawr - yaw) - 2 * 0.9 * wy * s[12])
            cmd = mixer(veh, T, txd, tyd, tzd, wmax)
        else:
            wb = base_w * (1.0 + base_w_steps.val(t))
            T = 4 * veh["k"] * wb * wb
            wn, zeta = 6.0, 0.7
            txd = tyd = tzd = 0.0
            if rig in ("hinge-x", "gimbal"):
                rr = ang_r.val(t) + dith_r.val(t)
                txd = Ixx * (wn * wn * (rr - roll) - 2 * zeta * wn * s[10])
            if rig in ("hinge-y", "gimbal"):
                pr = ang_p.val(t) + dith_p.val(t)
                tyd = Iyy * (wn * wn * (pr - pitch) - 2 * zeta * wn * s[11])
            if rig == "gimbal":
                yr = ang_y.val(t) + dith_y.val(t)
                tzd = Izz * (3.0 * 3.0 * wrap(yr - yaw) - 2 * 0.9 * 3.0 * s[12]) - mz0
            mm = mstep.val(t)
            if rotors_off:
                # rotors off: a known actuator moment (logged as mx,my,mz) drives the bench
                cmd = [0.0, 0.0, 0.0, 0.0]
                mext = [txd + (0.0 if rig == "hinge-y" else mm),
                        tyd + (mm if rig == "hinge-y" else (-0.7 * mm if rig == "gimbal" else 0.0)),
                        tzd + mz0]
            elif rig == "hinge-x":
                mext = [mm, 0.0, 0.0]
            elif rig == "hinge-y":
                mext = [0.0, mm, 0.0]
            else:
                mext = [mm, -0.7 * mm, mz0]
            if not rotors_off:
                cmd = mixer(veh, T, txd, tyd, tzd, wmax)
        if first_cmd is None:
            first_cmd = cmd
            if plant.lag:
                s[13:17] = list(cmd)
        # measurement row -------------------------------------------------
        row = {"t": t + t0}
        if not rotors_off:
            row.update({"w1": cmd[0], "w2": cmd[1], "w3": cmd[2], "w4": cmd[3]})
        if rig != "free":
            row["mx"], row["my"], row["mz"] = mext
        if rig == "free":
            row["x"] = s[0] + rng.gauss(0, sig_pos)
            row["y"] = s[1] + rng.gauss(0, sig_pos)
            row["z"] = s[2] + rng.gauss(0, sig_pos)
            if not no_vel:
                row["vx"] = s[3] + rng.gauss(0, sig_vel)
                row["vy"] = s[4] + rng.gauss(0, sig_vel)
                row["vz"] = s[5] + rng.gauss(0, sig_vel)
        angs = {"roll": roll, "pitch": pitch, "yaw": yaw}
        rates = {"p": s[10], "q": s[11], "r": s[12]}
        if rig == "hinge-x":
            keys_a, keys_r = ["roll"], ["p"]
        elif rig == "hinge-y":
            keys_a, keys_r = ["pitch"], ["q"]
        else:
            keys_a, keys_r = ["roll", "pitch", "yaw"], ["p", "q", "r"]
        for kname in keys_a:
            row[kname] = wrap(angs[kname] + rng.gauss(0, sig_ang))
        if not no_rates:
            for kname in keys_r:
                row[kname] = rates[kname] + rng.gauss(0, sig_rate)
        sag = 1.0
        if "battery_sag" in plant_eff:
            sag = max(0.0, 1.0 - plant_eff["battery_sag"]["sigma"] * t)
        row["vbat"] = 16.8 * (0.93 + 0.07 * sag) + rng.gauss(0, 0.02)
        rows.append(row)
        states.append(list(s))
        inputs.append(t, cmd, mext)
        # integrate to next sample (the plant sees the delayed command stream) --
        if idx + 1 < len(times):
            s = advance(plant, s, t, times[idx + 1], inputs, hmax)
            if rig == "free" and (abs(s[0]) > 50 or abs(s[2]) > 50):
                raise RuntimeError("free flight diverged")
    return model, rows, hidden, {"w_hover": w_hover, "states": states, "inputs": inputs,
                                 "plant_effects": plant_eff, "times": times}


SIGMAS = {"pos": 0.002, "ang": math.radians(0.2), "vel": 0.01, "rate": 0.005}  # generate()'s defaults


def signature(model, rig, info, horizon=0.5, every=1.0, no_vel=False, no_rates=False, sig=SIGMAS):
    """How far above the noise the hidden effects stand in a log: from the true
    state at a window start every `every` s, the baseline model (the parameters
    file handed to quadlab, with its own effects) is flown open loop on the
    logged commands for `horizon` s (0.5 s: the horizon of the contract's example
    metric); its error against the true states, RMS over the windows' samples,
    divided by the channel's measurement noise sigma. Returns (max over the
    measured channels, {channel: ratio}). 0 when the plant is the model."""
    plant = Plant(model, model.get("effects", {}), rig)
    src = info["inputs"]
    inp = Inputs(plant.delay)
    for t, c, mx in zip(src.t, src.cmd, src.mext):
        inp.append(t, c, mx)
    states, times = info["states"], info["times"]
    if rig == "free":
        chans = [("x", 0, "pos"), ("y", 1, "pos"), ("z", 2, "pos")]
        if not no_vel:
            chans += [("vx", 3, "vel"), ("vy", 4, "vel"), ("vz", 5, "vel")]
        angs = [("roll", 0), ("pitch", 1), ("yaw", 2)]
        rts = [("p", 10), ("q", 11), ("r", 12)]
    elif rig == "gimbal":
        chans, angs, rts = [], [("roll", 0), ("pitch", 1), ("yaw", 2)], [("p", 10), ("q", 11), ("r", 12)]
    else:
        j = 0 if rig == "hinge-x" else 1
        chans, angs, rts = [], [(("roll", "pitch")[j], j)], [(("p", "q")[j], 10 + j)]
    if no_rates:
        rts = []
    se = {}
    n = 0
    dt = times[1] - times[0]
    step = max(1, int(round(every / dt)))
    nh = max(1, int(round(horizon / dt)))
    for i0 in range(0, len(times) - nh - 1, step):
        s = list(states[i0])
        for i in range(i0, i0 + nh):
            s = advance(plant, s, times[i], times[i + 1], inp)
            tr = states[i + 1]
            for name, k, kind in chans:
                se[name] = se.get(name, 0.0) + ((s[k] - tr[k]) / sig[kind]) ** 2
            ep = R_to_euler(q_to_R(s[6:10]))
            et = R_to_euler(q_to_R(tr[6:10]))
            for name, k in angs:
                se[name] = se.get(name, 0.0) + (wrap(ep[k] - et[k]) / sig["ang"]) ** 2
            for name, k in rts:
                se[name] = se.get(name, 0.0) + ((s[k] - tr[k]) / sig["rate"]) ** 2
            n += 1
    ratio = {k: math.sqrt(v / max(1, n)) for k, v in se.items()}
    return (max(ratio.values()) if ratio else 0.0), ratio


def write_log(path, rows, rig, comment=None):
    cols = ["t"] + [c for c in ["x", "y", "z", "vx", "vy", "vz", "roll", "pitch", "yaw", "p", "q", "r",
                                "w1", "w2", "w3", "w4", "mx", "my", "mz", "vbat"] if c in rows[0]]
    with open(path, "w") as f:
        f.write("# independent log generator (tests/independent/gen.py)\n")
        if comment:
            f.write("# note: %s\n" % comment)
        f.write("# rig: %s\n" % rig)
        f.write(",".join(cols) + "\n")
        for r in rows:
            f.write(",".join(("%.6f" % r[c]) if c == "t" else ("%.7g" % r[c]) for c in cols) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vehicle", default="v450", choices=sorted(VEHICLES))
    ap.add_argument("--rig", default="free", choices=["free", "gimbal", "hinge-x", "hinge-y"])
    ap.add_argument("--effect", default="none",
                    help="none, one of %s, or several joined by '+'" % ", ".join(EFFECT_NAMES))
    ap.add_argument("--mag", default="1.0", help="magnitude (x default), or one per effect: 1,0.5")
    ap.add_argument("--effect-params", default=None,
                    help="JSON object overriding the effect's parameters ({name: {...}} for several effects)")
    ap.add_argument("--baseline-effects", default=None,
                    help="JSON {name: params} added to the vehicle's effects, in the model and the plant")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rate", type=float, default=200.0)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--no-vel", action="store_true")
    ap.add_argument("--no-rates", action="store_true")
    ap.add_argument("--yaw-spin", action="store_true")
    ap.add_argument("--drop", default=None, help="comma-separated measured columns to leave out of the log")
    ap.add_argument("--rotors-off", action="store_true", help="bench: no rotor columns, moments only")
    ap.add_argument("--vbat", action="store_true", help="add a vbat column (follows battery_sag)")
    ap.add_argument("--jitter", type=float, default=0.0, help="relative jitter of the sample times")
    ap.add_argument("--exc", type=float, default=1.0, help="excitation scale")
    ap.add_argument("--t0", type=float, default=0.0, help="time of the first row")
    ap.add_argument("--zc", type=float, default=None, help="free flight: centre height of the z reference")
    ap.add_argument("--zamp", type=float, default=None, help="free flight: amplitude of the z excitation")
    ap.add_argument("--out", required=True)
    ap.add_argument("--params-out", required=True)
    ap.add_argument("--truth-out", default=None)
    a = ap.parse_args(argv)
    ep = json.loads(a.effect_params) if a.effect_params else None
    split_effects(a.effect)
    mag = [float(x) for x in a.mag.split(",")]
    mag = mag[0] if len(mag) == 1 else mag
    model, rows, hidden, info = generate(a.vehicle, a.rig, a.effect, mag, ep, a.seed, a.rate, a.duration,
                                         a.no_vel, a.no_rates, yaw_spin=a.yaw_spin, jitter=a.jitter,
                                         exc=a.exc, t0=a.t0, zc=a.zc, zamp=a.zamp, rotors_off=a.rotors_off,
                                         baseline_effects=json.loads(a.baseline_effects) if a.baseline_effects else None)
    drop = [c for c in (a.drop or "").split(",") if c]
    if not a.vbat:
        drop.append("vbat")
    for r in rows:
        for c in drop:
            r.pop(c, None)
    write_log(a.out, rows, a.rig)
    with open(a.params_out, "w") as f:
        json.dump(model, f, indent=1)
    if a.truth_out:
        with open(a.truth_out, "w") as f:
            one = hidden if hidden is None or len(hidden) != 1 else hidden[a.effect]
            json.dump({"hidden": a.effect, "params": one}, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
