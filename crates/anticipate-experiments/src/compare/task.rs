//! The tasks: the robot's sweep with its boxes, with or without extra dimensions of noise.

use anticipate_sim::KoalaParams;
use std::fmt;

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
}

impl Task {
    /// Sensation dimensions: 1 informative, the rest noise.
    pub fn dims(&self) -> usize {
        match *self {
            Task::Robot { noise } => 1 + noise,
            Task::Corridor => 1,
        }
    }

    /// The simulated robot.
    pub fn sim(&self) -> KoalaParams {
        let robot = KoalaParams::default();
        match self {
            Task::Robot { .. } => robot,
            Task::Corridor => KoalaParams {
                boxes: vec![60.0, 190.0, 320.0, 450.0],
                heights: vec![1.0, 0.5, 0.8, 0.35],
                ..robot
            },
        }
    }
}

/// Its name in the tables and file names: `robot`, `robot+N`, `corridor-4`.
impl fmt::Display for Task {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Task::Robot { noise: 0 } => write!(f, "robot"),
            Task::Robot { noise } => write!(f, "robot+{noise}"),
            Task::Corridor => write!(f, "corridor-4"),
        }
    }
}

/// The comparison's tasks, in the order of its tables: the robot, the corridor, then the
/// robot with 1 to `max_dims − 1` noise dimensions.
pub fn tasks(max_dims: usize) -> Vec<Task> {
    let mut out = vec![Task::Robot { noise: 0 }, Task::Corridor];
    out.extend((2..=max_dims).map(|dims| Task::Robot { noise: dims - 1 }));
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
        assert_eq!(names, ["robot", "corridor-4", "robot+1", "robot+2"]);
        let dims: Vec<usize> = t.iter().map(Task::dims).collect();
        assert_eq!(dims, [1, 1, 2, 3]);
        assert_eq!(Task::Corridor.sim().boxes.len(), 4);
        assert_eq!(tasks(1).len(), 2);
    }
}
