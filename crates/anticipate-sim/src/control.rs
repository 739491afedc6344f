//! Tasks for acting (issue 12): the robot chooses its own velocity, continuously, each
//! step; the same rewards and punishments as [`Koala`](crate::Koala)'s corridor and the
//! [`Arena`](crate::Arena), through [`KoalaParams::reward_at`] and [`ArenaParams::reward_at`].
//!
//! Two regimes: [`Regime::Stationary`], where rewards never change (the best policy goes
//! to the highest reward and stays), and [`Regime::Foraging`], where a reward bump pays
//! only while its resource lasts: the robot's presence consumes it and it regrows over a
//! set time, so the best policy moves between rewards. Punishments are never consumed.
//!
//! [`Oracle`] is the upper bound: it knows the bumps and their resources.
//!
//! ```
//! use anticipate_sim::control::{ControlTask, Layout, Oracle, Regime};
//! use anticipate_sim::ArenaParams;
//!
//! let mut task = ControlTask::new(Layout::Arena(ArenaParams::default()), Regime::Stationary, 1)?;
//! let mut oracle = Oracle::default();
//! let mut total = 0.0;
//! for _ in 0..400 {
//!     let a = oracle.action(&task);
//!     total += task.step(&a);
//! }
//! assert!(total / 400.0 > 0.5); // it reached a reward within the first 100 steps
//! # Ok::<(), anticipate_sim::ParamError>(())
//! ```

use crate::arena::{ArenaParams, Sensing};
use crate::error::ParamError;
use crate::exp::exp;
use crate::koala::KoalaParams;
use crate::normal::standard_normal;
use rand::SeedableRng;
use rand_pcg::Pcg64;
use std::cmp::Reverse;

/// Whether rewards are consumed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Regime {
    /// Rewards never change.
    Stationary,
    /// Each reward bump pays its height times its resource, in [0, 1]. The resource falls
    /// at rate presence / `drain` (presence: the bump's own Gaussian profile at the robot,
    /// 1 at its centre) and regrows at 1 / `regrow` per unit of time, up to 1.
    Foraging {
        /// Time at a bump's centre that exhausts a full resource: > 0.
        drain: f64,
        /// Time an empty resource takes to regrow in full: > 0.
        regrow: f64,
    },
}

impl Regime {
    /// Foraging with a resource that lasts 50 steps at the centre and regrows in 500:
    /// long enough to be worth the trip between the arena's two rewards (~390 units, ~160
    /// steps at 2.5 a step), short enough that staying is not the best policy.
    pub const FORAGING: Regime = Regime::Foraging {
        drain: 50.0,
        regrow: 500.0,
    };
}

/// Where the robot acts.
#[derive(Clone, Debug, PartialEq)]
pub enum Layout {
    /// The corridor of `koala`: position along the line in `range`, sensed with noise; the
    /// robot's velocity is its action, |v| ≤ `v_max`.
    Corridor {
        /// Boxes, heights, width, noise, start and range; the sweep fields are unused.
        koala: KoalaParams,
        /// The largest speed: > 0 (the sweep's 2.5 units a step by default).
        v_max: f64,
    },
    /// The 2-D arena: velocity (vx, vy) with |v| ≤ `speed`, sensing position or distances
    /// to landmarks.
    Arena(ArenaParams),
}

impl Layout {
    /// The corridor with `koala`'s defaults (boxes at 75 and 425) and v_max = 2.5.
    pub fn corridor() -> Layout {
        Layout::Corridor {
            koala: KoalaParams::default(),
            v_max: 2.5,
        }
    }

    /// Three landmarks at three corners of an arena of side `size`: distances to them
    /// determine the position, nonlinearly.
    pub fn landmarks(size: f64) -> Sensing {
        Sensing::Landmarks(vec![[0.0, 0.0], [size, 0.0], [0.0, size]])
    }
}

/// A bump as the tasks see it, whichever the layout: centre (y = 0 on the corridor),
/// signed height, width.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskBump {
    /// Centre.
    pub center: [f64; 2],
    /// Signed height (at full resource).
    pub height: f64,
    /// Standard deviation.
    pub width: f64,
}

/// A task: the layout, the regime, the robot's position and the bumps' resources. Each
/// [`step`](Self::step) applies a velocity for `dt` = 1 and returns the reward received
/// at the new position; [`sensation`](Self::sensation) is what it senses there.
#[derive(Clone, Debug)]
pub struct ControlTask {
    layout: Layout,
    regime: Regime,
    /// The layout with the bumps' heights scaled by their resources: what `reward_at` sees.
    current: Layout,
    bumps: Vec<TaskBump>,
    resource: Vec<f64>,
    position: [f64; 2],
    sensation: Vec<f64>,
    rng: Pcg64,
    t: u64,
}

