//! The many-rewards learner ([`anticipate::ManyRewards`]) as the experiments run it: at a
//! capacity chosen at run time, with a record of when each entry appeared and was
//! confirmed (what the Fig. 12 figure draws), and its read-out against the true bumps.
//!
//! The capacity is a const generic of the core learner; the experiments use the core's
//! [`ManyRewardsDyn`] (one monomorphization per capacity in [`CAPACITIES`]).

use crate::error::{Error, Result};
use anticipate::{Kind, ManyParams, ManyRewardsDyn};
use serde::Serialize;

/// The capacities an experiment can ask for: the core's.
pub const CAPACITIES: [usize; 5] = ManyRewardsDyn::<f64, Vec<f64>>::CAPACITIES;

/// Entries weaker than this in |reward| are not read out (issue 10's rule).
pub const READ_OUT: f64 = 0.2;

/// The many-rewards learner of an experiment: its parameters and capacity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Many {
    /// The learner's parameters.
    pub params: ManyParams,
    /// How many entries it can hold: one of [`CAPACITIES`].
    pub capacity: usize,
}

impl Default for Many {
    /// The core's defaults, capacity 16.
    fn default() -> Self {
        Many {
            params: ManyParams::default(),
            capacity: 16,
        }
    }
}

impl Many {
    /// Checks the capacity and the parameters; errors name them (`capacity`, `k`, …).
    pub fn validate(&self) -> Result<()> {
        if !CAPACITIES.contains(&self.capacity) {
            return Err(Error::InvalidOption {
                name: "capacity",
                value: self.capacity.to_string(),
                expected: "4, 8, 16, 32 or 64".into(),
            });
        }
        self.params.validate()?;
        Ok(())
    }

    /// The parameters as summary.json writes them.
    pub fn summary(&self) -> serde_json::Value {
        let p = &self.params;
        serde_json::json!({
            "capacity": self.capacity,
            "k": p.k,
            "prominence": p.prominence,
            "smoothing": p.smoothing,
            "merge_widths": p.merge_widths,
            // JSON has no infinity.
            "forget_after": if p.forget_after.is_finite() { Some(p.forget_after) } else { None },
            "background": p.background,
        })
    }
}

/// One anticipated reward or punishment, copied out of the learner.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Reward or punishment.
    pub kind: Kind,
    /// Where it is.
    pub sensation: Vec<f64>,
    /// Its reward level.
    pub reward: f64,
    /// Its evidence.
    pub weight: f64,
    /// Detections that confirmed it.
    pub visits: u64,
    /// Its estimated width, in sensation units.
    pub width: f64,
    /// The step (from 0, the `t` of trace.csv) of its last confirmation.
    pub last_seen: u64,
}

fn copy(a: &anticipate::Anticipation<f64, Vec<f64>>) -> Entry {
    Entry {
        kind: a.kind(),
        sensation: a.sensation().to_vec(),
        reward: a.reward(),
        weight: a.weight(),
        visits: a.visits(),
        width: a.width(),
        last_seen: step_of(a.last_seen()),
    }
}

/// The step index of a time stamp of the core learner: with durations of 1, its time is
/// the sample's index from 0.
fn step_of(time: f64) -> u64 {
    time.max(0.0).round() as u64
}

/// The life of one entry: when it appeared, where it was after each confirmation, and
/// when it went (merged into another, or replaced), if it did.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Reward or punishment.
    pub kind: Kind,
    /// (step, sensation) when it appeared, then at each step it changed.
    pub changes: Vec<(usize, Vec<f64>)>,
    /// The step at which it went; `None` if it is there at the end.
    pub ended: Option<usize>,
    /// Its reward level at its last change.
    pub reward: f64,
}

/// The many-rewards learner of one run, with the tracks of its entries.
#[derive(Clone, Debug)]
pub struct Runner {
    many: Many,
    inner: ManyRewardsDyn<f64, Vec<f64>>,
    now: Vec<Entry>,
    before: Vec<Entry>,
    /// The track of each entry of `before`, in the same order.
    live: Vec<usize>,
    tracks: Vec<Track>,
}

impl Runner {
    /// A learner for sensations of `dim` components.
    pub fn new(many: Many, dim: usize) -> Result<Runner> {
        many.validate()?;
        Ok(Runner {
            many,
            inner: ManyRewardsDyn::build(many.params, many.capacity, vec![0.0; dim])?,
            now: Vec::new(),
            before: Vec::new(),
            live: Vec::new(),
            tracks: Vec::new(),
        })
    }

