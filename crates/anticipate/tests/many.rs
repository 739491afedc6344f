//! Many rewards and punishments (`ManyRewards`): the targets of issue 10 on streams made
//! here, seeded (a PCG-style generator and Box–Muller, so the test depends on no crate).

use anticipate::{Kind, ManyParams, ManyRewards};

/// A small seeded generator: uniform in (0, 1) and standard normal.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// Gaussian bumps of width 20: the largest positive plus the most negative at each point,
/// so that punishments exist beside rewards.
fn reward(bumps: &[(&[f64], f64)], x: &[f64]) -> f64 {
    let (mut pos, mut neg) = (0.0f64, 0.0f64);
    for (c, h) in bumps {
        let d2: f64 = c.iter().zip(x).map(|(a, b)| (a - b).powi(2)).sum();
        let v = h * (-0.5 * d2 / 400.0).exp();
        pos = pos.max(v);
        neg = neg.min(v);
    }
    pos + neg
}

/// The robot's sweep over 0–500 at 2.5 a step, starting at `start` heading down.
fn corridor(
    bumps: &[(&[f64], f64)],
    steps: usize,
    start: f64,
    sensor_noise: f64,
    reward_noise: f64,
    seed: u64,
) -> ManyRewards<f64, [f64; 1], 16> {
    let mut learner = ManyParams::new().build::<f64, _, 16>([0.0]).unwrap();
    let mut noise = Noise(seed);
    let (mut pos, mut dir) = (start, -1.0);
    for _ in 0..steps {
        pos += 2.5 * dir;
        if pos <= 0.0 {
            pos = -pos;
            dir = 1.0;
        }
        if pos >= 500.0 {
            pos = 1000.0 - pos;
            dir = -1.0;
        }
        let r = reward(bumps, &[pos]) + reward_noise * noise.normal();
        learner
            .update(&[pos + sensor_noise * noise.normal()], r)
            .unwrap();
    }
    learner
}

/// The entries the read-out counts: |reward| ≥ 0.2.
fn read_out<const N: usize>(l: &ManyRewards<f64, [f64; 1], N>, kind: Kind) -> Vec<(f64, f64)> {
    l.ranked(kind)
        .filter(|a| a.reward().abs() >= 0.2)
        .map(|a| (a.sensation()[0], a.reward()))
        .collect()
}

/// Every bump found within `tol`, with at least half its height, and nothing else.
fn finds_exactly(found: &[(f64, f64)], bumps: &[(f64, f64)], tol: f64) -> bool {
    found.len() == bumps.len()
        && bumps.iter().all(|&(c, h)| {
            found
                .iter()
                .any(|&(s, r)| (s - c).abs() <= tol && r.abs() >= 0.5 * h.abs())
        })
}

#[test]
fn one_pass_over_each_reward_is_enough_in_one_dimension() {
    // Start at 500 heading down: each box is passed once in 200 steps.
    let bumps: [(&[f64], f64); 2] = [(&[75.0], 1.0), (&[425.0], 1.0)];
    let l = corridor(&bumps, 200, 500.0, 2.0, 0.01, 1);
    let found = read_out(&l, Kind::Reward);
    assert!(
        finds_exactly(&found, &[(75.0, 1.0), (425.0, 1.0)], 10.0),
        "{found:?}"
    );
}

#[test]
fn one_pass_finds_four_rewards_of_different_sizes() {
    // Start at 0 heading up, 5 a step: the first pass (steps 0–100) is each bump's only
    // presentation when the learner is read at step 100.
    let bumps = [(60.0, 1.0), (190.0, 0.5), (320.0, 0.8), (450.0, 0.35)];
    let mut l = ManyParams::new().build::<f64, _, 16>([0.0]).unwrap();
    for t in 0..=100 {
        let s = (t * 5) as f64;
        let r = bumps
            .iter()
            .map(|&(c, h)| h * (-0.5 * ((s - c) / 20.0_f64).powi(2)).exp())
            .fold(0.0, f64::max);
        l.update(&[s], r).unwrap();
    }
    let found = read_out(&l, Kind::Reward);
    // Read at the end of the pass: the last bump is detected once the reward has fallen
    // from it, which at 500 it has (0.35·e^{−(50/20)²/2} = 0.015).
    assert!(finds_exactly(&found, &bumps, 10.0), "{found:?}");
    let seen: Vec<f64> = l.ranked(Kind::Reward).map(|a| a.last_seen()).collect();
    assert!(seen.iter().all(|&t| t <= 100.0), "{seen:?}");
}

#[test]
fn a_detection_is_dated_by_its_best_sample() {
    // One bump at 200, passed once, 1 a step from 0: its best sample is step 200.
    let mut l = ManyParams::new().build::<f64, _, 4>([0.0]).unwrap();
    for t in 0..400 {
        let s = t as f64;
        l.update(&[s], (-0.5 * ((s - 200.0) / 20.0_f64).powi(2)).exp())
            .unwrap();
    }
    let e = l.ranked(Kind::Reward).next().unwrap();
    // The smoothing lags the reward by γ_s/(1 − γ_s) ≈ 2.3 samples.
    assert!(
        (200.0..=204.0).contains(&e.last_seen()),
        "{}",
        e.last_seen()
    );
    assert_eq!(e.last_seen().fract(), 0.0);
}