impl ControlTask {
    /// The task, checked, its noise from `seed`.
    pub fn new(layout: Layout, regime: Regime, seed: u64) -> Result<ControlTask, ParamError> {
        let bad = |name, value: f64, expected: &str| ParamError {
            name,
            value: format!("{value:?}"),
            expected: expected.into(),
        };
        if let Regime::Foraging { drain, regrow } = regime {
            for (name, v) in [("drain", drain), ("regrow", regrow)] {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(bad(name, v, "a finite time > 0"));
                }
            }
        }
        let (bumps, position) = match &layout {
            Layout::Corridor { koala, v_max } => {
                koala.validate()?;
                if !(*v_max > 0.0 && v_max.is_finite()) {
                    return Err(bad("v_max", *v_max, "a finite speed > 0"));
                }
                let bumps: Vec<TaskBump> = koala
                    .boxes
                    .iter()
                    .enumerate()
                    .map(|(i, &b)| TaskBump {
                        center: [b, 0.0],
                        height: koala.peak * koala.heights.get(i).copied().unwrap_or(1.0),
                        width: koala.width,
                    })
                    .collect();
                (bumps, [koala.start, 0.0])
            }
            Layout::Arena(arena) => {
                arena.validate()?;
                let bumps: Vec<TaskBump> = arena
                    .bumps
                    .iter()
                    .map(|b| TaskBump {
                        center: b.center,
                        height: b.height,
                        width: b.width,
                    })
                    .collect();
                (bumps, arena.start)
            }
        };
        let mut current = layout.clone();
        if let Layout::Corridor { koala, .. } = &mut current {
            // One height per box, so that the resources can scale each.
            koala.heights = (0..koala.boxes.len())
                .map(|i| koala.heights.get(i).copied().unwrap_or(1.0))
                .collect();
        }
        let n = bumps.len();
        let mut task = ControlTask {
            layout,
            regime,
            current,
            bumps,
            resource: vec![1.0; n],
            position,
            sensation: Vec::new(),
            rng: Pcg64::seed_from_u64(seed),
            t: 0,
        };
        task.sense();
        Ok(task)
    }

    /// The bumps at full resource.
    pub fn bumps(&self) -> &[TaskBump] {
        &self.bumps
    }

    /// An upper bound on the mean noiseless reward per step of any policy over `steps`
    /// consecutive steps, foraging (`None` when stationary, where the oracle's rate is the
    /// bound, or if a step outlasts `drain`). Per reward bump i of full height hᵢ, with
    /// resource R and presence g ∈ [0, 1] in a step: the step pays at most hᵢ·R·g, and
    /// R falls by dt·g/drain less the regrowth dt/regrow (a clamp at 1 only takes more off;
    /// at 0, R·dt·g/drain ≤ R when dt ≤ drain). So the step pays at most
    /// hᵢ·(drain/dt)·(the fall of R + dt/regrow), and over the steps, whose falls add up
    /// to at most the 1 it may start with, at most hᵢ·(drain/dt)·(1 + steps·dt/regrow).
    /// The reward at a point is the highest bump's there (≤ the sum over bumps) plus
    /// punishments (≤ 0) and, on the corridor, `behind` (added if > 0); so no step pays
    /// more than the highest hᵢ either, which bounds it when regrowth is fast. The greedy
    /// [`Oracle`] is no bound when foraging: it drains a bump it sits on to 0, and with a
    /// single reward earns about 0.
    pub fn ceiling(&self, steps: usize) -> Option<f64> {
        let Regime::Foraging { drain, regrow } = self.regime else {
            return None;
        };
        let dt = self.dt();
        if steps == 0 || dt > drain {
            return None;
        }
        let n = steps as f64;
        let rewards = || {
            self.bumps
                .iter()
                .filter(|b| b.height > 0.0)
                .map(|b| b.height)
        };
        let heights: f64 = rewards().sum();
        let highest = rewards().fold(0.0, f64::max);
        let behind = match &self.layout {
            Layout::Corridor { koala, .. } => koala.behind.max(0.0),
            Layout::Arena(_) => 0.0,
        };
        let eaten = heights * (drain / dt) * (1.0 + n * dt / regrow) / n;
        Some(eaten.min(highest) + behind)
    }

    /// Each bump's resource, in [0, 1] (always 1 when stationary, and for punishments).
    pub fn resources(&self) -> &[f64] {
        &self.resource
    }

    /// The regime.
    pub fn regime(&self) -> Regime {
        self.regime
    }

    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The robot's true position (y = 0 on the corridor).
    pub fn position(&self) -> [f64; 2] {
        self.position
    }

    /// Steps taken.
    pub fn t(&self) -> u64 {
        self.t
    }

    /// The duration of a step.
    pub fn dt(&self) -> f64 {
        1.0
    }

    /// Action components: 1 on the corridor, 2 in the arena.
    pub fn action_dims(&self) -> usize {
        match self.layout {
            Layout::Corridor { .. } => 1,
            Layout::Arena(_) => 2,
        }
    }

    /// The largest speed.
    pub fn v_max(&self) -> f64 {
        match &self.layout {
            Layout::Corridor { v_max, .. } => *v_max,
            Layout::Arena(a) => a.speed,
        }
    }

    /// The current sensation (noisy).
    pub fn sensation(&self) -> &[f64] {
        &self.sensation
    }

    /// The noiseless sensation at `p`.
    pub fn sense_at(&self, p: [f64; 2], out: &mut Vec<f64>) {
        match &self.layout {
            Layout::Corridor { .. } => {
                out.clear();
                out.push(p[0]);
            }
            Layout::Arena(a) => a.sense(p, out),
        }
    }

    /// The noiseless reward at `p`, with the current resources.
    pub fn reward_at(&self, p: [f64; 2]) -> f64 {
        match &self.current {
            Layout::Corridor { koala, .. } => koala.reward_at(p[0]),
            Layout::Arena(a) => a.reward_at(p),
        }
    }

    fn sense(&mut self) {
        let mut s = core::mem::take(&mut self.sensation);
        self.sense_at(self.position, &mut s);
        let noise = match &self.layout {
            Layout::Corridor { koala, .. } => koala.sensor_noise,
            Layout::Arena(a) => a.sensor_noise,
        };
        for v in s.iter_mut() {
            *v += noise * standard_normal(&mut self.rng);
        }
        self.sensation = s;
    }

    /// Applies velocity `action` (its norm clipped to the largest speed; components beyond
    /// the task's are ignored) for one step, and returns the reward at the new position.
    pub fn step(&mut self, action: &[f64]) -> f64 {
        let dt = self.dt();
        let v_max = self.v_max();
        let mut v = [0.0; 2];
        for (j, a) in action.iter().take(self.action_dims()).enumerate() {
            v[j] = if a.is_finite() { *a } else { 0.0 };
        }
        let norm = libm::sqrt(v[0] * v[0] + v[1] * v[1]);
        if norm > v_max {
            v = [v[0] * v_max / norm, v[1] * v_max / norm];
        }
        match &self.layout {
            Layout::Corridor { koala, .. } => {
                let (lo, hi) = koala.range;
                self.position[0] = (self.position[0] + v[0] * dt).clamp(lo, hi);
            }
            Layout::Arena(a) => {
                for (x, vj) in self.position.iter_mut().zip(v) {
                    *x = (*x + vj * dt).clamp(0.0, a.size);
                }
            }
        }
        let reward_noise = match &self.layout {
            Layout::Corridor { koala, .. } => koala.reward_noise,
            Layout::Arena(a) => a.reward_noise,
        };
        let reward = self.reward_at(self.position) + reward_noise * standard_normal(&mut self.rng);
        if let Regime::Foraging { drain, regrow } = self.regime {
            for (i, b) in self.bumps.iter().enumerate() {
                if b.height <= 0.0 {
                    continue;
                }
                let presence = self.presence(i);
                let r = &mut self.resource[i];
                *r = (*r - dt * presence / drain + dt / regrow).clamp(0.0, 1.0);
            }
            self.rescale();
        }
        self.sense();
        self.t += 1;
        reward
    }

    /// Bump `i`'s own profile at the robot: 1 at its centre.
    fn presence(&self, i: usize) -> f64 {
        let b = &self.bumps[i];
        let (dx, dy) = (
            (self.position[0] - b.center[0]) / b.width,
            (self.position[1] - b.center[1]) / b.width,
        );
        exp(-0.5 * (dx * dx + dy * dy))
    }

    /// Writes the resources into the layout `reward_at` reads.
    fn rescale(&mut self) {
        match (&mut self.current, &self.layout) {
            (Layout::Corridor { koala, .. }, Layout::Corridor { koala: base, .. }) => {
                for (i, h) in koala.heights.iter_mut().enumerate() {
                    let full = base.heights.get(i).copied().unwrap_or(1.0);
                    *h = full * self.resource[i];
                }
            }
            (Layout::Arena(a), Layout::Arena(base)) => {
                for (i, b) in a.bumps.iter_mut().enumerate() {
                    b.height = base.bumps[i].height * self.resource[i];
                }
            }
            _ => unreachable!("current is a copy of the layout"),
        }
    }
}