    /// Learns the sample of step `step`, then notes which entries appeared, changed or
    /// went: O(entries·D) per step, and only when the entries differ from the step before.
    pub fn update(&mut self, step: usize, s: &[f64], r: f64) -> Result<()> {
        self.inner.update(s, r)?;
        self.now.clear();
        self.now.extend(self.inner.entries().into_iter().map(copy));
        if self.now != self.before {
            self.note(step);
            std::mem::swap(&mut self.now, &mut self.before);
        }
        Ok(())
    }

    /// How many entries there are now.
    pub fn len(&self) -> usize {
        self.before.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.before.is_empty()
    }

    /// Matches the entries now to those before: an unchanged entry keeps its track; a new
    /// one (one visit) starts a track; a changed one continues the track of the nearest
    /// entry of its kind that is gone; the gone ones left over end (merged or replaced).
    fn note(&mut self, step: usize) {
        let mut gone: Vec<bool> = vec![false; self.before.len()];
        let mut kept: Vec<Option<usize>> = vec![None; self.now.len()];
        let mut used = vec![false; self.before.len()];
        for (i, e) in self.now.iter().enumerate() {
            if let Some(j) = (0..self.before.len()).find(|&j| !used[j] && self.before[j] == *e) {
                used[j] = true;
                kept[i] = Some(self.live[j]);
            }
        }
        for (j, u) in used.iter().enumerate() {
            gone[j] = !u;
        }
        let mut live = vec![0; self.now.len()];
        for (i, e) in self.now.iter().enumerate() {
            if let Some(t) = kept[i] {
                live[i] = t;
                continue;
            }
            let from = if e.visits > 1 {
                (0..self.before.len())
                    .filter(|&j| gone[j] && self.before[j].kind == e.kind)
                    .min_by(|&a, &b| {
                        distance(&self.before[a].sensation, &e.sensation)
                            .total_cmp(&distance(&self.before[b].sensation, &e.sensation))
                    })
            } else {
                None
            };
            live[i] = match from {
                Some(j) => {
                    gone[j] = false;
                    let t = self.live[j];
                    self.tracks[t].changes.push((step, e.sensation.clone()));
                    self.tracks[t].reward = e.reward;
                    t
                }
                None => {
                    self.tracks.push(Track {
                        kind: e.kind,
                        changes: vec![(step, e.sensation.clone())],
                        ended: None,
                        reward: e.reward,
                    });
                    self.tracks.len() - 1
                }
            };
        }
        for (j, g) in gone.iter().enumerate() {
            if *g {
                self.tracks[self.live[j]].ended = Some(step);
            }
        }
        self.live = live;
    }

    /// What it anticipates at the end, and the tracks.
    pub fn finish(self) -> Anticipated {
        Anticipated {
            many: self.many,
            entries: self.before,
            typical_reward: self.inner.typical_reward(),
            tracks: self.tracks,
        }
    }
}

/// What the many-rewards learner anticipates at the end of a run.
#[derive(Clone, Debug)]
pub struct Anticipated {
    /// Its parameters.
    pub many: Many,
    /// Its entries at the end, in the learner's order.
    pub entries: Vec<Entry>,
    /// Its typical reward at the end.
    pub typical_reward: f64,
    /// The life of every entry it ever had.
    pub tracks: Vec<Track>,
}

/// A true reward or punishment of the world.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Truth {
    /// Its centre, in sensation units.
    pub center: Vec<f64>,
    /// Its signed height.
    pub height: f64,
}

/// The read-out against the true bumps (issue 10's rules: entries weaker than
/// [`READ_OUT`] are not read; an entry finds a bump if it is of its sign, has at least half
/// its height and lies within the tolerance; every other entry read is spurious).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReadOut {
    /// For each bump, in order, the distance to the entry that finds it (the nearest
    /// qualifying one), `None` if none does.
    pub found: Vec<Option<f64>>,
    /// The entries read that find no bump.
    pub spurious: usize,
    /// The tolerance used, in sensation units.
    pub within: f64,
}