#[test]
fn the_four_rewards_of_the_corridor_on_every_seed() {
    let bumps: [(&[f64], f64); 4] = [
        (&[60.0], 1.0),
        (&[190.0], 0.5),
        (&[320.0], 0.8),
        (&[450.0], 0.35),
    ];
    let truth = [(60.0, 1.0), (190.0, 0.5), (320.0, 0.8), (450.0, 0.35)];
    for seed in 1..=10 {
        for reward_noise in [0.01, 0.05] {
            let l = corridor(&bumps, 4000, 250.0, 2.0, reward_noise, seed);
            let found = read_out(&l, Kind::Reward);
            assert!(
                finds_exactly(&found, &truth, 15.0),
                "seed {seed}, noise {reward_noise}: {found:?}"
            );
            // The dips between them are at the background, not punishments worth reading.
            assert!(read_out(&l, Kind::Punishment).is_empty(), "seed {seed}");
            // Highest first.
            assert!(found.windows(2).all(|w| w[0].1 >= w[1].1));
        }
    }
}

#[test]
fn rewards_and_punishments_in_a_corridor() {
    let bumps: [(&[f64], f64); 3] = [(&[100.0], 1.0), (&[250.0], -1.0), (&[400.0], 0.6)];
    for seed in 1..=5 {
        let l = corridor(&bumps, 2000, 0.0, 2.0, 0.02, seed);
        let rewards = read_out(&l, Kind::Reward);
        let punishments = read_out(&l, Kind::Punishment);
        assert!(
            finds_exactly(&rewards, &[(100.0, 1.0), (400.0, 0.6)], 10.0),
            "seed {seed}: {rewards:?}"
        );
        assert!(
            finds_exactly(&punishments, &[(250.0, -1.0)], 10.0),
            "seed {seed}: {punishments:?}"
        );
    }
}

#[test]
fn noise_alone_makes_no_entry() {
    for seed in 1..=10 {
        let l = corridor(&[], 20_000, 250.0, 2.0, 0.05, seed);
        assert_eq!(l.len(), 0, "seed {seed}");
    }
}

/// A point robot on a random-waypoint walk over [0, 500]², 2.5 a step.
fn arena(
    bumps: &[(&[f64], f64)],
    steps: usize,
    reward_noise: f64,
    seed: u64,
) -> ManyRewards<f64, Vec<f64>, 16> {
    arena_with(bumps, steps, reward_noise, seed, 0)
}

