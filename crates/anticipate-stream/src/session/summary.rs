//! The summary a run prints at its end, and the warnings on what it learned.

use super::state::{values, Learned, State, LEARNED_NAMES};
use crate::number;
use crate::seen::{Seen, Warning};
use anticipate::{Anticipator, Kind, ManyRewardsDyn};

/// The learned sensations by name and column, or `null` each when nothing is learned.
pub(super) fn learned_json(
    learned: Option<&Learned>,
    names: &[String],
) -> serde_json::Map<String, serde_json::Value> {
    let mut out = serde_json::Map::new();
    for (i, what) in LEARNED_NAMES.iter().enumerate() {
        let value = match learned {
            Some(l) => serde_json::Value::Object(
                names
                    .iter()
                    .cloned()
                    .zip(l.values[i].iter().map(|&v| serde_json::json!(v)))
                    .collect(),
            ),
            None => serde_json::Value::Null,
        };
        out.insert((*what).into(), value);
    }
    out
}

/// The summary printed at the end: parameters, columns, row counts, and the learned
/// sensations (each `null` when no row was learned).
pub fn summary(state: &State, rows_read: u64, rows_skipped: u64) -> serde_json::Value {
    let (k, rule, l) = values(&state.parameters);
    let mut out = serde_json::json!({
        "parameters": {
            "k": number::json(k),
            "gamma": rule.gamma(),
            "forgetting": rule.name(),
            "l": number::json(l),
        },
        "columns": state.columns,
        "rows_read": rows_read,
        "rows_skipped": rows_skipped,
        "rows_total": state.rows_total,
        "skipped_total": state.skipped_total,
        "learned": learned_json(state.learned().as_ref(), &state.columns.sensation),
    });
    if state.learner.is_per_column() {
        // One l per column (scale-free): `l` above is column 0's.
        let l: serde_json::Map<String, serde_json::Value> = state
            .columns
            .sensation
            .iter()
            .enumerate()
            .map(|(j, n)| {
                (
                    n.clone(),
                    number::json(state.learner.l_of(j).unwrap_or(f64::NAN)),
                )
            })
            .collect();
        out["parameters"]["l_columns"] = l.into();
    }
    if let serde_json::Value::Object(o) = &mut out {
        if let Some(s) = &state.scales {
            o.insert("scales".into(), s.json(&state.columns));
        }
        o.insert("effective_samples".into(), effective_samples_json(state));
        if let Some((seen, learner)) = seen_now(state) {
            o.insert("seen".into(), seen.json(&state.columns.sensation, &learner));
        }
        o.insert(
            "warnings".into(),
            serde_json::to_value(warnings(state)).unwrap_or_default(),
        );
        if let Some(m) = &state.many {
            o.insert("anticipated".into(), anticipated_json(m, state));
        }
    }
    out
}

/// What a state saw, with the learner it saw it with. A timed input's first row waits for
/// the second to get its duration; alone, it counts as seen (lasting 1), as
/// [`State::learned`] reports it.
fn seen_now(state: &State) -> Option<(Seen, Anticipator<f64, Vec<f64>>)> {
    let mut seen = state.seen.clone()?;
    let mut learner = state.learner.clone();
    if let (Some(p), 0) = (&state.pending, learner.samples()) {
        if learner.update(&p.sensation, p.reward).is_ok() {
            seen.push(&p.sensation, p.reward, 1.0, Some(p.time), &learner);
        }
    }
    Some((seen, learner))
}

/// The warnings on what a state saw and learned ([`Seen::warnings`]).
pub fn warnings(state: &State) -> Vec<Warning> {
    seen_now(state).map_or_else(Vec::new, |(seen, learner)| {
        seen.warnings(
            &state.columns.sensation,
            &state.columns.reward,
            &learner,
            state.columns.time.as_deref(),
            state.scales.as_ref().map(|s| (s.k_range, s.l_range)),
        )
    })
}

/// Kish's effective sample size behind each learned sensation: one number for the desired
/// and avoided sensations (they weigh whole rows), one per column for each extreme; `null`
/// before any row, or for a state saved before anticipate recorded it.
fn effective_samples_json(state: &State) -> serde_json::Value {
    let a = &state.learner;
    let names = &state.columns.sensation;
    let mut out = serde_json::Map::new();
    for o in anticipate::Output::ALL {
        let value = match o {
            anticipate::Output::Desired | anticipate::Output::Avoided => {
                serde_json::json!(a.effective_samples(o, 0))
            }
            _ => names
                .iter()
                .enumerate()
                .map(|(j, n)| (n.clone(), serde_json::json!(a.effective_samples(o, j))))
                .collect::<serde_json::Map<_, _>>()
                .into(),
        };
        out.insert(o.name().into(), value);
    }
    out.into()
}

/// The `anticipated` object of the summary: `rewards` (highest first) and `punishments`
/// (lowest first), each entry with its sensation by column, its reward level, weight,
/// visits, width and `last_seen` (the time stamp with a time column, else the 1-based index
/// among the rows learned).
fn anticipated_json(m: &ManyRewardsDyn<f64, Vec<f64>>, state: &State) -> serde_json::Value {
    let names = &state.columns.sensation;
    let entry = |a: &&anticipate::Anticipation<f64, Vec<f64>>| {
        let sensation: serde_json::Map<String, serde_json::Value> = names
            .iter()
            .cloned()
            .zip(a.sensation().iter().map(|&v| serde_json::json!(v)))
            .collect();
        let last_seen = match state.first_time {
            Some(t0) => serde_json::json!(t0 + a.last_seen()),
            None => serde_json::json!(a.last_seen().round() as u64 + 1),
        };
        serde_json::json!({
            "sensation": sensation,
            "reward": a.reward(),
            "weight": a.weight(),
            "visits": a.visits(),
            "width": a.width(),
            "last_seen": last_seen,
        })
    };
    let p = m.params();
    serde_json::json!({
        "capacity": m.capacity(),
        "parameters": {
            "k": p.k,
            "prominence": p.prominence,
            "smoothing": p.smoothing,
            "merge_widths": p.merge_widths,
            "forget_after": number::json(p.forget_after),
            "background": p.background,
        },
        "typical_reward": m.typical_reward(),
        "rewards": m.ranked(Kind::Reward).iter().map(entry).collect::<Vec<_>>(),
        "punishments": m.ranked(Kind::Punishment).iter().map(entry).collect::<Vec<_>>(),
    })
}
