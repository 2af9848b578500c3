//! Initial states (`quadlab simulate --init S.json`), then 0.2 s of hover
//! from them on each rig: finite rows, or a divergence that names the time.
#![no_main]
use libfuzzer_sys::fuzz_target;
use quadlab_core::integrator::{simulate, Init, Inputs, SimOptions};
use quadlab_core::{Model, Params, Rig};

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(init) = Init::from_json_str(&text, "i.json") else { return };
    let p = Params::default();
    let w = p.hover_speed();
    let inputs = Inputs {
        t: vec![0.0, 0.1, 0.2],
        w: vec![[w; 4]; 3],
        m: vec![[0.0; 3]; 3],
    };
    for rig in [Rig::Free, Rig::Gimbal, Rig::HingeX] {
        let model = Model::new(&p, rig);
        match simulate(&model, &inputs, &init, SimOptions::default()) {
            Ok(tr) => {
                for row in &tr.x {
                    assert!(row.iter().all(|v| v.is_finite()), "{row:?}");
                }
            }
            Err(d) => assert!(!d.message.is_empty()),
        }
    }
});
