//! The methods under comparison and the settings of their parameters (the sensitivity
//! grid).

use crate::values::Values;
use anticipate::{Forgetting, ManyParams, Params, ScaleFree};
use std::fmt;

/// A method under comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// The paper's learner, `discount` rule.
    Anticipate,
    /// Tabular TD(0) with γ = 0: the mean reward of each cell.
    TdReward,
    /// Tabular TD(0) value, γ = 0.9.
    TdValue,
    /// Tabular Q-learning over the robot's two actions, γ = 0.9.
    QLearning,
    /// Linear TD(0) with γ = 0 on tile coding: the reward map.
    Tiles,
    /// Doya's continuous TD on a normalized Gaussian network.
    Doya,
    /// Many rewards and punishments (`anticipate::ManyRewards`, capacity [`CAPACITY`]):
    /// successive desired and avoided detections, the paper's Fig. 12 (issue 10).
    Many,
    /// The paper's learner with scale-free parameters (issue 11): k and each dimension's l
    /// in units of the ranges of the reward and of the sensation, measured over the task's
    /// whole stream as `anticipate learn --scale-free` measures them over its input.
    ScaleFree,
}

/// Capacity of the [`Method::Many`] learner: issue 10's default.
pub const CAPACITY: usize = 16;

impl Method {
    /// Every method, in the order of the tables (and of the figures' colours).
    pub const ALL: [Method; 8] = [
        Method::Anticipate,
        Method::ScaleFree,
        Method::TdReward,
        Method::TdValue,
        Method::QLearning,
        Method::Tiles,
        Method::Doya,
        Method::Many,
    ];

    /// Its name in the tables.
    pub fn name(self) -> &'static str {
        match self {
            Method::Anticipate => "anticipate",
            Method::TdReward => "td0-reward",
            Method::TdValue => "td0-value",
            Method::QLearning => "q-learning",
            Method::Tiles => "tile-coding",
            Method::Doya => "doya",
            Method::Many => "many",
            Method::ScaleFree => "scale-free",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A method with one setting of its parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Setting {
    /// The paper's learner with these parameters.
    Anticipate(Params),
    /// Tabular TD(0) with γ = 0: the mean reward of each cell.
    TdReward {
        /// Bins per dimension.
        bins: usize,
        /// Step size.
        alpha: f64,
    },
    /// Tabular TD(0) value, γ = 0.9.
    TdValue {
        /// Bins per dimension.
        bins: usize,
        /// Step size.
        alpha: f64,
    },
    /// Tabular Q-learning over the robot's two actions, γ = 0.9.
    QLearning {
        /// Bins per dimension.
        bins: usize,
        /// Step size.
        alpha: f64,
    },
    /// Linear TD(0) with γ = 0 on tile coding: the reward map.
    Tiles {
        /// Tilings.
        tilings: usize,
        /// Tiles per dimension.
        tiles: usize,
    },
    /// Doya's continuous TD on a normalized Gaussian network.
    Doya {
        /// Centres per dimension.
        centers: usize,
        /// τ.
        tau: f64,
    },
    /// Many rewards and punishments with these parameters, capacity [`CAPACITY`].
    Many(ManyParams),
    /// The paper's learner, scale-free ([`Method::ScaleFree`]).
    ScaleFree(ScaleFree),
}

impl Setting {
    /// The paper's learner with this k and the `discount` rule's γ (l = 0.1).
    pub fn anticipate(k: f64, gamma: f64) -> Setting {
        Setting::Anticipate(
            Params::new()
                .k(k)
                .l(0.1)
                .forgetting(Forgetting::Discount { gamma }),
        )
    }

    /// The method.
    pub fn method(&self) -> Method {
        match self {
            Setting::Anticipate(_) => Method::Anticipate,
            Setting::TdReward { .. } => Method::TdReward,
            Setting::TdValue { .. } => Method::TdValue,
            Setting::QLearning { .. } => Method::QLearning,
            Setting::Tiles { .. } => Method::Tiles,
            Setting::Doya { .. } => Method::Doya,
            Setting::Many(_) => Method::Many,
            Setting::ScaleFree(_) => Method::ScaleFree,
        }
    }
}

/// The setting, as written in the tables (`k=400 γ=0.9`, `B=25 α=0.5`).
impl fmt::Display for Setting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Setting::Anticipate(p) => {
                let Values { k, gamma, .. } = Values::of(p);
                write!(f, "k={k} γ={gamma}")
            }
            Setting::TdReward { bins, alpha }
            | Setting::TdValue { bins, alpha }
            | Setting::QLearning { bins, alpha } => write!(f, "B={bins} α={alpha}"),
            Setting::Tiles { tilings, tiles } => write!(f, "{tilings}×{tiles} tiles"),
            Setting::Doya { centers, tau } => write!(f, "M={centers} τ={tau}"),
            Setting::Many(p) => write!(
                f,
                "N={CAPACITY} k={} p={} γs={}",
                p.k, p.prominence, p.smoothing
            ),
            Setting::ScaleFree(p) => write!(
                f,
                "k·Δr={} l·ΔS={} γ={}",
                p.k_range,
                p.l_range,
                p.forgetting.gamma()
            ),
        }
    }
}