impl ReadOut {
    /// Whether every bump was found and nothing else read.
    pub fn all_found_and_nothing_else(&self) -> bool {
        self.spurious == 0 && self.found.iter().all(Option::is_some)
    }
}

impl Anticipated {
    /// One kind, the most extreme first (rewards from the highest, punishments from the
    /// lowest), as [`anticipate::ManyRewards::ranked`] orders them.
    pub fn ranked(&self, kind: Kind) -> Vec<&Entry> {
        let mut out: Vec<&Entry> = self.entries.iter().filter(|e| e.kind == kind).collect();
        match kind {
            Kind::Reward => out.sort_by(|a, b| b.reward.total_cmp(&a.reward)),
            Kind::Punishment => out.sort_by(|a, b| a.reward.total_cmp(&b.reward)),
        }
        out
    }

    /// The entries read out: |reward| ≥ [`READ_OUT`].
    pub fn read(&self) -> impl Iterator<Item = &Entry> {
        self.entries.iter().filter(|e| e.reward.abs() >= READ_OUT)
    }

    /// The read-out against `truth`, entries within `within` of a bump finding it.
    pub fn read_out(&self, truth: &[Truth], within: f64) -> ReadOut {
        let read: Vec<&Entry> = self.read().collect();
        let mut finds = vec![false; read.len()];
        let found = truth
            .iter()
            .map(|b| {
                let best = read
                    .iter()
                    .enumerate()
                    .filter(|(_, e)| {
                        e.kind == kind_of(b.height) && e.reward.abs() >= 0.5 * b.height.abs()
                    })
                    .map(|(i, e)| (i, distance(&e.sensation, &b.center)))
                    .filter(|&(_, d)| d <= within)
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                best.map(|(i, d)| {
                    finds[i] = true;
                    d
                })
            })
            .collect();
        ReadOut {
            found,
            spurious: finds.iter().filter(|f| !**f).count(),
            within,
        }
    }

    /// The `anticipated` object of summary.json; `names` are the sensation's components.
    pub fn summary(&self, names: &[String]) -> serde_json::Value {
        let list = |kind| {
            self.ranked(kind)
                .into_iter()
                .map(|e| {
                    let sensation: serde_json::Map<String, serde_json::Value> = names
                        .iter()
                        .zip(&e.sensation)
                        .map(|(n, v)| (n.clone(), serde_json::json!(v)))
                        .collect();
                    serde_json::json!({
                        "sensation": sensation,
                        "reward": e.reward,
                        "weight": e.weight,
                        "visits": e.visits,
                        "width": e.width,
                        "last_seen": e.last_seen,
                    })
                })
                .collect::<Vec<_>>()
        };
        serde_json::json!({
            "parameters": self.many.summary(),
            "rewards": list(Kind::Reward),
            "punishments": list(Kind::Punishment),
            "typical_reward": self.typical_reward,
        })
    }
}

/// The kind of entry that finds a bump of this signed height.
pub fn kind_of(height: f64) -> Kind {
    if height < 0.0 {
        Kind::Punishment
    } else {
        Kind::Reward
    }
}

