#!/usr/bin/env python3
"""First-principles checks of gen.py's plant for the v2 effects of FORMATS §4.

  python3 tests/independent/test_gen.py        (or: python3 -m pytest tests/independent/test_gen.py)

Each test checks an effect's defining property against a closed form worked
out by hand from the contract's text, not against the plant's own code path:
- com_offset: the rotor speeds of a level hover with the centre of mass at
  r_c make the thrusts' moment about the rotor centre equal r_c x T (so the
  moment about the centre of mass, with the effect's -r_c x T, is zero), with
  the yaw balance and the total thrust of the centred vehicle;
- rotor_drag: at constant rotor speeds and body velocity (nu = 0) the force is
  -w_sum*(k_d*v_bx, k_d*v_by, k_z*v_bz); a yaw rate r gives the yaw moment
  -k_d*L^2*r*w_sum, a roll rate p the roll moment -k_z*p*sum(w_i*y_i^2);
- input_delay: a delayed step equals the undelayed step shifted by the delay
  (alone and composed with motor_lag), and the log holds the commands as sent.
Each prints the numbers it compared.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen  # noqa: E402

V = gen.VEHICLES["v450"]
VX = gen.VEHICLES["v450x"]


def rest_state(z=1.0, q=(1.0, 0.0, 0.0, 0.0), w=(0.0, 0.0, 0.0, 0.0)):
    s = [0.0] * 17
    s[2] = z
    s[6:10] = list(q)
    s[13:17] = list(w)
    return s


def hover_speeds_with_offset(veh, dx, dy):
    """Solve the four balance equations for f_i directly (no mixer):
    sum f_i = m g; sum r_i x f_i z = r_c x T z  (x and y); sum -s_i f_i = 0 (b/k fixed)."""
    m, g, L = veh["mass"], veh["g"], veh["arm"]
    T = m * g
    az = [0, 90, 180, 270] if veh["layout"] == "plus" else [45, 135, 225, 315]
    r = [(L * math.cos(math.radians(a)), L * math.sin(math.radians(a))) for a in az]
    sp = (1, -1, 1, -1)
    # rows: T, moment x = sum y_i f_i = dy*T, moment y = -sum x_i f_i = -dx*T, yaw sum -s_i f_i = 0
    A = [[1.0] * 4, [ri[1] for ri in r], [-ri[0] for ri in r], [-si for si in sp]]
    rhs = [T, dy * T, -dx * T, 0.0]
    f = solve4(A, rhs)
    return [math.sqrt(fi / veh["k"]) for fi in f], f, r


def solve4(A, b):
    n = 4
    M = [list(A[i]) + [b[i]] for i in range(n)]
    for c in range(n):
        piv = max(range(c, n), key=lambda i: abs(M[i][c]))
        M[c], M[piv] = M[piv], M[c]
        for i in range(n):
            if i != c:
                fac = M[i][c] / M[c][c]
                M[i] = [M[i][j] - fac * M[c][j] for j in range(n + 1)]
    return [M[i][n] / M[i][i] for i in range(n)]


def test_com_offset_hover_equilibrium():
    for veh in (V, VX):
        for dx, dy in ((0.004, -0.0025), (-0.006, 0.003)):
            w, f, r = hover_speeds_with_offset(veh, dx, dy)
            T = sum(f)
            # thrust moments about the rotor centre balance -r_c x T: sum r_i x f_i z - r_c x T z = 0
            mx = sum(r[i][1] * f[i] for i in range(4)) - dy * T
            my = -sum(r[i][0] * f[i] for i in range(4)) + dx * T
            yaw = sum(-s * fi for s, fi in zip((1, -1, 1, -1), f)) * veh["b"] / veh["k"]
            eff = {"com_offset": {"r_c": [dx, dy]}}
            d = gen.Plant(veh, eff, "free").deriv(0.0, rest_state(), w, (0.0, 0.0, 0.0))
            acc = max(abs(x) for x in d[3:6])
            alpha = max(abs(x) for x in d[10:13])
            # the same speeds without the offset: angular acceleration (dy*T, -dx*T)/I
            d0 = gen.Plant(veh, {}, "free").deriv(0.0, rest_state(), w, (0.0, 0.0, 0.0))
            ax_exp, ay_exp = dy * T / veh["inertia"][0], -dx * T / veh["inertia"][1]
            e0 = max(abs(d0[10] - ax_exp), abs(d0[11] - ay_exp))
            print("com_offset %-4s r_c=(%+.4f,%+.4f): w=%s  T-mg=%.1e  moment balance %.1e %.1e  yaw %.1e"
                  "  |a|=%.1e |alpha|=%.1e;  without the effect alpha=(%.4f,%.4f) vs (dy,-dx)T/I=(%.4f,%.4f)"
                  % (veh["layout"], dx, dy, "[" + ", ".join("%.2f" % x for x in w) + "]",
                     T - veh["mass"] * veh["g"], mx, my, yaw, acc, alpha, d0[10], d0[11], ax_exp, ay_exp))
            assert abs(T - veh["mass"] * veh["g"]) < 1e-12 and abs(mx) < 1e-12 and abs(my) < 1e-12
            assert abs(yaw) < 1e-15
            assert acc < 1e-12 and alpha < 1e-10, (acc, alpha)
            assert e0 < 1e-9
            # unlike motor_imbalance, total thrust and yaw balance are the centred vehicle's:
            # sum w_i^2 equals the centred hover's 4*w_h^2
            wh2 = veh["mass"] * veh["g"] / (4 * veh["k"])
            assert abs(sum(x * x for x in w) - 4 * wh2) < 1e-6 * wh2
    # com_offset is free flight only: on a rig the plant ignores it
    w = [620.0] * 4
    d = gen.Plant(V, {"com_offset": {"r_c": [0.01, 0.01]}}, "gimbal").deriv(0.0, rest_state(0.0), w, (0, 0, 0))
    assert max(abs(x) for x in d[10:13]) < 1e-12


def rot(roll, pitch, yaw):
    return gen.q_from_euler(roll, pitch, yaw)


def test_rotor_drag_closed_form():
    kd, kz = 8.0e-5, 3.0e-5
    eff = {"rotor_drag": {"k_d": kd, "k_z": kz}}
    for veh in (V, VX):
        L = veh["arm"]
        m = veh["mass"]
        q = rot(0.2, -0.15, 0.7)
        R = gen.q_to_R(q)
        for w in ([600.0, 600.0, 600.0, 600.0], [560.0, 640.0, 610.0, 590.0]):
            vb = (1.3, -0.7, 0.4)
            v = [sum(R[i][j] * vb[j] for j in range(3)) for i in range(3)]
            s = rest_state(1.0, q)
            s[3:6] = v
            d1 = gen.Plant(veh, eff, "free").deriv(0.0, s, w, (0, 0, 0))
            d0 = gen.Plant(veh, {}, "free").deriv(0.0, s, w, (0, 0, 0))
            Fi = [m * (d1[3 + i] - d0[3 + i]) for i in range(3)]
            Fb = [sum(R[j][i] * Fi[j] for j in range(3)) for i in range(3)]  # R^T F
            ws = sum(w)
            Fexp = (-ws * kd * vb[0], -ws * kd * vb[1], -ws * kz * vb[2])
            err = max(abs(a - b) for a, b in zip(Fb, Fexp))
            # moment: sum r_i x F_i with F_i = -w_i (kd vbx, kd vby, kz vbz), r_i = (x_i, y_i, 0)
            az = [0, 90, 180, 270] if veh["layout"] == "plus" else [45, 135, 225, 315]
            r = [(L * math.cos(math.radians(a)), L * math.sin(math.radians(a))) for a in az]
            texp = [sum(-w[i] * kz * vb[2] * r[i][1] for i in range(4)),
                    sum(w[i] * kz * vb[2] * r[i][0] for i in range(4)),
                    sum(-w[i] * kd * (r[i][0] * vb[1] - r[i][1] * vb[0]) for i in range(4))]
            tq = [veh["inertia"][i] * (d1[10 + i] - d0[10 + i]) for i in range(3)]
            terr = max(abs(a - b) for a, b in zip(tq, texp))
            print("rotor_drag %-4s w=%s v_b=%s: F_b=(%.5f, %.5f, %.5f) closed form (%.5f, %.5f, %.5f) |diff| %.1e;"
                  " moment (%.2e, %.2e, %.2e) |diff| %.1e"
                  % (veh["layout"], w, vb, Fb[0], Fb[1], Fb[2], Fexp[0], Fexp[1], Fexp[2], err,
                     tq[0], tq[1], tq[2], terr))
            assert err < 1e-12 and terr < 1e-12
            if w[0] == w[1]:
                assert max(abs(x) for x in tq) < 1e-12  # equal speeds: no moment from v_b
        # body rates at hover speeds, v = 0, level: yaw moment -k_d L^2 r w_sum, roll -k_z p sum w_i y_i^2
        w = [600.0, 620.0, 610.0, 590.0]
        for nu in ((0.0, 0.0, 1.5), (2.0, 0.0, 0.0), (0.0, -1.0, 0.0)):
            s = rest_state()
            s[10:13] = nu
            d1 = gen.Plant(veh, eff, "free").deriv(0.0, s, w, (0, 0, 0))
            d0 = gen.Plant(veh, {}, "free").deriv(0.0, s, w, (0, 0, 0))
            tq = [veh["inertia"][i] * (d1[10 + i] - d0[10 + i]) for i in range(3)]
            p, qq, rr = nu
            texp = [-kz * p * sum(w[i] * r[i][1] ** 2 for i in range(4)) + kz * qq * sum(w[i] * r[i][0] * r[i][1] for i in range(4)),
                    -kz * qq * sum(w[i] * r[i][0] ** 2 for i in range(4)) + kz * p * sum(w[i] * r[i][0] * r[i][1] for i in range(4)),
                    -kd * L * L * rr * sum(w)]
            # force from nu x r_i: F_z = -k_z sum w_i (p y_i - q x_i); F_x,y = -k_d sum w_i (-r y_i, r x_i)
            Fexp = (-kd * sum(w[i] * (-rr * r[i][1]) for i in range(4)),
                    -kd * sum(w[i] * (rr * r[i][0]) for i in range(4)),
                    -kz * sum(w[i] * (p * r[i][1] - qq * r[i][0]) for i in range(4)))
            Fb = [m * (d1[3 + i] - d0[3 + i]) for i in range(3)]  # level: R = I
            terr = max(abs(a - b) for a, b in zip(tq, texp))
            ferr = max(abs(a - b) for a, b in zip(Fb, Fexp))
            print("rotor_drag %-4s nu=%s: moment (%.4e, %.4e, %.4e) closed form (%.4e, %.4e, %.4e) |diff| %.1e;"
                  " force |diff| %.1e" % (veh["layout"], nu, tq[0], tq[1], tq[2], texp[0], texp[1], texp[2], terr, ferr))
            assert terr < 1e-12 and ferr < 1e-12
        # on the gimbal the position is fixed: v_b plays no part, the rates still do
        s = rest_state(0.0)
        s[3:6] = [5.0, 5.0, 5.0]
        s[12] = 1.5
        d1 = gen.Plant(veh, eff, "gimbal").deriv(0.0, s, w, (0, 0, 0))
        d0 = gen.Plant(veh, {}, "gimbal").deriv(0.0, s, w, (0, 0, 0))
        tz = veh["inertia"][2] * (d1[12] - d0[12])
        assert abs(tz - (-kd * L * L * 1.5 * sum(w))) < 1e-12 and abs(d1[10] - d0[10]) < 1e-12


def step_rows(veh, delay_free_t, dt=0.01, n=101, t_step=0.3, extra=()):
    """Hover commands from rest, a step (differential, to turn the vehicle too) at t_step."""
    wh = math.sqrt(veh["mass"] * veh["g"] / (4 * veh["k"]))
    up = [wh * 1.04, wh * 1.01, wh * 0.98, wh * 1.02]
    ts = sorted(set([round(i * dt, 12) for i in range(n)] + list(extra)))
    return [(t, list(up) if t >= t_step - 1e-12 else [wh] * 4, [0.0, 0.0, 0.0]) for t in ts], wh


def test_input_delay_is_a_pure_shift():
    for delay in (0.02, 0.013):
        for lag in (False, True):
            eff = {"input_delay": {"delay": delay}}
            ref_eff = {}
            if lag:
                eff["motor_lag"] = {"tau_m": 0.05}
                ref_eff["motor_lag"] = {"tau_m": 0.05}
            rows, wh = step_rows(V, None)
            s0 = rest_state(1.0, w=[wh] * 4)
            xd = gen.simulate(V, eff, "free", rows, s0)
            # undelayed, with extra rows at t_i - delay (repeating the command in force, which
            # changes nothing in a zero-order hold) to read its state there
            ts = [r[0] for r in rows]
            extra = [t - delay for t in ts if t - delay > 0]
            rows_u, _ = step_rows(V, None, extra=extra)
            xu = gen.simulate(V, ref_eff, "free", rows_u, s0)
            at = {round(r[0], 9): x for r, x in zip(rows_u, xu)}
            worst = 0.0
            moved = 0.0
            for t, x in zip(ts, xd):
                tu = t - delay
                ref = at[round(tu, 9)] if tu > 0 else s0  # before the step: hover at rest
                worst = max(worst, max(abs(a - b) for a, b in zip(x[:13], ref[:13])))
                moved = max(moved, max(abs(a - b) for a, b in zip(x[:13], s0[:13])))
            # and the delay is visible: undelayed and delayed differ at the same t
            diff_same_t = max(max(abs(a - b) for a, b in zip(xd[i][:13], at[round(ts[i], 9)][:13]))
                              for i in range(len(ts)))
            print("input_delay %.3f s%s: max |delayed(t) - undelayed(t - delay)| = %.1e over %d rows"
                  " (state moved up to %.3f; delayed vs undelayed at the same t differ by %.1e)"
                  % (delay, " + motor_lag 0.05 s" if lag else "", worst, len(ts), moved, diff_same_t))
            assert worst < 1e-9, worst
            assert diff_same_t > 1e-3
    # closed loop: the log holds the commands as sent; the plant saw those of delay seconds before
    model, rows, hidden, info = gen.generate("v450", "free", "input_delay", mag=1.0, seed=3, rate=100, duration=1.0)
    inp = info["inputs"]
    sent = max(abs(r["w%d" % (k + 1)] - inp.cmd[i][k]) for i, r in enumerate(rows) for k in range(4))
    lagrows = [i - inp.index_at(inp.t[i] + 1e-9) for i in range(5, len(rows))]
    print("input_delay closed loop: logged w vs commands sent |diff| %.1e; rows of delay in force: %s"
          % (sent, sorted(set(lagrows))))
    assert sent < 1e-3 and set(lagrows) == {2}
    # before t0 + delay the first row's command holds
    assert inp.index_at(0.0) == 0 and inp.index_at(0.019) == 0 and inp.index_at(0.0301) == 1


def main():
    tests = [v for k, v in sorted(globals().items()) if k.startswith("test_")]
    for t in tests:
        t()
        print("ok", t.__name__)
    return 0


if __name__ == "__main__":
    sys.exit(main())
