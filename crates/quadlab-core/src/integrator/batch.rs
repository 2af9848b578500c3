//! Several vehicles stepped in lockstep: the RK4 step of
//! [`crate::integrator::rk4`] on [`Lanes`] of states, one vehicle per lane.
//!
//! The vehicles of a batch share their effects (which terms the derivative
//! has) but not their numbers: a Monte Carlo's draws of k, b, mass or drag
//! each fill a lane. Every lane goes through the same operations as the
//! vehicle would alone ([`crate::lanes`]: no fused multiply-add, the same
//! order), so a lane's trajectory is the single-vehicle one bit for bit; the
//! work of `L` vehicles is done in packed instructions, with the branches
//! and the loads of the model's shape shared.
//!
//! [`Batch::advance`] is the step of [`crate::integrator::Simulator`] —
//! RK4 cut at the kinks of the laws and split on fast time scales
//! ([`step_split`]) — for a batch: a lane whose step meets a kink or needs
//! splitting is stepped again alone from where it was, which is what the
//! single-vehicle step does there.

use super::rk4;
use crate::lanes::{Lanes, Real, V3};
use crate::model::dynamics::{ix, AttitudeForm, Coeffs, Command, Model, State, NX};

/// Vehicles per batch: four f64 fill one AVX register (two SSE2 or simd128
/// ones).
pub const LANES: usize = 4;

/// The integration step of one vehicle in [`crate::integrator::Simulator`]:
/// cut into [`Model::split`] pieces, each of which does not step across a
/// kink of the laws ([`rk4::step_kinks`]).
#[inline]
pub fn step_split(model: &Model, form: AttitudeForm, t: f64, s: &mut State, u: &Command, h: f64) {
    let k = model.split(s, u, h);
    let hk = h / k as f64;
    for j in 0..k {
        let tj = t + j as f64 * hk;
        match form {
            AttitudeForm::Quaternion => rk4::step_kinks::<false>(model, tj, s, u, hk),
            AttitudeForm::Euler => rk4::step_kinks::<true>(model, tj, s, u, hk),
        }
    }
}

/// What a batch computes on its lanes: run by [`Batch::run`] as code for
/// any processor of the target or, where the processor has it, as code
/// compiled for AVX2 (the same operations in the same order).
trait Work<const L: usize> {
    type Out;
    fn run(self, c: &Coeffs<Lanes<L>>) -> Self::Out;
}

/// One RK4 step of every lane ([`rk4::step_with`], quaternion form).
struct Step<'a, const L: usize> {
    t: Lanes<L>,
    x: &'a mut [Lanes<L>; NX],
    w: &'a [Lanes<L>; 4],
    m: &'a [Lanes<L>; 3],
    h: Lanes<L>,
}

impl<const L: usize> Work<L> for Step<'_, L> {
    type Out = ();
    #[inline(always)]
    fn run(self, c: &Coeffs<Lanes<L>>) {
        rk4::step_with::<Lanes<L>, false>(c, self.t, self.x, self.w, self.m, self.h);
    }
}

/// The linear (`ANGULAR` false) or angular acceleration of every lane, as
/// [`Model::derivative`] gives it (quaternion form).
struct Acceleration<'a, const L: usize, const ANGULAR: bool> {
    t: Lanes<L>,
    x: &'a [Lanes<L>; NX],
    w: &'a [Lanes<L>; 4],
    m: &'a [Lanes<L>; 3],
}

impl<const L: usize, const ANGULAR: bool> Work<L> for Acceleration<'_, L, ANGULAR> {
    type Out = V3<Lanes<L>>;
    #[inline(always)]
    fn run(self, c: &Coeffs<Lanes<L>>) -> Self::Out {
        let pre = c.rotor_terms_of_command(self.w);
        c.acceleration::<ANGULAR>(self.t, self.x, self.w, self.m, pre)
    }
}

/// `work` for any processor of the target.
#[inline(always)]
fn run_baseline<const L: usize, W: Work<L>>(c: &Coeffs<Lanes<L>>, work: W) -> W::Out {
    work.run(c)
}

/// `work` compiled for AVX2 (the same code: inlined here, it is compiled
/// with the feature).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_avx2<const L: usize, W: Work<L>>(c: &Coeffs<Lanes<L>>, work: W) -> W::Out {
    run_baseline(c, work)
}

