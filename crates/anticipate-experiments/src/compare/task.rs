//! The tasks: the robot's sweep with its boxes, corridors of several rewards, and the 2-D
//! arena of rewards and punishments, with or without extra dimensions of noise.

use anticipate_sim::{ArenaParams, Bump, KoalaParams};
use rand::{Rng, SeedableRng};
use std::fmt;

/// The generator of a seed's random layout (corridor-7, the arena), apart from the walk's.
const LAYOUT_STREAM: u64 = 0x1A70_0755;

/// Bumps of the corridor of seven.
pub const CORRIDOR7_BUMPS: usize = 7;
/// Least distance between two bumps of the corridor of seven: two bumps of width 20 closer
/// than about 70 do not form separate peaks when their heights differ (issue 10).
pub const CORRIDOR7_GAP: f64 = 70.0;
/// Rewards and punishments of the arena: two of each, a count the paper's system could name
/// with its two desired and two avoided extremes, so that where it fails it is by pairing
/// coordinates, not by counting.
pub const ARENA_REWARDS: usize = 2;
/// See [`ARENA_REWARDS`].
pub const ARENA_PUNISHMENTS: usize = 2;
/// The arena's bumps: width 20, at least 3 widths apart and 75 from the border (issue 10).
pub const ARENA_WIDTH: f64 = 20.0;
/// See [`ARENA_WIDTH`].
pub const ARENA_GAP: f64 = 60.0;
/// See [`ARENA_WIDTH`].
pub const ARENA_MARGIN: f64 = 75.0;
/// The arena's runs take this many times the budget: a random-waypoint walk passes close
/// to every centre much later than a sweep passes each box (docs/comparison.md measures
/// the closest pass).
pub const ARENA_BUDGET_FACTOR: usize = 5;

/// A task: a robot to learn from and the sensation's dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Task {
    /// The paper's robot (two boxes), with `noise` extra sensation dimensions of uniform
    /// noise over the range: D = 1 + `noise`.
    Robot {
        /// Dimensions of pure noise beside the informative one.
        noise: usize,
    },
    /// A corridor of four rewards of different heights (1, 0.5, 0.8, 0.35 at 60, 190, 320,
    /// 450), D = 1.
    Corridor,
    /// A corridor of seven rewards, per seed: heights uniform in 0.3–1, positions uniform
    /// among those at least [`CORRIDOR7_GAP`] apart within 20–480, width 20; D = 1.
    Corridor7,
    /// The 2-D arena (a random-waypoint walk over [0, 500]², sensation = position with
    /// noise) with [`ARENA_REWARDS`] rewards and [`ARENA_PUNISHMENTS`] punishments placed
    /// per seed by [`ArenaParams::scattered`], and `noise` extra dimensions: D = 2 + `noise`.
    Arena {
        /// Dimensions of pure noise beside the two informative ones.
        noise: usize,
    },
}

/// A true reward (height > 0) or punishment (height < 0), over the informative dimensions.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Where it peaks, over the informative dimensions.
    pub at: Vec<f64>,
    /// Its signed height.
    pub height: f64,
}

impl Task {
    /// Sensation dimensions: the informative ones, then the noise.
    pub fn dims(&self) -> usize {
        match *self {
            Task::Robot { noise } => 1 + noise,
            Task::Corridor | Task::Corridor7 => 1,
            Task::Arena { noise } => 2 + noise,
        }
    }

    /// Informative dimensions: 1 on the corridors, 2 in the arena.
    pub fn informative(&self) -> usize {
        match self {
            Task::Arena { .. } => 2,
            _ => 1,
        }
    }

    /// Uninformative (noise) dimensions.
    pub fn noise(&self) -> usize {
        self.dims() - self.informative()
    }

    /// Whether the robot is the 2-D arena's.
    pub fn is_arena(&self) -> bool {
        matches!(self, Task::Arena { .. })
    }