/// The prominences of the [`Method::Many`] grid, around its default 0.1; the other
/// parameters stay at their defaults.
pub const MANY_PROMINENCES: [f64; 3] = [0.05, 0.1, 0.2];

/// Every setting of every method (the sensitivity grid); one per method if `quick` (the
/// defaults for [`Method::Many`]).
pub fn settings(quick: bool) -> Vec<Setting> {
    let mut out = Vec::new();
    let (ks, gammas): (&[f64], &[f64]) = if quick {
        (&[400.0], &[0.9])
    } else {
        (&[40.0, 400.0, 4000.0], &[0.9, 0.97])
    };
    for &k in ks {
        for &gamma in gammas {
            out.push(Setting::anticipate(k, gamma));
        }
    }
    let prominences = if quick {
        vec![ManyParams::new().prominence]
    } else {
        MANY_PROMINENCES.to_vec()
    };
    for p in prominences {
        out.push(Setting::Many(ManyParams::new().prominence(p)));
    }
    // Scale-free: k·Δr around the paper's 400, l·ΔS around its 50, γ = 0.9.
    let free: &[(f64, f64)] = if quick {
        &[(400.0, 50.0)]
    } else {
        &[
            (40.0, 50.0),
            (400.0, 50.0),
            (4000.0, 50.0),
            (400.0, 10.0),
            (400.0, 250.0),
        ]
    };
    for &(k, l) in free {
        out.push(Setting::ScaleFree(ScaleFree::new().k_range(k).l_range(l)));
    }
    let bins: &[usize] = if quick { &[25] } else { &[10, 25, 50, 100] };
    let alphas: &[f64] = if quick { &[0.5] } else { &[0.1, 0.5] };
    for &b in bins {
        for &a in alphas {
            out.push(Setting::TdReward { bins: b, alpha: a });
            out.push(Setting::TdValue { bins: b, alpha: a });
            out.push(Setting::QLearning { bins: b, alpha: a });
        }
    }
    let tilings: &[(usize, usize)] = if quick {
        &[(8, 10)]
    } else {
        &[(4, 10), (8, 10), (16, 10), (8, 5), (8, 20)]
    };
    for &(tilings, tiles) in tilings {
        out.push(Setting::Tiles { tilings, tiles });
    }
    let doya: &[(usize, f64)] = if quick {
        &[(20, 2.0)]
    } else {
        &[(10, 2.0), (20, 2.0), (40, 2.0), (20, 0.5), (20, 8.0)]
    };
    for &(centers, tau) in doya {
        out.push(Setting::Doya { centers, tau });
    }
    out
}