/// `L` vehicles with the same effects, ready to step together (quaternion
/// form).
#[derive(Clone, Debug)]
pub struct Batch<const L: usize> {
    c: Coeffs<Lanes<L>>,
    /// Whether this x86-64 processor has AVX2 ([`Batch::step_lanes`]).
    #[cfg(target_arch = "x86_64")]
    avx2: bool,
}

impl<const L: usize> Batch<L> {
    /// A batch of `models`, or None unless they have the same effects on
    /// the same kind of rig.
    pub fn new(models: [&Model; L]) -> Option<Batch<L>> {
        Coeffs::gather(models.map(|m| &m.c)).map(Self::from_coeffs)
    }

    /// `L` copies of one vehicle: one model stepped from `L` states at once
    /// (the diagnosis's windows, its equation-error samples).
    pub fn of(model: &Model) -> Batch<L> {
        Self::from_coeffs(Coeffs::splat(&model.c))
    }

    fn from_coeffs(c: Coeffs<Lanes<L>>) -> Batch<L> {
        Batch {
            c,
            #[cfg(target_arch = "x86_64")]
            avx2: std::arch::is_x86_feature_detected!("avx2"),
        }
    }

    /// The same batch stepped by the code for any processor of the target
    /// (on x86-64, SSE2 without AVX2): for comparison.
    pub fn baseline(self) -> Batch<L> {
        Batch {
            #[cfg(target_arch = "x86_64")]
            avx2: false,
            ..self
        }
    }

    /// One plain RK4 step of every lane of a state kept by lanes
    /// (`x[i]` holds component i of the `L` states), under commanded rotor
    /// speeds `w` and external moments `m` (as AVX2 code where the
    /// processor has it, with the same results).
    #[inline]
    pub fn step_lanes(
        &self,
        t: f64,
        x: &mut [Lanes<L>; NX],
        w: &[Lanes<L>; 4],
        m: &[Lanes<L>; 3],
        h: f64,
    ) {
        self.step_lanes_each(Lanes::splat(t), x, w, m, Lanes::splat(h));
    }

    /// [`Batch::step_lanes`] with a time and a step length of each lane's
    /// own: lane i steps from `t.0[i]` by `h.0[i]`, as that vehicle would
    /// alone.
    #[inline]
    pub fn step_lanes_each(
        &self,
        t: Lanes<L>,
        x: &mut [Lanes<L>; NX],
        w: &[Lanes<L>; 4],
        m: &[Lanes<L>; 3],
        h: Lanes<L>,
    ) {
        self.run(Step { t, x, w, m, h });
    }

    /// The linear acceleration v̇ (`ANGULAR` false) or the angular one ν̇
    /// of every lane at its own time `t`, state `x`, rotor speeds `w` and
    /// external moments `m`: lane i is, bit for bit, that part of
    /// [`Model::derivative`] of the vehicle (quaternion form).
    #[inline]
    pub fn acceleration_lanes<const ANGULAR: bool>(
        &self,
        t: Lanes<L>,
        x: &[Lanes<L>; NX],
        w: &[Lanes<L>; 4],
        m: &[Lanes<L>; 3],
    ) -> V3<Lanes<L>> {
        self.run(Acceleration::<L, ANGULAR> { t, x, w, m })
    }