    /// How close a read-out must be to a bump: 15 on the corridors, 20 in the arena
    /// (issue 10's target).
    pub fn tolerance(&self) -> f64 {
        if self.is_arena() {
            20.0
        } else {
            super::TOLERANCE
        }
    }

    /// Samples per run for a budget of `budget`: [`ARENA_BUDGET_FACTOR`] times more in the
    /// arena.
    pub fn budget(&self, budget: usize) -> usize {
        if self.is_arena() {
            budget * ARENA_BUDGET_FACTOR
        } else {
            budget
        }
    }

    /// Samples between two read-outs: [`super::EVERY`] on the corridors, 5 times that in
    /// the arena (whose runs are 5 times longer and whose maps are read on a plane).
    pub fn every(&self) -> usize {
        if self.is_arena() {
            super::EVERY * ARENA_BUDGET_FACTOR
        } else {
            super::EVERY
        }
    }

    /// Actions of the Q-learner: towards or away from the landmark on the corridors; in the
    /// arena the step's compass direction (east, north, west, south, by its larger
    /// component).
    pub fn actions(&self) -> usize {
        if self.is_arena() {
            4
        } else {
            2
        }
    }

    /// The simulated corridor robot of this seed (corridor-7's layout depends on it).
    ///
    /// # Panics
    /// On the arena, which is not a corridor: see [`Task::arena`].
    pub fn sim(&self, seed: u64) -> KoalaParams {
        let robot = KoalaParams::default();
        match self {
            Task::Robot { .. } => robot,
            Task::Corridor => KoalaParams {
                boxes: vec![60.0, 190.0, 320.0, 450.0],
                heights: vec![1.0, 0.5, 0.8, 0.35],
                ..robot
            },
            Task::Corridor7 => {
                // Uniform over the layouts with gaps ≥ CORRIDOR7_GAP: sorted uniform points
                // in the slack, then the gaps added back.
                let mut rng = rand_pcg::Pcg64::seed_from_u64(seed ^ LAYOUT_STREAM);
                let (lo, hi) = (20.0, 480.0);
                let slack = hi - lo - (CORRIDOR7_BUMPS - 1) as f64 * CORRIDOR7_GAP;
                let mut u: Vec<f64> = (0..CORRIDOR7_BUMPS)
                    .map(|_| rng.random::<f64>() * slack)
                    .collect();
                u.sort_by(f64::total_cmp);
                let boxes = u
                    .iter()
                    .enumerate()
                    .map(|(i, v)| lo + v + i as f64 * CORRIDOR7_GAP)
                    .collect();
                let heights = (0..CORRIDOR7_BUMPS)
                    .map(|_| rng.random_range(0.3..1.0))
                    .collect();
                KoalaParams {
                    boxes,
                    heights,
                    ..robot
                }
            }
            Task::Arena { .. } => panic!("the arena is not a corridor"),
        }
    }

    /// The arena of this seed (its bumps from [`ArenaParams::scattered`]; no extra
    /// dimensions: the harness adds them from a generator of their own, as for the robot,
    /// so that the walk is the same whatever D).
    ///
    /// # Panics
    /// On a corridor task.
    pub fn arena(&self, seed: u64) -> ArenaParams {
        assert!(self.is_arena(), "{self} is not the arena");
        let size = 500.0;
        let bumps = ArenaParams::scattered(
            ARENA_REWARDS,
            ARENA_PUNISHMENTS,
            ARENA_WIDTH,
            ARENA_GAP,
            ARENA_MARGIN,
            size,
            seed ^ LAYOUT_STREAM,
        )
        .expect("four bumps 60 apart fit in 350 × 350");
        ArenaParams {
            size,
            bumps,
            ..ArenaParams::default()
        }
    }

