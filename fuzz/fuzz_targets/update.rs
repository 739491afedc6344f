//! The core learner on any sequence of f32 inputs and parameters: errors, never panics,
//! and every learned value stays finite.
#![no_main]

use anticipate::{Forgetting, Params};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let floats: Vec<f32> = data.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let [k, l, gamma, rest @ ..] = floats.as_slice() else { return };
    let forgetting = if gamma.is_sign_negative() { Forgetting::Power { gamma: f64::from(-*gamma) } } else { Forgetting::Discount { gamma: f64::from(*gamma) } };
    let Ok(mut a) = Params::new().k(f64::from(*k)).l(f64::from(*l)).forgetting(forgetting).build::<f32, _>([0.0f32; 2]) else { return };
    for c in rest.chunks_exact(4) {
        if a.update_dt(&[c[0], c[1]], c[2], c[3]).is_ok() {
            for v in [a.desired(), a.avoided(), a.desired_max(), a.desired_min(), a.avoided_max(), a.avoided_min()] {
                assert!(v.iter().all(|x| x.is_finite()), "{v:?}");
            }
        }
    }
});