    /// Run `work` on the lanes. On an x86-64 processor with AVX2 it runs as
    /// code compiled for it (four f64 to a register, sixteen registers of
    /// them, where baseline x86-64 has SSE2's two); the program itself still
    /// runs on any x86-64. The operations and their order are the same, so
    /// are the results.
    #[inline]
    fn run<W: Work<L>>(&self, work: W) -> W::Out {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // The crate's one unsafe block (the workspace denies unsafe_code).
            // SAFETY: run_avx2 is safe code compiled for AVX2; calling it is
            // sound on a processor that has AVX2, which Batch::new detected
            // (`avx2` is only ever true from that detection).
            #[allow(unsafe_code)]
            return unsafe { run_avx2(&self.c, work) };
        }
        run_baseline(&self.c, work)
    }

    /// One plain RK4 step ([`rk4::step`]) of each of the `L` states `s`
    /// under its command.
    #[inline]
    pub fn step(&self, t: f64, s: &mut [State; L], u: &[Command; L], h: f64) {
        let mut x: [Lanes<L>; NX] = std::array::from_fn(|i| Lanes::gather(|l| s[l][i]));
        let w = std::array::from_fn(|i| Lanes::gather(|l| u[l].w[i]));
        let m = std::array::from_fn(|i| Lanes::gather(|l| u[l].m[i]));
        self.step_lanes(t, &mut x, &w, &m, h);
        for (l, sl) in s.iter_mut().enumerate() {
            for i in 0..NX {
                sl[i] = x[i].0[l];
            }
        }
    }

    /// [`step_split`] of each lane (quaternion form): `models` are the
    /// batch's, in its order. The lanes step together; one whose step must
    /// be split, or crosses the end of `battery_sag` or the ground-effect
    /// clamp, is stepped again alone from its start.
    pub fn advance(
        &self,
        models: [&Model; L],
        t: f64,
        s: &mut [State; L],
        u: &[Command; L],
        h: f64,
    ) {
        let start = *s;
        self.step(t, s, u, h);
        for l in 0..L {
            let (m, s0, s1) = (models[l], &start[l], &s[l]);
            let (z_kink, t_kink) = m.kinks();
            // The tests of rk4::step_kinks, which would step alone here.
            let at_t = t_kink.is_some_and(|tk| t < tk && tk < t + h && tk - t > 1e-12 * h);
            let at_z = z_kink.is_some_and(|zc| {
                let (z0, z1) = (s0[ix::P + 2] - zc, s1[ix::P + 2] - zc);
                !(z0 * z1 >= 0.0 || z0 == 0.0)
            });
            if at_t || at_z || m.split(s0, &u[l], h) > 1 {
                s[l] = *s0;
                step_split(m, AttitudeForm::Quaternion, t, &mut s[l], &u[l], h);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::effects::*;
    use crate::integrator::{initial_state, Init};
    use crate::{Params, Rig};
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// Four different vehicles with every free-flight effect but the input
    /// delay (which is in the simulator's schedule, not in a step): each
    /// lane's numbers differ (mass, k, drag, lag, rotor drag, centre of mass,
    /// ground effect, sag).
    fn fleet() -> Vec<Params> {
        (0..LANES)
            .map(|i| {
                let f = 1.0 + 0.1 * i as f64;
                let mut p = crate::workloads::full_model_params();
                p.mass *= f;
                p.k *= 1.0 + 0.03 * i as f64;
                let e = &mut p.effects;
                e.quadratic_drag = Some(QuadraticDrag {
                    k: [0.02 * f, 0.03, 0.05 / f],
                });
                e.motor_lag = Some(MotorLag { tau_m: 0.02 * f });
                e.rotor_drag = Some(RotorDrag {
                    k_d: 2e-5 * f,
                    k_z: 1e-5 / f,
                });
                e.com_offset = Some(ComOffset {
                    r_c: [0.004 * f, -0.002],
                });
                e.ground_effect = Some(GroundEffect { r_p: 0.1 * f });
                // Lane 2's battery runs out at t = 1/3.99 s = 0.2506 s, mid-step.
                e.battery_sag = Some(BatterySag {
                    sigma: if i == 2 { 3.99 } else { 0.01 * f },
                });
                p
            })
            .collect()
    }

    /// The fleet and each of its vehicles' models (free flight).
    fn fleet_models() -> (Vec<Params>, Vec<Model>) {
        let ps = fleet();
        let models = ps.iter().map(|p| Model::new(p, Rig::Free)).collect();
        (ps, models)
    }

    fn start(m: &Model, i: usize, u: &Command) -> State {
        let mut init = Init::default();
        // Lane 1 starts low and falls through the ground-effect clamp.
        init.set("z", if i == 1 { 0.08 } else { 1.0 + 0.2 * i as f64 });
        init.set("vz", if i == 1 { -0.5 } else { 0.1 });
        init.set("vx", 2.0 - i as f64);
        init.set("roll", 0.1 * i as f64);
        // Lane 3 spins fast enough to be split.
        init.set("r", if i == 3 { 400.0 } else { 0.5 });
        initial_state(m, &init, u, AttitudeForm::Quaternion).unwrap()
    }

    #[test]
    fn each_lane_is_the_vehicle_stepped_alone_bit_for_bit() {
        let (ps, models) = fleet_models();
        let refs: [&Model; LANES] = std::array::from_fn(|i| &models[i]);
        let batch = Batch::new(refs).expect("same effects");
        let u: [Command; LANES] = std::array::from_fn(|i| {
            // Lane 1 is pushed down at 0.8 of the hover speed.
            let wh = ps[i].hover_speed() * if i == 1 { 0.8 } else { 1.0 };
            Command {
                w: [wh * 1.01, wh * 0.99, wh, wh * (1.0 + 0.01 * i as f64)],
                m: [1e-3 * i as f64, 0.0, -2e-4],
            }
        });
        let mut alone: [State; LANES] = std::array::from_fn(|i| start(&models[i], i, &u[i]));
        let mut together = alone;
        let h = 1e-3;
        let mut lowest = f64::INFINITY;
        for n in 0..600 {
            let t = n as f64 * h;
            for i in 0..LANES {
                step_split(
                    &models[i],
                    AttitudeForm::Quaternion,
                    t,
                    &mut alone[i],
                    &u[i],
                    h,
                );
            }
            batch.advance(refs, t, &mut together, &u, h);
            lowest = lowest.min(alone[1][ix::P + 2]);
            for i in 0..LANES {
                for j in 0..NX {
                    assert_eq!(
                        together[i][j].to_bits(),
                        alone[i][j].to_bits(),
                        "lane {i}, state {j}, step {n}"
                    );
                }
            }
        }
        // The cases the lanes were set up for did occur.
        let clamp = models[1].kinks().0.unwrap();
        assert!(
            lowest < clamp,
            "lane 1 fell through the clamp: {lowest} < {clamp}"
        );
        assert!(models[3].split(&start(&models[3], 3, &u[3]), &u[3], h) > 1);
    }

    #[test]
    fn each_lanes_accelerations_at_its_own_time_are_the_vehicles_alone_bit_for_bit() {
        let (ps, models) = fleet_models();
        let batch = Batch::new(std::array::from_fn(|i| &models[i])).unwrap();
        let u: [Command; LANES] = std::array::from_fn(|i| Command {
            w: [ps[i].hover_speed() * (1.0 + 0.02 * i as f64); 4],
            m: [1e-3 * i as f64, -2e-4, 0.0],
        });
        let s: [State; LANES] = std::array::from_fn(|i| start(&models[i], i, &u[i]));
        // Lane 2's time is past the end of its battery, the others' before.
        let t = [0.1, 0.2, 0.3, 0.05];
        let x = std::array::from_fn(|i| Lanes::gather(|l| s[l][i]));
        let w = std::array::from_fn(|i| Lanes::gather(|l| u[l].w[i]));
        let m = std::array::from_fn(|i| Lanes::gather(|l| u[l].m[i]));
        let lin = batch.acceleration_lanes::<false>(Lanes(t), &x, &w, &m);
        let ang = batch.acceleration_lanes::<true>(Lanes(t), &x, &w, &m);
        for l in 0..LANES {
            let alone = models[l].derivative::<false>(t[l], &s[l], &u[l]);
            for (at, a) in [(ix::V, lin), (ix::NU, ang)] {
                for (i, v) in [a.x, a.y, a.z].iter().enumerate() {
                    assert_eq!(
                        v.0[l].to_bits(),
                        alone[at + i].to_bits(),
                        "lane {l}, state {}",
                        at + i
                    );
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_code_gives_the_baseline_bits() {
        let (ps, models) = fleet_models();
        let batch = Batch::new(std::array::from_fn(|i| &models[i])).unwrap();
        let u: [Command; LANES] = std::array::from_fn(|i| Command {
            w: [ps[i].hover_speed() * (1.0 + 0.02 * i as f64); 4],
            m: [0.0; 3],
        });
        let s0: [State; LANES] = std::array::from_fn(|i| start(&models[i], i, &u[i]));
        let run = |batch: &Batch<LANES>| {
            let mut s = s0;
            for n in 0..200 {
                batch.step(n as f64 * 1e-3, &mut s, &u, 1e-3);
            }
            s.map(|x| x.map(f64::to_bits))
        };
        let native = run(&batch);
        assert_eq!(
            run(&batch.baseline()),
            native,
            "the AVX2 code and the baseline differ"
        );
    }

    #[test]
    fn a_batch_needs_the_same_effects() {
        let ps = fleet();
        let mut other = ps[1].clone();
        other.effects.wind = None;
        let (a, b) = (Model::new(&ps[0], Rig::Free), Model::new(&other, Rig::Free));
        assert!(Batch::new([&a, &b]).is_none());
        assert!(Batch::new([&a, &a]).is_some());
        let hinge = Model::new(&ps[0], Rig::HingeX);
        assert!(Batch::new([&a, &hinge]).is_none());
    }
}
