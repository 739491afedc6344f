//! The one place that reads a learner's parameters back out of [`anticipate::Params`]:
//! the tables, file names and figure titles show them.

use anticipate::{Forgetting, Params};

/// k, γ, l and the forgetting rule of a [`Params`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Values {
    /// k of the desired sensation.
    pub k: f64,
    /// γ of the rule.
    pub gamma: f64,
    /// l of the maxima.
    pub l: f64,
    /// The rule, with its γ.
    pub forgetting: Forgetting,
}

impl Values {
    pub(crate) fn of(p: &Params) -> Values {
        let forgetting = p.forgetting;
        Values {
            k: p.k,
            gamma: forgetting.gamma(),
            l: p.l,
            forgetting,
        }
    }
}

/// The rule's name, which names a learner in the outputs (`fig10-discount.png`).
pub(crate) fn rule_name(p: &Params) -> &'static str {
    Values::of(p).forgetting.name()
}