/// Euclidean distance.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A corridor swept back and forth: the sensation and reward of step `t`.
    fn corridor(t: usize, bumps: &[(f64, f64)]) -> (f64, f64) {
        let phase = (t * 5) % 1000;
        let s = if phase <= 500 { phase } else { 1000 - phase } as f64;
        let r = bumps
            .iter()
            .map(|&(c, h)| h * (-0.5 * ((s - c) / 20.0_f64).powi(2)).exp())
            .fold(0.0, f64::max);
        (s, r)
    }

    #[test]
    fn capacities_outside_the_list_are_refused_by_name() {
        for capacity in [0, 5, 65, 1000] {
            let many = Many {
                capacity,
                ..Many::default()
            };
            match Runner::new(many, 1) {
                Err(Error::InvalidOption { name, .. }) => assert_eq!(name, "capacity"),
                other => panic!("{capacity}: {other:?}"),
            }
        }
        for capacity in CAPACITIES {
            let many = Many {
                capacity,
                ..Many::default()
            };
            assert!(Runner::new(many, 2).is_ok());
        }
    }

    /// The tracks agree with the learner: each entry at the end is the last change of a
    /// live track, at its place, and every track starts with one visit's worth of entry.
    #[test]
    fn tracks_end_where_the_entries_are() {
        let bumps = [(60.0, 1.0), (190.0, 0.5), (320.0, 0.8), (450.0, 0.35)];
        let mut runner = Runner::new(Many::default(), 1).unwrap();
        let mut reference = ManyParams::new().build::<f64, _, 16>([0.0]).unwrap();
        for t in 0..800 {
            let (s, r) = corridor(t, &bumps);
            runner.update(t, &[s], r).unwrap();
            reference.update(&[s], r).unwrap();
        }
        let end = runner.finish();
        assert_eq!(end.entries.len(), reference.len());
        let live: Vec<&Track> = end.tracks.iter().filter(|t| t.ended.is_none()).collect();
        assert_eq!(live.len(), end.entries.len());
        for e in &end.entries {
            assert!(
                live.iter()
                    .any(|t| t.kind == e.kind && t.changes.last().unwrap().1 == e.sensation),
                "{e:?} has no track"
            );
        }
        // Four rewards, found on the first pass (steps 0–100 go 0 → 500).
        let ro = end.read_out(
            &bumps.map(|(c, h)| Truth {
                center: vec![c],
                height: h,
            }),
            15.0,
        );
        assert!(ro.found.iter().all(Option::is_some), "{ro:?}");
        // No entry merged or was replaced on this corridor, so each detection is one
        // change of its track: a track has as many changes as its entry has visits.
        assert!(end.tracks.iter().all(|t| t.ended.is_none()));
        for e in &end.entries {
            let t = live
                .iter()
                .find(|t| t.changes.last().unwrap().1 == e.sensation)
                .unwrap();
            assert_eq!(t.changes.len() as u64, e.visits, "{e:?}");
        }
        // The highest bump appears on the first pass (0 → 500 in steps 0–100).
        let at_60 = live
            .iter()
            .find(|t| (t.changes.last().unwrap().1[0] - 60.0).abs() < 15.0)
            .unwrap();
        assert!(at_60.changes[0].0 <= 100, "{at_60:?}");
    }

    /// The step written as `last_seen` is the index of the sample at which the smoothed
    /// reward peaked (the learner smooths it by the plain mean of the `Discount` rule).
    #[test]
    fn last_seen_is_the_step_of_the_peak() {
        let gamma = ManyParams::default().smoothing;
        let mut smooth =
            anticipate::SoftmaxMean::new(0.0, anticipate::Forgetting::Discount { gamma }, [0.0])
                .unwrap();
        let mut runner = Runner::new(Many::default(), 1).unwrap();
        let (mut best, mut peak) = (f64::NEG_INFINITY, 0);
        // One bump at 200, crossed once at 1 per step from 0.
        for t in 0..400 {
            let s = t as f64;
            let r = (-0.5 * ((s - 200.0) / 20.0_f64).powi(2)).exp();
            runner.update(t, &[s], r).unwrap();
            smooth.update(&[r], 0.0).unwrap();
            if smooth.mean()[0] > best {
                (best, peak) = (smooth.mean()[0], t as u64);
            }
        }
        let end = runner.finish();
        assert_eq!(end.entries.len(), 1, "{:?}", end.entries);
        assert!((201..=203).contains(&peak), "{peak}");
        assert_eq!(end.entries[0].last_seen, peak);
    }

    #[test]
    fn the_read_out_counts_weak_far_and_wrong_signed_entries_apart() {
        let entry = |s: f64, reward: f64| Entry {
            kind: if reward > 0.0 {
                Kind::Reward
            } else {
                Kind::Punishment
            },
            sensation: vec![s],
            reward,
            weight: 1.0,
            visits: 1,
            width: 20.0,
            last_seen: 0,
        };
        let a = Anticipated {
            many: Many::default(),
            entries: vec![
                entry(75.0, 0.9),
                entry(430.0, 0.3),  // below half the box's height: spurious
                entry(250.0, 0.1),  // too weak to be read
                entry(250.0, -0.5), // a punishment where there is none
            ],
            typical_reward: 0.0,
            tracks: Vec::new(),
        };
        let truth = [75.0, 425.0].map(|c| Truth {
            center: vec![c],
            height: 1.0,
        });
        let ro = a.read_out(&truth, 15.0);
        assert_eq!(ro.found, vec![Some(0.0), None]);
        assert_eq!(ro.spurious, 2);
        assert!(!ro.all_found_and_nothing_else());
    }
}