/// The upper bound: a policy that knows the bumps and their resources. It goes, at full
/// speed, straight to the reward bump of highest value over travel time — its height times
/// the resource it will have regrown to on arrival, over (travel time + the time the
/// resource lasts, `drain`); in the stationary regime, the highest reward at a bump's
/// centre, the nearest of equals. With no goal it stays, unless within `avoid` widths of a
/// punishment, which pushes it out. Once on its way, it keeps its goal until it is within
/// a width of its centre (without
/// this commitment, the bump it just left scores high again as soon as it leaves, being
/// near, and it dithers between the two).
///
/// Where the straight way to its goal passes within `avoid` widths of a punishment, it
/// plans instead: the cheapest path over a grid of the arena (101 × 101 points, 8
/// neighbours; Dijkstra), each move costing its length times 1 + 100 × the depth of the
/// punishments there, and follows it. Rings, doors and walls of punishments defeated a
/// push away from them, and a push with a turn onto its tangent (docs/control.md, "Found
/// by a cold test").
#[derive(Clone, Debug, PartialEq)]
pub struct Oracle {
    /// Punishments repel within this many widths. Default 3.
    pub avoid: f64,
    /// The bump it is travelling to.
    committed: Option<usize>,
    /// The path planned to its goal, if its straight way was not clear.
    plan: Option<Plan>,
}

