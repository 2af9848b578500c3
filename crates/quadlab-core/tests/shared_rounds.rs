//! A diagnosis whose work (each round of candidates, and the refinement of
//! its best) is shared with a replica of its job, as the page shares it with
//! a helper worker (`Job::open_work`, `Job::share`, `Job::fit_share`,
//! `Job::close_work`), makes the report the job makes alone, bit for bit:
//! the replica is built from the same log, baseline and options, and its
//! fits cross as the f64s' bits. In wasm (Node) too: the page's numerics.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use quadlab_core::diagnosis::log::Log;
use quadlab_core::diagnosis::synth::{controlled_flight_log, Noise, SynthOptions};
use quadlab_core::diagnosis::{fits_from_wire, fits_to_wire, Fitted, Job, Options, Share};
use quadlab_core::effects::{LinearDrag, MotorImbalance, MotorLag};
use quadlab_core::Params;

/// A 20 s, 200 Hz flight of a vehicle with a motor lag and a strong drag
/// that the baseline lacks: the diagnosis names two causes, so that the
/// shares of its later rounds carry the causes chosen before them.
fn flight() -> (String, Params) {
    let base = Params::preset("luukkonen-450").unwrap();
    let mut plant = base.clone();
    plant.effects.motor_lag = Some(MotorLag { tau_m: 0.06 });
    plant.effects.linear_drag = Some(LinearDrag { a: [0.8, 0.8, 0.8] });
    let o = SynthOptions::new(200.0, 20.0, Noise::TYPICAL, 5);
    (controlled_flight_log(&plant, &base, &o).unwrap(), base)
}

fn job(text: &str, base: &Params) -> Job {
    let log = Log::read(text, "flight.csv", None).unwrap();
    Job::new(log, base, Options::default()).unwrap()
}

/// The f64s' bits of a fit.
fn bits(f: &Option<Fitted>) -> Option<(Vec<u64>, Vec<u64>)> {
    let f = f.as_ref()?;
    let thetas = f.thetas.iter().flatten().map(|x| x.to_bits()).collect();
    let cv = f.cv.per_window.iter().map(|(_, e)| e.to_bits());
    Some((
        thetas,
        cv.chain(f.cv.nsse.iter().map(|x| x.to_bits())).collect(),
    ))
}

/// Run `main` to its report, its work split with `helper`: every other
/// candidate of a round, or of the best that a round refines, to the
/// helper (its share and fits through their JSON), the rest done by the
/// main job. Each of the helper's fits must be the one
/// the main job makes, bit for bit. Returns the report's JSON and how many
/// candidates the helper fitted.
fn run_shared(mut main: Job, helper: &mut Job) -> (String, usize) {
    let mut by_helper = 0;
    loop {
        if let Some(open) = main.open_work() {
            let labels: Vec<String> = open.into_iter().map(|(l, _)| l).collect();
            let theirs: Vec<String> = labels.iter().skip(1).step_by(2).cloned().collect();
            let share = Share::from_wire(&main.share(theirs.clone()).to_wire()).unwrap();
            let fits = fits_from_wire(&fits_to_wire(&helper.fit_share(&share).unwrap())).unwrap();
            by_helper += fits.len();
            for (l, f) in theirs.iter().zip(&fits) {
                let own = main.fit_label(l).unwrap();
                assert_eq!(bits(f), bits(&own), "{l}, after {:?}", share.chosen);
            }
            let mut all: Vec<(String, Option<Fitted>)> = theirs.into_iter().zip(fits).collect();
            for l in labels.iter().step_by(2) {
                all.push((l.clone(), main.fit_label(l).unwrap()));
            }
            main.close_work(all);
        } else if main.step() {
            break;
        }
    }
    (main.report().unwrap().to_json().to_string(), by_helper)
}