/// The same walk, with `extra` uninformative sensations (uniform over 0–500 at each step)
/// after the position.
fn arena_with(
    bumps: &[(&[f64], f64)],
    steps: usize,
    reward_noise: f64,
    seed: u64,
    extra: usize,
) -> ManyRewards<f64, Vec<f64>, 16> {
    let mut learner = ManyParams::new()
        .build::<f64, _, 16>(vec![0.0; 2 + extra])
        .unwrap();
    let mut noise = Noise(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut p = [250.0, 250.0];
    let mut goal = [500.0 * noise.uniform(), 500.0 * noise.uniform()];
    for _ in 0..steps {
        let (dx, dy) = (goal[0] - p[0], goal[1] - p[1]);
        let d = (dx * dx + dy * dy).sqrt();
        if d < 2.5 {
            goal = [500.0 * noise.uniform(), 500.0 * noise.uniform()];
        } else {
            p = [p[0] + 2.5 * dx / d, p[1] + 2.5 * dy / d];
        }
        let r = reward(bumps, &p) + reward_noise * noise.normal();
        let mut s = vec![p[0] + 2.0 * noise.normal(), p[1] + 2.0 * noise.normal()];
        s.extend((0..extra).map(|_| 500.0 * noise.uniform()));
        learner.update(&s, r).unwrap();
    }
    learner
}

#[test]
fn rewards_and_punishments_in_two_dimensions_as_vectors() {
    // The layout, where per-component extremes point at the punishment: rewards at
    // (110, 390) and (400, 120), a punishment at (380, 400).
    let bumps: [(&[f64], f64); 3] = [
        (&[110.0, 390.0], 1.0),
        (&[400.0, 120.0], 1.0),
        (&[380.0, 400.0], -1.0),
    ];
    let mut good = 0;
    for seed in 1..=10 {
        let l = arena(&bumps, 20_000, 0.02, seed);
        if arena_finds(&l, &bumps) {
            good += 1;
        }
    }
    // The target: ≥ 9 of 10 seeds.
    assert!(good >= 9, "{good}/10 seeds");
}

#[test]
fn uninformative_dimensions_do_not_split_or_move_the_entries() {
    // The same layout with 1 to 4 sensations of pure noise beside the position: the
    // rewards are found at the same places (on the informative components).
    let bumps: [(&[f64], f64); 3] = [
        (&[110.0, 390.0], 1.0),
        (&[400.0, 120.0], 1.0),
        (&[380.0, 400.0], -1.0),
    ];
    for extra in 1..=4 {
        let mut good = 0;
        for seed in 1..=10 {
            let l = arena_with(&bumps, 20_000, 0.02, seed, extra);
            if arena_finds(&l, &bumps) {
                good += 1;
            }
        }
        assert!(good >= 9, "{extra} extra dimensions: {good}/10 seeds");
    }
}

/// Both rewards within 20 (on x, y) with at least half their height, the punishment within
/// 20, and no other entry of |reward| ≥ 0.2.
fn arena_finds(l: &ManyRewards<f64, Vec<f64>, 16>, bumps: &[(&[f64], f64)]) -> bool {
    {
        let near = |a: &anticipate::Anticipation<f64, Vec<f64>>, c: &[f64]| {
            let s = a.sensation();
            ((s[0] - c[0]).powi(2) + (s[1] - c[1]).powi(2)).sqrt() <= 20.0
        };
        let rewards: Vec<_> = l
            .ranked(Kind::Reward)
            .filter(|a| a.reward() >= 0.2)
            .collect();
        let punishments: Vec<_> = l
            .ranked(Kind::Punishment)
            .filter(|a| a.reward() <= -0.2)
            .collect();
        let wanted = |sign: f64| bumps.iter().filter(move |(_, h)| h.signum() == sign);
        rewards.len() == wanted(1.0).count()
            && punishments.len() == wanted(-1.0).count()
            && wanted(1.0).all(|(c, h)| rewards.iter().any(|a| near(a, c) && a.reward() >= 0.5 * h))
            && wanted(-1.0).all(|(c, h)| {
                punishments
                    .iter()
                    .any(|a| near(a, c) && a.reward() <= 0.5 * h)
            })
    }
}

#[test]
fn a_reward_no_longer_given_is_kept_with_its_last_confirmation() {
    let bumps: [(&[f64], f64); 1] = [(&[200.0], 1.0)];
    let mut l = corridor(&bumps, 800, 250.0, 0.0, 0.0, 1);
    let seen = l.ranked(Kind::Reward).next().unwrap().last_seen();
    // The sweep passes 200 for the last time at step 580 (250 → 0 → 500 → 0 → 200).
    assert!((575.0..=590.0).contains(&seen), "{seen}");
    // The reward stops; the robot keeps sweeping.
    for t in 0..5000 {
        l.update(&[(t % 500) as f64], 0.0).unwrap();
    }
    let kept = l.ranked(Kind::Reward).next().unwrap();
    assert!((kept.sensation()[0] - 200.0).abs() < 5.0);
    assert_eq!(kept.last_seen(), seen);

    // With forget_after, it goes once it has not been confirmed for that long.
    let mut forgetful = ManyParams::new()
        .forget_after(1000.0)
        .build::<f64, _, 4>([0.0])
        .unwrap();
    for t in 0..800 {
        let phase = (t * 5 % 1000) as f64;
        let s = if phase <= 500.0 {
            phase
        } else {
            1000.0 - phase
        };
        forgetful.update(&[s], reward(&bumps, &[s])).unwrap();
    }
    assert_eq!(forgetful.len(), 1);
    for t in 0..2000 {
        forgetful.update(&[(t % 500) as f64], 0.0).unwrap();
    }
    assert_eq!(forgetful.len(), 0);
}

#[test]
fn the_capacity_keeps_the_strongest() {
    // Eight narrow bumps of rising height on a background of 0, a capacity of four: the
    // four highest stay (the dips between them are at the typical reward, so not kept).
    let centres = [30.0, 90.0, 150.0, 210.0, 270.0, 330.0, 390.0, 450.0];
    let mut l = ManyParams::new().build::<f64, _, 4>([0.0]).unwrap();
    for t in 0..8000 {
        let phase = (t * 5 % 2000) as f64 / 2.0;
        let s = if phase <= 500.0 {
            phase
        } else {
            1000.0 - phase
        };
        let r = centres
            .iter()
            .enumerate()
            .map(|(i, c)| (0.3 + 0.1 * i as f64) * (-0.5 * ((s - c) / 8.0_f64).powi(2)).exp())
            .fold(0.0, f64::max);
        l.update(&[s], r).unwrap();
    }
    let mut kept: Vec<f64> = l.ranked(Kind::Reward).map(|a| a.sensation()[0]).collect();
    kept.sort_by(f64::total_cmp);
    assert_eq!(kept.len(), 4, "{kept:?}");
    for (s, c) in kept.iter().zip(&centres[4..]) {
        assert!((s - c).abs() < 10.0, "{kept:?}");
    }
}

#[test]
fn every_value_stays_finite_for_extreme_inputs() {
    let mut l = ManyParams::new().build::<f64, _, 8>([0.0; 2]).unwrap();
    let values = [1e300, -1e300, 0.0, 1e-300, 5e307, -5e307];
    for (i, &a) in values.iter().cycle().take(600).enumerate() {
        let b = values[(i * 7) % values.len()];
        l.update_dt(
            &[a, b],
            values[(i * 3) % values.len()],
            1e-3 + (i % 5) as f64,
        )
        .unwrap();
        assert!(l.typical_reward().is_finite());
        for e in l.entries() {
            assert!(e.sensation().iter().all(|v| v.is_finite()), "{e:?}");
            assert!(e.reward().is_finite() && e.width().is_finite() && e.weight().is_finite());
        }
    }
    let mut f = ManyParams::new().build::<f32, _, 8>([0.0f32; 1]).unwrap();
    for i in 0..600 {
        let r = if i % 50 < 5 { 3e38f32 } else { -3e38 };
        f.update(&[(i % 97) as f32 * 1e36], r).unwrap();
        for e in f.entries() {
            assert!(
                e.sensation()[0].is_finite() && e.reward().is_finite(),
                "{e:?}"
            );
        }
    }
}

#[test]
fn bad_input_is_refused_and_changes_nothing() {
    let bumps: [(&[f64], f64); 1] = [(&[200.0], 1.0)];
    let mut l = corridor(&bumps, 500, 250.0, 2.0, 0.01, 3);
    let before = l.clone();
    assert!(l.update(&[f64::NAN], 0.0).is_err());
    assert!(l.update(&[1.0], f64::INFINITY).is_err());
    assert!(l.update_dt(&[1.0], 0.0, 0.0).is_err());
    assert!(l.update(&[1.0, 2.0], 0.0).is_err());
    assert_eq!(l, before);
}

#[test]
fn parameters_are_checked_by_name() {
    let cases = [
        (ManyParams::new().k(0.0), "k"),
        (ManyParams::new().k(f64::INFINITY), "k"),
        (ManyParams::new().prominence(-1.0), "prominence"),
        (ManyParams::new().smoothing(1.0), "smoothing"),
        (ManyParams::new().smoothing(f64::NAN), "smoothing"),
        (ManyParams::new().merge_widths(0.0), "merge_widths"),
        (ManyParams::new().forget_after(0.0), "forget_after"),
    ];
    for (p, name) in cases {
        match p.validate() {
            Err(anticipate::Error::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn irregular_durations_find_the_same_rewards() {
    // The same sweep sampled with durations 0.5 and 1.5 in turn (positions advance by the
    // duration): the rewards are found at the same places.
    let bumps: [(&[f64], f64); 2] = [(&[120.0], 1.0), (&[380.0], 0.7)];
    let mut l = ManyParams::new().build::<f64, _, 8>([0.0]).unwrap();
    let (mut pos, mut dir, mut t) = (250.0, -1.0, 0u64);
    while t < 3000 {
        let dt = if t % 2 == 0 { 0.5 } else { 1.5 };
        pos += 2.5 * dt * dir;
        if pos <= 0.0 {
            pos = -pos;
            dir = 1.0;
        }
        if pos >= 500.0 {
            pos = 1000.0 - pos;
            dir = -1.0;
        }
        l.update_dt(&[pos], reward(&bumps, &[pos]), dt).unwrap();
        t += 1;
    }
    let found = read_out(&l, Kind::Reward);
    assert!(
        finds_exactly(&found, &[(120.0, 1.0), (380.0, 0.7)], 10.0),
        "{found:?}"
    );
}

#[cfg(feature = "serde")]
#[test]
fn a_restored_learner_continues_bit_identically() {
    let bumps: [(&[f64], f64); 2] = [(&[100.0], 1.0), (&[300.0], -0.8)];
    let mut whole = ManyParams::new().build::<f64, _, 8>(vec![0.0]).unwrap();
    let mut half = whole.clone();
    let mut noise = Noise(9);
    let samples: Vec<(f64, f64)> = (0..3000)
        .map(|t| {
            let phase = (t * 5 % 1000) as f64;
            let s = if phase <= 500.0 {
                phase
            } else {
                1000.0 - phase
            };
            (
                s + 2.0 * noise.normal(),
                reward(&bumps, &[s]) + 0.01 * noise.normal(),
            )
        })
        .collect();
    for (i, &(s, r)) in samples.iter().enumerate() {
        whole.update(&[s], r).unwrap();
        if i < 1234 {
            half.update(&[s], r).unwrap();
        }
    }
    let json = serde_json::to_string(&half).unwrap();
    let mut resumed: ManyRewards<f64, Vec<f64>, 8> = serde_json::from_str(&json).unwrap();
    assert_eq!(resumed, half);
    for &(s, r) in &samples[1234..] {
        resumed.update(&[s], r).unwrap();
    }
    assert_eq!(resumed, whole);
    assert!(!whole.is_empty());
}

/// A snapshot with one field edited is refused, naming the field (and never panics).
#[cfg(feature = "serde")]
#[test]
fn an_edited_snapshot_is_refused_by_field() {
    let bumps: [(&[f64], f64); 2] = [(&[100.0, 50.0], 1.0), (&[300.0, 50.0], -0.8)];
    let mut l = ManyParams::new().build::<f64, _, 4>(vec![0.0; 2]).unwrap();
    for t in 0..2000 {
        let phase = (t * 5 % 1000) as f64;
        let s = if phase <= 500.0 {
            phase
        } else {
            1000.0 - phase
        };
        l.update(&[s, 50.0], reward(&bumps, &[s, 50.0])).unwrap();
    }
    assert!(!l.is_empty());
    let good: serde_json::Value = serde_json::to_value(&l).unwrap();
    let read = |v: &serde_json::Value| {
        serde_json::from_value::<ManyRewards<f64, Vec<f64>, 4>>(v.clone())
            .map_err(|e| e.to_string())
    };
    assert_eq!(read(&good).unwrap(), l);
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        ("version", Box::new(|v| v["version"] = 7.into()), "version"),
        (
            "params",
            Box::new(|v| v["params"]["prominence"] = (-1.0).into()),
            "params",
        ),
        (
            "scratch",
            Box::new(|v| v["scratch"] = serde_json::json!([1.0])),
            "scratch",
        ),
        (
            "origin",
            Box::new(|v| v["origin"] = serde_json::json!([1.0, 2.0, 3.0])),
            "origin",
        ),
        (
            "samples",
            Box::new(|v| v["smooth_r"]["state"]["samples"] = 3.into()),
            "samples",
        ),
        (
            "place scale",
            Box::new(|v| v["place"]["scale"] = serde_json::json!({"Finite": 5.0})),
            "place",
        ),
        (
            "entry scale",
            Box::new(|v| v["entries"][0]["place"]["scale"] = serde_json::json!({"Finite": 5.0})),
            "entries",
        ),
        (
            "entry weight",
            Box::new(|v| v["entries"][0]["weight"] = (-3.0).into()),
            "entries",
        ),
        ("clock", Box::new(|v| v["clock"] = (-5.0).into()), "clock"),
        (
            "last_seen after the clock",
            Box::new(|v| v["entries"][0]["last_seen"] = 1e300.into()),
            "entries",
        ),
        (
            "samples over visits",
            Box::new(|v| v["entries"][0]["place"]["state"]["samples"] = u64::MAX.into()),
            "entries",
        ),
        (
            "a companion fed otherwise than the mean it follows",
            Box::new(|v| v["smooth_r"]["state"]["mass"] = 1.5.into()),
            "smooth_r",
        ),
        (
            "an entry's level fed otherwise than its place",
            Box::new(|v| v["entries"][0]["level"]["state"]["samples"] = 1.into()),
            "entries",
        ),
        (
            "a typical reward that is not the estimate's",
            Box::new(|v| v["typical"] = 123.0.into()),
            "typical",
        ),
        (
            "a negative width",
            Box::new(|v| v["entries"][0]["level"]["state"]["mean"][1] = (-5.0).into()),
            "width",
        ),
        (
            "bump dimension",
            Box::new(|v| v["bump"]["state"]["mean"] = serde_json::json!([1.0])),
            "bump",
        ),
    ];
    for (what, edit, field) in cases {
        let mut v = good.clone();
        edit(&mut v);
        let err = read(&v).expect_err(what);
        assert!(err.contains(field), "{what}: {err}");
    }
}

#[cfg(feature = "alloc")]
#[test]
fn a_capacity_chosen_at_run_time_learns_as_the_static_type() {
    use anticipate::ManyRewardsDyn;
    let bumps: [(&[f64], f64); 2] = [(&[100.0], 1.0), (&[300.0], -0.8)];
    let mut fixed = ManyParams::new().build::<f64, _, 8>(vec![0.0]).unwrap();
    let mut dynamic = ManyRewardsDyn::build(ManyParams::new(), 8, vec![0.0]).unwrap();
    for t in 0..3000 {
        let phase = (t * 5 % 1000) as f64;
        let s = if phase <= 500.0 {
            phase
        } else {
            1000.0 - phase
        };
        fixed.update(&[s], reward(&bumps, &[s])).unwrap();
        dynamic.update(&[s], reward(&bumps, &[s])).unwrap();
    }
    assert_eq!(dynamic.capacity(), 8);
    assert_eq!(dynamic, ManyRewardsDyn::C8(Box::new(fixed.clone())));
    assert_eq!(dynamic.ranked(Kind::Reward).len(), 1);
    match ManyRewardsDyn::<f64, Vec<f64>>::build(ManyParams::new(), 5, vec![0.0]) {
        Err(anticipate::Error::InvalidParameter { name, .. }) => assert_eq!(name, "capacity"),
        other => panic!("{other:?}"),
    }
}

/// The corridor of the version-1 fixtures: four bumps, one of them a punishment, swept at 5
/// a step (the fixtures were written by the learner of snapshot version 1, at 700 and 1400
/// samples of this sweep).
#[cfg(feature = "serde")]
fn fixture_sample(t: usize) -> (f64, f64) {
    let phase = (t * 5) % 1000;
    let s = if phase <= 500 { phase } else { 1000 - phase } as f64;
    let r = [(60.0, 1.0), (190.0, 0.5), (320.0, -0.8), (450.0, 0.35)]
        .iter()
        .map(|&(c, h): &(f64, f64)| h * (-0.5 * ((s - c) / 20.0_f64).powi(2)).exp())
        .fold(0.0, |a: f64, b: f64| if b.abs() > a.abs() { b } else { a });
    (s, r)
}

#[cfg(feature = "serde")]
#[test]
fn a_version_1_state_is_read_and_continues_as_version_1_did() {
    // Version 1 measured the typical reward by a stochastic-approximation median; a state it
    // saved goes on with that rule, bit for bit as the version-1 learner went on.
    let at_700 = include_str!("fixtures/many-v1-at-700.json");
    let at_1400 = include_str!("fixtures/many-v1-at-1400.json");
    let mut resumed: ManyRewards<f64, [f64; 1], 16> = serde_json::from_str(at_700).unwrap();
    assert_eq!(resumed.params().background, 0.5);
    for t in 700..1400 {
        let (s, r) = fixture_sample(t);
        resumed.update(&[s], r).unwrap();
    }
    let then: ManyRewards<f64, [f64; 1], 16> = serde_json::from_str(at_1400).unwrap();
    assert_eq!(resumed, then);
    // Written again, it differs from the version-1 file only by the fields version 2 adds.
    let mut written = serde_json::to_value(&resumed).unwrap();
    assert_eq!(written["params"]["background"], 0.5);
    assert!(written["typical_estimate"].is_null());
    written["params"]
        .as_object_mut()
        .unwrap()
        .remove("background");
    written.as_object_mut().unwrap().remove("typical_estimate");
    let old: serde_json::Value = serde_json::from_str(at_1400).unwrap();
    assert!(written == old, "the state written differs from version 1's");
    // A version-2 field in a version-1 state (or its absence in version 2) is refused.
    let mut v: serde_json::Value = serde_json::from_str(at_700).unwrap();
    v["version"] = 2.into();
    let err = serde_json::from_value::<ManyRewards<f64, [f64; 1], 16>>(v).unwrap_err();
    assert!(err.to_string().contains("typical_estimate"), "{err}");
}

#[test]
fn seven_bumps_that_fill_the_corridor_are_all_found() {
    // Bumps of width 20 from 0.3 to 1, 70 to 80 apart: the reward is above 0.3 half of the
    // time, so the lowest bumps stand out only from the dips between them (the comparison's
    // corridor of seven; with the median as the background, 0/10 of its seeds).
    let bumps: [(&[f64], f64); 7] = [
        (&[25.0], 0.32),
        (&[100.0], 0.9),
        (&[175.0], 0.31),
        (&[250.0], 0.6),
        (&[325.0], 1.0),
        (&[400.0], 0.4),
        (&[475.0], 0.8),
    ];
    let truth: Vec<(f64, f64)> = bumps.iter().map(|(c, h)| (c[0], *h)).collect();
    for seed in 1..=5 {
        let l = corridor(&bumps, 3000, 250.0, 2.0, 0.02, seed);
        let found = read_out(&l, Kind::Reward);
        assert!(
            finds_exactly(&found, &truth, 10.0),
            "seed {seed}: {found:?}"
        );
        assert!(read_out(&l, Kind::Punishment).is_empty(), "seed {seed}");
    }
}

#[test]
fn a_wide_punishment_does_not_make_the_plateau_a_reward() {
    // The punishment takes a fifth of the sweep: the 10 % quantile lies inside it, and the
    // plateau at 0 around it would stand out from it. The plateau is the background.
    let bumps: [(&[f64], f64); 2] = [(&[100.0], 1.0), (&[300.0], -0.8)];
    for seed in 1..=5 {
        let l = corridor(&bumps, 3000, 250.0, 2.0, 0.02, seed);
        let rewards: Vec<f64> = l.ranked(Kind::Reward).map(|a| a.sensation()[0]).collect();
        assert_eq!(rewards.len(), 1, "seed {seed}: {rewards:?}");
        assert!((rewards[0] - 100.0).abs() < 5.0, "seed {seed}: {rewards:?}");
        assert!(l.typical_reward().abs() < 0.05, "seed {seed}");
    }
}

#[test]
fn zz_sizes() {
    let m = ManyParams::new().build::<f64, _, 16>(vec![0.0; 3]).unwrap();
    println!(
        "SIZE Vec f64 N16 D3: inline {} + heap {}",
        std::mem::size_of_val(&m),
        m.vectors_stored() * 3 * 8
    );
    let a = ManyParams::new().build::<f32, _, 16>([0.0f32; 3]).unwrap();
    println!("SIZE [f32;3] N16: {}", std::mem::size_of_val(&a));
    let a = ManyParams::new().build::<f32, _, 4>([0.0f32; 3]).unwrap();
    println!("SIZE [f32;3] N4: {}", std::mem::size_of_val(&a));
    let a = ManyParams::new().build::<f64, _, 16>([0.0f64; 3]).unwrap();
    println!("SIZE [f64;3] N16: {}", std::mem::size_of_val(&a));
}

#[test]
fn punishments_that_fill_the_corridor_leave_the_plateau_the_background() {
    // Two punishments of width 25 take about half of the sweep: no plateau by the quartiles,
    // and the 10 % quantile lies inside them. The background is the plateau at 0 around
    // them (the high quantile, nearer the median): no reward is made of it, and each
    // punishment is found with about its width.
    let bumps: [(&[f64], f64); 2] = [(&[150.0], -1.0), (&[350.0], -1.0)];
    for seed in 1..=3 {
        let l = corridor(&bumps, 8000, 250.0, 0.0, 0.0, seed);
        assert_eq!(l.ranked(Kind::Reward).count(), 0, "seed {seed}");
        assert!(
            l.typical_reward().abs() < 0.05,
            "seed {seed}: {}",
            l.typical_reward()
        );
        let found = read_out(&l, Kind::Punishment);
        assert!(
            finds_exactly(&found, &[(150.0, -1.0), (350.0, -1.0)], 5.0),
            "seed {seed}: {found:?}"
        );
        assert!(l
            .ranked(Kind::Punishment)
            .all(|e| (e.width() - 25.0).abs() < 5.0));
    }
}

#[test]
fn samples_taken_keeping_the_background_do_not_move_the_typical_reward() {
    // A learner that stays at a reward of 1 (as an agent at its goal) after a walk at 0:
    // fed normally, the reward becomes the typical one; kept aside, the typical stays 0.
    let mut fed = ManyParams::new().build::<f64, _, 8>([0.0]).unwrap();
    let mut kept = fed.clone();
    for t in 0..200 {
        fed.update(&[t as f64], 0.0).unwrap();
        kept.update(&[t as f64], 0.0).unwrap();
    }
    for _ in 0..2000 {
        fed.update(&[300.0], 1.0).unwrap();
        kept.update_dt_keeping_background(&[300.0], 1.0, 1.0)
            .unwrap();
    }
    assert!(fed.typical_reward() > 0.9, "{}", fed.typical_reward());
    assert!(
        kept.typical_reward().abs() < 1e-9,
        "{}",
        kept.typical_reward()
    );
    // And the state it leaves reads back and goes on identically.
    #[cfg(feature = "serde")]
    {
        let json = serde_json::to_string(&kept).unwrap();
        let mut back: ManyRewards<f64, [f64; 1], 8> = serde_json::from_str(&json).unwrap();
        back.update(&[0.0], 0.0).unwrap();
        kept.update(&[0.0], 0.0).unwrap();
        assert_eq!(back, kept);
    }
}

#[test]
fn a_run_that_begins_on_a_reward_keeps_it() {
    // The robot starts on the bump at 75 and walks off it: when the reward has fallen by
    // one prominence, the background has seen nothing else, so the peak is judged later,
    // once the background has seen the fall. The second bump is passed at step 200.
    let bumps: [(&[f64], f64); 2] = [(&[75.0], 1.0), (&[425.0], 0.6)];
    for seed in 1..=5 {
        let l = corridor(&bumps, 240, 75.0, 2.0, 0.01, seed);
        let found = read_out(&l, Kind::Reward);
        assert!(
            finds_exactly(&found, &[(75.0, 1.0), (425.0, 0.6)], 10.0),
            "seed {seed}: {found:?}"
        );
        // Its width measured against the background, not its own level (20 here).
        let first = l.ranked(Kind::Reward).next().unwrap();
        assert!(
            first.width() > 10.0 && first.width() < 40.0,
            "seed {seed}: width {}",
            first.width()
        );
    }
}

#[cfg(feature = "serde")]
#[test]
fn a_first_peak_that_never_stands_out_is_dropped() {
    // A run that begins with a dip of 0.2 below 0.3 lasting 10 steps, then stays at 0.3:
    // the first fall is more than a prominence (0.1), and the climb out of it comes before
    // the background has settled near its bottom, so the first peak never stands out. (A
    // dip of 20 steps lets the background settle there first, and the start is kept as a
    // reward of 0.3: measured, documented in `many.rs`.)
    let mut l = ManyParams::new().build::<f64, _, 8>([0.0]).unwrap();
    let mut held = false;
    for t in 0..2000 {
        let dip = 0.2 * (1.0 - (t as f64 - 5.0).abs() / 5.0).max(0.0);
        l.update(&[t as f64], 0.3 - dip).unwrap();
        held |= serde_json::to_string(&l).unwrap().contains("\"fall\":{");
    }
    assert!(held, "the first peak was never held provisionally");
    assert_eq!(l.len(), 0, "{:?}", read_out(&l, Kind::Reward));
}

#[cfg(feature = "serde")]
#[test]
fn a_provisional_first_peak_resumes_bit_identically() {
    // Snapshot taken while the first peak waits for the background to see its fall.
    let bumps: [(&[f64], f64); 1] = [(&[75.0], 1.0)];
    let mut whole = ManyParams::new().build::<f64, _, 8>(vec![0.0]).unwrap();
    let mut noise = Noise(3);
    let samples: Vec<(f64, f64)> = (0..400)
        .map(|t| {
            let s = (75.0 + 2.5 * t as f64) % 500.0;
            (s + noise.normal(), reward(&bumps, &[s]))
        })
        .collect();
    let mut states = Vec::new();
    for &(s, r) in &samples {
        whole.update(&[s], r).unwrap();
        states.push(serde_json::to_string(&whole).unwrap());
    }
    let provisional: Vec<usize> = (0..states.len())
        .filter(|&i| states[i].contains("\"fall\":{"))
        .collect();
    assert!(!provisional.is_empty(), "no state held a provisional peak");
    let at = provisional[provisional.len() / 2];
    let mut resumed: ManyRewards<f64, Vec<f64>, 8> = serde_json::from_str(&states[at]).unwrap();
    for &(s, r) in &samples[at + 1..] {
        resumed.update(&[s], r).unwrap();
    }
    assert_eq!(resumed, whole);
    assert_eq!(whole.ranked(Kind::Reward).count(), 1);

    // A fall that updates could not have recorded is refused, naming it (found by a cold
    // test: edited distances made an entry 1e294 wide).
    let good: serde_json::Value = serde_json::from_str(&states[at]).unwrap();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let edits: Vec<(&str, Edit)> = vec![
        (
            "a gap",
            Box::new(|v| v["pending"]["fall"]["distance"][0] = (-1.0).into()),
        ),
        (
            "unset rungs set",
            Box::new(|v| v["pending"]["fall"]["distance"] = serde_json::json!(vec![1e300; 8])),
        ),
        (
            "a negative distance",
            Box::new(|v| v["pending"]["fall"]["distance"][0] = (-2.0).into()),
        ),
        (
            "a reward above the level",
            Box::new(|v| v["pending"]["fall"]["reward"][0] = 2.0.into()),
        ),
    ];
    for (what, edit) in edits {
        let mut v = good.clone();
        edit(&mut v);
        let e = serde_json::from_value::<ManyRewards<f64, Vec<f64>, 8>>(v).unwrap_err();
        assert!(e.to_string().contains("pending.fall"), "{what}: {e}");
    }
}

#[test]
fn a_first_extreme_gives_way_to_passes_over_a_tall_bump() {
    // Found by a cold test: started on a bump 5 high, the first (unsmoothed) reward stood
    // 5 % above what passes over the top give, and at k = 400 kept the entry's level above
    // a taller bump's. Passes now replace it: the taller bump ranks first.
    let bumps: [(&[f64], f64); 2] = [(&[75.0], 5.0), (&[425.0], 5.2)];
    for seed in 1..=3 {
        let l = corridor(&bumps, 1200, 75.0, 2.0, 0.01, seed);
        let found: Vec<(f64, f64)> = l
            .ranked(Kind::Reward)
            .map(|a| (a.sensation()[0], a.reward()))
            .collect();
        assert_eq!(found.len(), 2, "seed {seed}: {found:?}");
        assert!((found[0].0 - 425.0).abs() < 5.0, "seed {seed}: {found:?}");
        assert!((found[1].0 - 75.0).abs() < 5.0, "seed {seed}: {found:?}");
        assert!(found[1].1 < 5.0, "seed {seed}: {found:?}");
    }
}

#[test]
fn a_run_that_begins_in_a_pit_keeps_it() {
    // The mirror of a run that begins on a reward (found by a cold test: the first
    // candidate is a climb, so a pit under the start was only found on a second pass).
    let bumps: [(&[f64], f64); 2] = [(&[75.0], -1.0), (&[425.0], 0.6)];
    for seed in 1..=5 {
        // At step 40 the robot, heading down from 75, is at 25: it has left the pit once
        // and not come back to it.
        let early = corridor(&bumps, 40, 75.0, 2.0, 0.01, seed);
        let pits = read_out(&early, Kind::Punishment);
        assert!(
            finds_exactly(&pits, &[(75.0, -1.0)], 10.0),
            "seed {seed}, step 40: {pits:?}"
        );
        let l = corridor(&bumps, 240, 75.0, 2.0, 0.01, seed);
        let pits = read_out(&l, Kind::Punishment);
        assert!(
            finds_exactly(&pits, &[(75.0, -1.0)], 10.0),
            "seed {seed}: {pits:?}"
        );
        let rewards = read_out(&l, Kind::Reward);
        assert!(
            finds_exactly(&rewards, &[(425.0, 0.6)], 10.0),
            "seed {seed}: {rewards:?}"
        );
    }
}

#[cfg(feature = "serde")]
#[test]
fn rewards_near_the_largest_float_keep_a_state_that_reads_back() {
    // Found by a cold test: the robot's rewards times 1e308 (all finite) overflowed the
    // noise estimate's second differences, the P² markers and an entry's weight; the state
    // then held nulls (JSON's NaN and infinities) and could not be read back.
    let bumps: [(&[f64], f64); 2] = [(&[75.0], 1.0), (&[425.0], 1.0)];
    let mut l = ManyParams::new()
        .prominence(1e307)
        .build::<f64, _, 8>([0.0])
        .unwrap();
    let mut noise = Noise(4);
    for t in 0..1200 {
        let phase = (t * 5 % 1000) as f64;
        let s = if phase <= 500.0 {
            phase
        } else {
            1000.0 - phase
        };
        let r = (reward(&bumps, &[s]) + 0.01 * noise.normal()) * 1e308;
        l.update(&[s], r).unwrap();
        assert!(l.typical_reward().is_finite(), "t = {t}");
    }
    // A non-finite number would be written as null, which does not read back as a number.
    let json = serde_json::to_string(&l).unwrap();
    let back: ManyRewards<f64, [f64; 1], 8> = serde_json::from_str(&json).unwrap();
    assert_eq!(back, l);
    let found: Vec<f64> = l.ranked(Kind::Reward).map(|a| a.sensation()[0]).collect();
    assert!(
        found.len() == 2
            && found
                .iter()
                .all(|s| (s - 75.0).abs() < 5.0 || (s - 425.0).abs() < 5.0),
        "{found:?}"
    );
}

/// A cold test: a background share of 1e-20 built a learner whose snapshot did not read
/// back (its P² quantile's markers: 1 − 1e-20 is 1 in f64). Shares that 1 − p cannot tell
/// from 1, or p from 1, are refused; the extremes that are accepted read back.
#[test]
fn background_shares_at_the_ends_of_the_floats_are_refused_or_read_back() {
    for p in [1e-20, 5e-17, 1.0 - 1e-17] {
        assert!(ManyParams::new().background(p).validate().is_err(), "{p}");
    }
    for p in [1.2e-16, 1e-10, 0.5, 1.0 - 1.2e-16] {
        let mut l = ManyParams::new()
            .background(p)
            .build::<f64, _, 8>(vec![0.0])
            .unwrap();
        let mut noise = Noise(3);
        for t in 0..300 {
            let x = (t % 50) as f64;
            l.update(
                &[x],
                reward(&[(&[20.0], 1.0)], &[x]) + 0.01 * noise.normal(),
            )
            .unwrap();
            if t % 100 == 0 || t == 299 {
                let json = serde_json::to_string(&l).unwrap();
                let back: ManyRewards<f64, Vec<f64>, 8> = serde_json::from_str(&json)
                    .unwrap_or_else(|e| panic!("background {p}, sample {t}: {e}"));
                assert_eq!(serde_json::to_string(&back).unwrap(), json);
            }
        }
    }
}
