//! Inputs shared by the tests that compare a learner with separate parts of it.

/// A small portable generator (splitmix64), so the inputs are the same everywhere.
pub struct Mix(pub u64);

impl Mix {
    pub fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Sample `t` of stream `kind`: a sweep with smooth bumps and noise; rewards of every sign and
/// size at random; durations over six decades; a slow drift with rare large rewards. Two
/// components of different units.
pub fn sample(kind: usize, t: usize, rng: &mut Mix) -> ([f64; 2], f64, f64) {
    let phase = (t * 5 + 250) % 1000;
    let sweep = if phase <= 500 { phase } else { 1000 - phase } as f64;
    let dt = match t % 7 {
        0 => 0.5,
        3 => 2.0,
        5 => 0.25 + rng.unit(),
        _ => 1.0,
    };
    match kind {
        0 => {
            let r = (-((sweep - 75.0) / 20.0).powi(2))
                .exp()
                .max((-((sweep - 425.0) / 20.0).powi(2)).exp());
            (
                [sweep, 3.0 * (t as f64 * 0.031).cos()],
                r + 0.01 * rng.unit(),
                1.0,
            )
        }
        1 => {
            let s = [1000.0 * (rng.unit() - 0.5), 1e-3 * rng.unit()];
            (s, 4.0 * (rng.unit() - 0.5), dt)
        }
        3 => {
            // Durations over six decades: masses that leave their bounds, the log-domain step.
            let dt = 10f64.powf(6.0 * rng.unit() - 3.0);
            (
                [sweep, 1e6 * (rng.unit() - 0.5)],
                3.0 * (rng.unit() - 0.5),
                dt,
            )
        }
        _ => {
            let drift = 50.0 * (t as f64 * 1e-3).sin();
            let r = if rng.unit() < 0.01 {
                1.0 + 3.0 * rng.unit()
            } else {
                0.05 * rng.unit()
            };
            ([drift + rng.unit(), -drift], r, dt)
        }
    }
}