#[test]
fn a_diagnosis_with_its_work_shared_with_a_replica_reports_what_it_reports_alone() {
    let (text, base) = flight();
    let alone = job(&text, &base).run();
    assert!(
        alone.extended_effects.len() >= 2,
        "{:?}",
        alone.extended_effects
    );
    let (shared, by_helper) = run_shared(job(&text, &base), &mut job(&text, &base));
    // Three rounds of 19, 18 and 17 candidates (every other one to the
    // helper), each refining its best 3 (the second of them to the helper).
    assert!(
        by_helper >= 9 + 9 + 8 + 3,
        "the helper did only {by_helper} pieces"
    );
    assert_eq!(shared, alone.to_json().to_string());
}

#[test]
fn a_pair_of_weak_rotors_chosen_in_place_of_other_causes_is_shared_with_a_replica_too() {
    // Rotors 2 and 3 weak, every channel measured: the search chooses
    // com_offset and k, and then the pair in their place (job/pairs.rs),
    // a candidate no round of the replica holds; the rounds after it
    // carry the pair as the cause chosen before them.
    let base = Params::preset("luukkonen-450").unwrap();
    let mut plant = base.clone();
    let mut m = MotorImbalance::one(2, -0.1);
    (m.motor_2, m.delta_2) = (3, -0.2);
    plant.effects.motor_imbalance = Some(m);
    let o = SynthOptions::new(200.0, 20.0, Noise::MOCAP, 1);
    let text = controlled_flight_log(&plant, &base, &o).unwrap();
    let alone = job(&text, &base).run();
    assert_eq!(alone.verdict, "motor_imbalance", "{}", alone.explanation);
    let (shared, _) = run_shared(job(&text, &base), &mut job(&text, &base));
    assert_eq!(shared, alone.to_json().to_string());
}

#[test]
fn work_closed_without_its_fits_is_done_by_the_job_itself() {
    let (text, base) = flight();
    let alone = job(&text, &base).run().to_json().to_string();
    let mut main = job(&text, &base);
    loop {
        if main.open_work().is_some() {
            main.close_work(Vec::new());
        } else if main.step() {
            break;
        }
    }
    assert_eq!(main.report().unwrap().to_json().to_string(), alone);
}

#[test]
fn a_replica_of_another_job_refuses_a_share() {
    let (text, base) = flight();
    let main = job(&text, &base);
    let mut heavier = base.clone();
    heavier.mass *= 1.1;
    let mut other = job(&text, &heavier);
    let labels: Vec<String> = main
        .open_work()
        .map_or(Vec::new(), |o| o.into_iter().map(|(l, _)| l).collect());
    // The first round opens after the baseline's stage.
    assert!(labels.is_empty());
    let share = main.share(vec!["linear_drag".into()]);
    let err = other.fit_share(&share).unwrap_err();
    assert!(err.contains("fingerprint"), "{err}");
    let mut unknown = share.clone();
    unknown.fingerprint = job(&text, &base).fingerprint();
    unknown.labels = vec!["warp_drive".into()];
    let err = job(&text, &base).fit_share(&unknown).unwrap_err();
    assert!(err.contains("warp_drive"), "{err}");
}

#[test]
fn fits_cross_as_their_bits_infinities_and_not_a_numbers_too() {
    let (text, base) = flight();
    let mut main = job(&text, &base);
    main.step();
    let open = main.open_work().unwrap();
    let mut fit = main.fit_label(&open[0].0).unwrap().unwrap();
    fit.thetas[0][0] = f64::NAN;
    fit.cv.sse[3] = f64::INFINITY;
    fit.cv.nsse[0] = -0.0;
    let back = fits_from_wire(&fits_to_wire(&[Some(fit.clone()), None])).unwrap();
    assert!(back[1].is_none());
    let b = back[0].as_ref().unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (x, y) in fit.thetas.iter().zip(&b.thetas) {
        assert_eq!(bits(x), bits(y));
    }
    assert_eq!(bits(&fit.cv.sse), bits(&b.cv.sse));
    assert_eq!(bits(&fit.cv.nsse), bits(&b.cv.nsse));
    assert_eq!(fit.cv.n, b.cv.n);
    assert_eq!(fit.cv.per_window.len(), b.cv.per_window.len());
    assert!(fits_from_wire("[{\"thetas\": [[1.5]]}]").is_err());
    assert!(Share::from_wire("{\"labels\": []}").is_err());
}