/// A plan to one goal over a grid of the arena: from every grid point, the next point on
/// its cheapest path to the goal.
#[derive(Clone, Debug, PartialEq)]
struct Plan {
    goal: usize,
    /// Grid spacing.
    step: f64,
    /// Points per side.
    side: usize,
    /// For each point, the next one towards the goal (itself at the goal).
    next: Vec<u32>,
}

/// Grid points per side of the oracle's plans.
const PLAN_POINTS: usize = 101;
/// What a move through a punishment of depth 1 costs, per unit of length, beyond its length.
const PLAN_PAIN: f64 = 100.0;

impl Plan {
    /// The cheapest paths to bump `goal` of `task`'s arena of side `size` (Dijkstra from the
    /// goal over the reversed moves, which cost the same both ways).
    fn new(task: &ControlTask, goal: usize, arena: &ArenaParams) -> Plan {
        let side = PLAN_POINTS;
        let step = arena.size / (side - 1) as f64;
        let mut plan = Plan {
            goal,
            step,
            side,
            next: (0..side * side).map(|k| k as u32).collect(),
        };
        // The depth of the deepest punishment at each grid point (what `reward_at` adds).
        let pain: Vec<f64> = (0..side * side)
            .map(|k| -arena.extremes_at(plan.at(k)).1)
            .collect();
        let target = plan.point(task.bumps()[goal].center);
        let mut cost = vec![f64::INFINITY; side * side];
        let mut heap = std::collections::BinaryHeap::new();
        cost[target] = 0.0;
        heap.push(Reverse(Cost(0.0, target)));
        while let Some(Reverse(Cost(d, u))) = heap.pop() {
            if d > cost[u] {
                continue;
            }
            let (ux, uy) = ((u % side) as i64, (u / side) as i64);
            for (dx, dy) in [
                (-1, -1),
                (0, -1),
                (1, -1),
                (-1, 0),
                (1, 0),
                (-1, 1),
                (0, 1),
                (1, 1),
            ] {
                let (vx, vy) = (ux + dx, uy + dy);
                if vx < 0 || vy < 0 || vx >= side as i64 || vy >= side as i64 {
                    continue;
                }
                let v = vy as usize * side + vx as usize;
                let length = step
                    * if dx != 0 && dy != 0 {
                        core::f64::consts::SQRT_2
                    } else {
                        1.0
                    };
                let dv = d + length * (1.0 + PLAN_PAIN * 0.5 * (pain[u] + pain[v]));
                if dv < cost[v] {
                    cost[v] = dv;
                    plan.next[v] = u as u32;
                    heap.push(Reverse(Cost(dv, v)));
                }
            }
        }
        plan
    }