    /// The true rewards and punishments of this seed, over the informative dimensions.
    pub fn targets(&self, seed: u64) -> Vec<Target> {
        if self.is_arena() {
            let bumps: Vec<Bump> = self.arena(seed).bumps;
            bumps
                .iter()
                .map(|b| Target {
                    at: b.center.to_vec(),
                    height: b.height,
                })
                .collect()
        } else {
            let sim = self.sim(seed);
            let heights = if sim.heights.is_empty() {
                vec![1.0; sim.boxes.len()]
            } else {
                sim.heights.clone()
            };
            sim.boxes
                .iter()
                .zip(heights)
                .map(|(&b, h)| Target {
                    at: vec![b],
                    height: h * sim.peak,
                })
                .collect()
        }
    }
}

/// Its name in the tables and file names: `robot`, `robot+N`, `corridor-4`, `corridor-7`,
/// `arena`, `arena+N`.
impl fmt::Display for Task {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Task::Robot { noise: 0 } => write!(f, "robot"),
            Task::Robot { noise } => write!(f, "robot+{noise}"),
            Task::Corridor => write!(f, "corridor-4"),
            Task::Corridor7 => write!(f, "corridor-7"),
            Task::Arena { noise: 0 } => write!(f, "arena"),
            Task::Arena { noise } => write!(f, "arena+{noise}"),
        }
    }
}

/// The comparison's tasks, in the order of its tables: the robot, the two corridors, the
/// arena (if `max_dims` ≥ 2), then the robot with 1 to `max_dims − 1` noise dimensions and
/// the arena with 1 to `max_dims − 2`.
pub fn tasks(max_dims: usize) -> Vec<Task> {
    let mut out = vec![Task::Robot { noise: 0 }, Task::Corridor, Task::Corridor7];
    if max_dims >= 2 {
        out.push(Task::Arena { noise: 0 });
    }
    out.extend((2..=max_dims).map(|dims| Task::Robot { noise: dims - 1 }));
    out.extend((3..=max_dims).map(|dims| Task::Arena { noise: dims - 2 }));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names are the tables' and the figures' file names: pinned.
    #[test]
    fn tasks_are_named_and_sized_as_the_tables_say() {
        let t = tasks(3);
        let names: Vec<String> = t.iter().map(Task::to_string).collect();
        assert_eq!(
            names,
            [
                "robot",
                "corridor-4",
                "corridor-7",
                "arena",
                "robot+1",
                "robot+2",
                "arena+1"
            ]
        );
        let dims: Vec<usize> = t.iter().map(Task::dims).collect();
        assert_eq!(dims, [1, 1, 1, 2, 2, 3, 3]);
        assert_eq!(Task::Corridor.sim(1).boxes.len(), 4);
        assert_eq!(tasks(1).len(), 3);
    }

    /// Corridor-7: seven bumps per seed, 70 apart at least, heights in 0.3–1, a different
    /// layout for each seed.
    #[test]
    fn corridor7_layouts_keep_their_gaps() {
        let mut firsts = Vec::new();
        for seed in 1..=20 {
            let t = Task::Corridor7.targets(seed);
            assert_eq!(t.len(), 7);
            for w in t.windows(2) {
                assert!(w[1].at[0] - w[0].at[0] >= CORRIDOR7_GAP - 1e-9, "{t:?}");
            }
            assert!(t.iter().all(|b| (0.3..1.0).contains(&b.height)));
            assert!(t[0].at[0] >= 20.0 && t[6].at[0] <= 480.0);
            firsts.push(t[0].at[0]);
        }
        firsts.dedup();
        assert_eq!(firsts.len(), 20);
    }

    /// The arena: two rewards and two punishments per seed, the same for every D.
    #[test]
    fn arena_layouts_have_two_rewards_and_two_punishments() {
        let t = Task::Arena { noise: 0 }.targets(3);
        assert_eq!(t.iter().filter(|b| b.height > 0.0).count(), 2);
        assert_eq!(t.iter().filter(|b| b.height < 0.0).count(), 2);
        assert_eq!(t, Task::Arena { noise: 4 }.targets(3));
    }
}