    /// The grid point nearest `p`.
    fn point(&self, p: [f64; 2]) -> usize {
        let nearest = |x: f64| ((x / self.step).round().max(0.0) as usize).min(self.side - 1);
        nearest(p[1]) * self.side + nearest(p[0])
    }

    /// Where grid point `k` is.
    fn at(&self, k: usize) -> [f64; 2] {
        [
            (k % self.side) as f64 * self.step,
            (k / self.side) as f64 * self.step,
        ]
    }

    /// Where to head from `p`: a few grid points along its path (the goal's centre `c`
    /// once the path reaches the goal's point).
    fn aim(&self, p: [f64; 2], c: [f64; 2]) -> [f64; 2] {
        let mut k = self.point(p);
        for _ in 0..4 {
            let n = self.next[k] as usize;
            if n == k {
                return c;
            }
            k = n;
        }
        self.at(k)
    }
}

/// A path cost and its grid point, ordered by cost (for the planner's heap).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Cost(f64, usize);

impl Eq for Cost {}

impl PartialOrd for Cost {
    fn partial_cmp(&self, other: &Self) -> Option<core::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Cost {
    fn cmp(&self, other: &Self) -> core::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

impl Default for Oracle {
    fn default() -> Self {
        Oracle {
            avoid: 3.0,
            committed: None,
            plan: None,
        }
    }
}

impl Oracle {
    /// The bump it is going for: the one it is travelling to, or else the best now.
    pub fn goal(&self, task: &ControlTask) -> Option<usize> {
        if let Some(i) = self.committed {
            let (b, p) = (task.bumps()[i], task.position());
            let d = libm::sqrt((b.center[0] - p[0]).powi(2) + (b.center[1] - p[1]).powi(2));
            if d > b.width {
                return Some(i);
            }
        }
        self.best(task)
    }

    /// The reward bump of the highest score now, if any.
    fn best(&self, task: &ControlTask) -> Option<usize> {
        let p = task.position();
        let v = task.v_max();
        let mut best: Option<(f64, usize)> = None;
        for (i, b) in task.bumps().iter().enumerate() {
            if b.height <= 0.0 {
                continue;
            }
            let d = libm::sqrt((b.center[0] - p[0]).powi(2) + (b.center[1] - p[1]).powi(2));
            let travel = d / v;
            let score = match task.regime() {
                // The reward there, not the bump's height: a deeper punishment may cover it.
                // Ties go to the nearest, by a tie-break far below any difference of heights.
                Regime::Stationary => task.reward_at(b.center) - 1e-9 * travel,
                Regime::Foraging { drain, regrow } => {
                    let arrival = (task.resources()[i] + travel / regrow).min(1.0);
                    b.height * arrival / (travel + drain)
                }
            };
            if best.map_or(true, |(s, _)| score > s) {
                best = Some((score, i));
            }
        }
        best.map(|(_, i)| i)
    }

    /// Bytes of its state, its plan's grid included (the most it has held is what a run
    /// reports).
    pub fn bytes(&self) -> usize {
        core::mem::size_of::<Oracle>()
            + self
                .plan
                .as_ref()
                .map_or(0, |p| p.next.capacity() * core::mem::size_of::<u32>())
    }

    /// The velocity to apply now.
    pub fn action(&mut self, task: &ControlTask) -> Vec<f64> {
        let p = task.position();
        let v_max = task.v_max();
        let dims = task.action_dims();
        self.committed = self.goal(task);
        let Some(goal) = self.committed else {
            // Nothing worth going for: stay, unless on a punishment, which it leaves.
            let push = self.away_from_punishments(task, p, dims);
            let n = libm::sqrt(push[0] * push[0] + push[1] * push[1]);
            if n <= 1e-12 {
                return vec![0.0; dims];
            }
            return (0..dims).map(|j| v_max * push[j] / n).collect();
        };
        let c = task.bumps()[goal].center;
        if self.plan.as_ref().is_some_and(|plan| plan.goal != goal) {
            self.plan = None;
        }
        if let (Layout::Arena(a), 2) = (task.layout(), dims) {
            if self.plan.is_none() && !self.clear_way(task, p, c) {
                self.plan = Some(Plan::new(task, goal, a));
            }
        }
        if let Some(plan) = &self.plan {
            let aim = plan.aim(p, c);
            let (dx, dy) = (aim[0] - p[0], aim[1] - p[1]);
            let d = libm::sqrt(dx * dx + dy * dy);
            if d <= 1e-12 {
                return vec![0.0; dims];
            }
            // Full speed, but not past the goal's centre.
            let speed = if aim == c {
                v_max.min(d / task.dt())
            } else {
                v_max
            };
            return vec![speed * dx / d, speed * dy / d];
        }
        let (dx, dy) = (c[0] - p[0], if dims == 2 { c[1] - p[1] } else { 0.0 });
        let d = libm::sqrt(dx * dx + dy * dy);
        if d <= 1e-12 {
            return vec![0.0; dims];
        }
        // A way to a goal that a punishment's radius crosses is planned (above): this one is
        // clear of them.
        let dir = [dx / d, dy / d];
        let n = libm::sqrt(dir[0] * dir[0] + dir[1] * dir[1]).max(1e-12);
        // Full speed, but not past the centre.
        let speed = v_max.min(d / task.dt());
        (0..dims).map(|j| speed * dir[j] / n).collect()
    }

    /// Whether the straight segment from `p` to `goal` passes no punishment within `avoid`
    /// widths of its centre.
    fn clear_way(&self, task: &ControlTask, p: [f64; 2], goal: [f64; 2]) -> bool {
        let (gx, gy) = (goal[0] - p[0], goal[1] - p[1]);
        let g2 = gx * gx + gy * gy;
        task.bumps().iter().filter(|b| b.height < 0.0).all(|b| {
            let (cx, cy) = (b.center[0] - p[0], b.center[1] - p[1]);
            // The nearest point of the segment to the centre.
            let t = if g2 > 0.0 {
                ((cx * gx + cy * gy) / g2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (ex, ey) = (cx - t * gx, cy - t * gy);
            libm::sqrt(ex * ex + ey * ey) >= self.radius(b, goal)
        })
    }

    /// How far punishment `b` keeps the way to `goal`: `avoid` widths, but never as far as
    /// the goal (a reward beside a punishment is still reached, at its centre).
    fn radius(&self, b: &TaskBump, goal: [f64; 2]) -> f64 {
        let to_goal = libm::sqrt((goal[0] - b.center[0]).powi(2) + (goal[1] - b.center[1]).powi(2));
        (self.avoid * b.width).min(to_goal)
    }

    /// The push out of every punishment it is within `avoid` widths of, growing towards its
    /// centre (zero outside them).
    fn away_from_punishments(&self, task: &ControlTask, p: [f64; 2], dims: usize) -> [f64; 2] {
        let mut dir = [0.0, 0.0];
        for b in task.bumps().iter().filter(|b| b.height < 0.0) {
            let (ex, ey) = (
                p[0] - b.center[0],
                if dims == 2 { p[1] - b.center[1] } else { 0.0 },
            );
            let e = libm::sqrt(ex * ex + ey * ey);
            let radius = self.avoid * b.width;
            if e < radius {
                let push = (radius - e) / b.width;
                // At the very centre every way out is as good but one into a wall: towards
                // the middle of the task's space (+x from the middle itself).
                let (ux, uy) = if e > 0.0 {
                    (ex / e, ey / e)
                } else {
                    let middle = match task.layout() {
                        Layout::Arena(a) => [0.5 * a.size, 0.5 * a.size],
                        Layout::Corridor { koala, .. } => {
                            [0.5 * (koala.range.0 + koala.range.1), p[1]]
                        }
                    };
                    let (mx, my) = (middle[0] - p[0], middle[1] - p[1]);
                    let m = libm::sqrt(mx * mx + my * my);
                    if m > 0.0 {
                        (mx / m, my / m)
                    } else {
                        (1.0, 0.0)
                    }
                };
                dir[0] += push * ux;
                dir[1] += push * uy;
            }
        }
        dir
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arena::Bump;
    use rand::Rng;

    #[test]
    fn stationary_rewards_never_change_and_foraging_ones_are_consumed() {
        let mut still = ControlTask::new(Layout::corridor(), Regime::Stationary, 1).unwrap();
        let mut eat = ControlTask::new(Layout::corridor(), Regime::FORAGING, 1).unwrap();
        let mut oracle = Oracle::default();
        for _ in 0..300 {
            still.step(&oracle.action(&still));
            eat.step(&[0.0]);
        }
        assert_eq!(still.resources(), &[1.0, 1.0]);
        // Far from both boxes (at 250, 175 units = 8.75 widths away), nothing is eaten.
        assert!(eat.resources().iter().all(|r| *r > 0.999));
        let mut at_box = eat.clone();
        for _ in 0..400 {
            let a = 2.5 * (75.0 - at_box.position()[0]).signum();
            at_box.step(&[a]);
        }
        assert!(at_box.resources()[0] < 0.2, "{:?}", at_box.resources());
        assert!(at_box.resources()[1] > 0.999);
    }

    #[test]
    fn the_oracle_stays_at_the_highest_stationary_reward() {
        let koala = KoalaParams {
            heights: vec![0.5, 1.0],
            ..KoalaParams::default()
        };
        let layout = Layout::Corridor { koala, v_max: 2.5 };
        let mut task = ControlTask::new(layout, Regime::Stationary, 3).unwrap();
        let mut oracle = Oracle::default();
        let mut late = 0.0;
        for t in 0..1000 {
            let r = task.step(&oracle.action(&task));
            if t >= 500 {
                late += r;
            }
        }
        assert!((task.position()[0] - 425.0).abs() < 1e-9);
        assert!((late / 500.0 - 1.0).abs() < 0.01);
    }

    #[test]
    fn the_oracle_moves_between_rewards_when_foraging() {
        let mut task =
            ControlTask::new(Layout::Arena(ArenaParams::default()), Regime::FORAGING, 2).unwrap();
        let mut oracle = Oracle::default();
        let mut goals = Vec::new();
        for _ in 0..5000 {
            let g = oracle.goal(&task);
            if goals.last() != Some(&g) {
                goals.push(g);
            }
            task.step(&oracle.action(&task));
        }
        assert!(goals.len() >= 6, "{goals:?}");
    }

    /// The ceiling bounds every policy's mean reward, foraging: the oracle, a
    /// random walk, a robot that sits on a bump's centre, and one that stands where the
    /// bump's presence is drain/regrow (there the resource holds at 1: the most a bump
    /// pays for ever), on one reward and on the default arena. The last comes within 15 %
    /// of it on one reward (not vacuous: it gets 0.1 a step of the ceiling's 0.11, the 0.01
    /// being the stock it never eats), where the greedy oracle earns about 0.
    #[test]
    fn no_policy_earns_more_than_the_ceiling_when_foraging() {
        let one = ArenaParams {
            bumps: vec![Bump {
                center: [330.0, 250.0],
                height: 1.0,
                width: 20.0,
            }],
            ..ArenaParams::default()
        };
        let steps = 5000;
        // The distance where e^{−d²/2σ²} = drain/regrow = 0.1.
        let sustain = 20.0 * libm::sqrt(2.0 * libm::log(10.0));
        let mut rng = Pcg64::seed_from_u64(7);
        for layout in [one, ArenaParams::default()] {
            for policy in 0..4 {
                let mut task =
                    ControlTask::new(Layout::Arena(layout.clone()), Regime::FORAGING, 3).unwrap();
                let ceiling = task.ceiling(steps).unwrap();
                let c = task.bumps()[0].center;
                let mut oracle = Oracle::default();
                let mut total = 0.0;
                for _ in 0..steps {
                    let p = task.position();
                    let toward = |target: [f64; 2]| {
                        let (dx, dy) = (target[0] - p[0], target[1] - p[1]);
                        let d = libm::sqrt(dx * dx + dy * dy).max(1e-12);
                        let v = d.min(task.v_max());
                        vec![v * dx / d, v * dy / d]
                    };
                    let a = match policy {
                        0 => oracle.action(&task),
                        1 => {
                            let angle = rng.random::<f64>() * core::f64::consts::TAU;
                            vec![2.5 * libm::cos(angle), 2.5 * libm::sin(angle)]
                        }
                        2 => toward(c),
                        _ => toward([c[0] - sustain, c[1]]),
                    };
                    total += task.step(&a);
                }
                // What the steps paid, with the reward noise (0.01 a step): five of its
                // standard errors above the bound on the noiseless reward.
                let mean = total / steps as f64;
                let noise = 5.0 * 0.01 / (steps as f64).sqrt();
                assert!(
                    mean <= ceiling + noise,
                    "policy {policy}: {mean} > {ceiling}"
                );
                if policy == 3 && layout.bumps.len() == 1 {
                    assert!(mean > 0.85 * ceiling, "{mean} against {ceiling}");
                }
            }
        }
        let stationary = ControlTask::new(Layout::corridor(), Regime::Stationary, 1).unwrap();
        assert_eq!(stationary.ceiling(steps), None);
        // Regrowth too fast to eat: no step pays more than the highest bump.
        let fast = Regime::Foraging {
            drain: 50.0,
            regrow: 1e-300,
        };
        let task = ControlTask::new(Layout::Arena(ArenaParams::default()), fast, 1).unwrap();
        assert_eq!(task.ceiling(steps), Some(1.0));
        // A step longer than the drain: the bound's argument does not hold.
        let slow = Regime::Foraging {
            drain: 0.5,
            regrow: 500.0,
        };
        let task = ControlTask::new(Layout::Arena(ArenaParams::default()), slow, 1).unwrap();
        assert_eq!(task.ceiling(steps), None);
    }

    /// The oracle's run of `steps` from `start` in a stationary arena with a reward of
    /// height 1 and punishments of depth 1, all 20 wide: how near it came to a
    /// punishment's centre, where it ended, the reward there, and its bytes at the end.
    fn oracle_among(
        punishments: &[[f64; 2]],
        reward: [f64; 2],
        start: [f64; 2],
        steps: usize,
    ) -> (f64, [f64; 2], f64, usize) {
        let bump = |p: [f64; 2], height| Bump {
            center: p,
            height,
            width: 20.0,
        };
        let mut bumps = vec![bump(reward, 1.0)];
        bumps.extend(punishments.iter().map(|p| bump(*p, -1.0)));
        let arena = ArenaParams {
            bumps,
            start,
            ..ArenaParams::default()
        };
        let mut task = ControlTask::new(Layout::Arena(arena), Regime::Stationary, 1).unwrap();
        let mut oracle = Oracle::default();
        let mut closest = f64::INFINITY;
        for _ in 0..steps {
            task.step(&oracle.action(&task));
            let p = task.position();
            for q in punishments {
                closest = closest.min(libm::sqrt((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)));
            }
        }
        let at = task.position();
        (closest, at, task.reward_at(at), oracle.bytes())
    }

    #[test]
    fn the_oracle_goes_round_a_punishment_on_its_path() {
        // Off the line from the start (250, 250) to the reward; on it, where the push away
        // and the pull cancelled and the oracle stopped two widths before it; two either
        // side of it, where it stopped too; and one beside the reward.
        let layouts: [(&[[f64; 2]], [f64; 2]); 4] = [
            (&[[325.0, 252.0]], [400.0, 250.0]),
            (&[[330.0, 250.0]], [450.0, 250.0]),
            (&[[330.0, 230.0], [330.0, 270.0]], [450.0, 250.0]),
            // 2.5 widths from the reward: repelled as far as 3 widths, the oracle went round
            // it for ever and never reached the reward.
            (&[[400.0, 250.0]], [450.0, 250.0]),
        ];
        for (puns, reward) in layouts {
            let (closest, at, r, _) = oracle_among(puns, reward, [250.0, 250.0], 400);
            assert!(
                closest > 20.0,
                "{puns:?}: came within {closest} of a punishment"
            );
            assert!(r > 0.5, "{puns:?}: stopped at {at:?}");
        }
    }

    /// Where the push alone circled or stopped for ever (a cold test): a reward ringed by
    /// four punishments, a door in a wall of them, a start in a corner pocket of them.
    #[test]
    fn the_oracle_plans_through_rings_doors_and_pockets() {
        let door: Vec<[f64; 2]> = (0..=25)
            .map(|k| [325.0, 20.0 * k as f64])
            .filter(|p| !(220.0..=280.0).contains(&p[1]))
            .collect();
        // Punishments, the reward, the start.
        type Case = (Vec<[f64; 2]>, [f64; 2], [f64; 2]);
        let layouts: [Case; 3] = [
            (
                vec![
                    [430.0, 250.0],
                    [350.0, 330.0],
                    [270.0, 250.0],
                    [350.0, 170.0],
                ],
                [350.0, 250.0],
                [100.0, 250.0],
            ),
            (door, [400.0, 250.0], [250.0, 250.0]),
            (
                vec![[80.0, 0.0], [0.0, 80.0], [57.0, 57.0]],
                [250.0, 250.0],
                [0.0, 0.0],
            ),
        ];
        for (puns, reward, start) in layouts {
            let (closest, at, r, bytes) = oracle_among(&puns, reward, start, 1000);
            assert!(
                closest > 20.0,
                "{start:?}: came within {closest} of a punishment"
            );
            assert!(r > 0.9, "{start:?}: ended at {at:?}");
            assert!(bytes > core::mem::size_of::<Oracle>(), "it planned");
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_run() {
        let run = |seed| {
            let mut task = ControlTask::new(Layout::corridor(), Regime::FORAGING, seed).unwrap();
            (0..200)
                .map(|_| task.step(&[1.0]).to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(run(4), run(4));
        assert_ne!(run(4), run(5));
    }
}
