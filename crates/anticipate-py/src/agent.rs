//! `anticipate.Agent`: the acting agent of `anticipate-agent`, whose sizes (sensations D,
//! action components A, anticipations N) are const generics: each supported size is one
//! monomorphization behind the [`Dyn`] trait object.

use crate::arrays::{self, shape_text};
use anticipate::{Kind, ManyParams};
use anticipate_agent::{Agent, AgentParams, Mode};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};
use serde_json::{json, Value};

fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// The name and version of the JSON this class writes: the agent's own serde snapshot
/// (`anticipate-agent`), with its sizes and column names around it.
const FORMAT: &str = "anticipate-agent";
const VERSION: u64 = 1;

/// One anticipation, as plain numbers.
struct Entry {
    kind: Kind,
    sensation: Vec<f64>,
    reward: f64,
    weight: f64,
    visits: u64,
    width: f64,
    last_seen: f64,
}

/// What the bindings need of an `Agent<D, A, N>`, whatever its sizes.
trait Dyn: Send + Sync + std::fmt::Debug {
    fn act(&mut self, s: &[f64], r: f64, dt: f64) -> Result<Vec<f64>, anticipate::Error>;
    fn entries(&self, kind: Kind) -> Vec<Entry>;
    fn typical_reward(&self) -> f64;
    fn samples(&self) -> u64;
    /// Row-major, D × A.
    fn jacobian(&self) -> Vec<f64>;
    fn mode(&self) -> Mode;
    fn clock(&self) -> f64;
    fn exhaustions(&self) -> u64;
    fn regrow_estimate(&self) -> f64;
    fn params(&self) -> AgentParams;
    fn to_value(&self) -> serde_json::Result<Value>;
    fn clone_box(&self) -> Box<dyn Dyn>;
}

impl<const D: usize, const A: usize, const N: usize> Dyn for Agent<D, A, N> {
    fn act(&mut self, s: &[f64], r: f64, dt: f64) -> Result<Vec<f64>, anticipate::Error> {
        let s: &[f64; D] = s
            .try_into()
            .map_err(|_| anticipate::Error::DimensionMismatch {
                expected: D,
                found: s.len(),
            })?;
        Agent::act(self, s, r, dt).map(|a| a.to_vec())
    }

    fn entries(&self, kind: Kind) -> Vec<Entry> {
        self.anticipations()
            .ranked(kind)
            .map(|a| Entry {
                kind,
                sensation: a.sensation().to_vec(),
                reward: a.reward(),
                weight: a.weight(),
                visits: a.visits(),
                width: a.width(),
                last_seen: a.last_seen(),
            })
            .collect()
    }

    fn typical_reward(&self) -> f64 {
        self.anticipations().typical_reward()
    }

    fn samples(&self) -> u64 {
        self.anticipations().samples()
    }

    fn jacobian(&self) -> Vec<f64> {
        Agent::jacobian(self).iter().flatten().copied().collect()
    }

    fn mode(&self) -> Mode {
        Agent::mode(self)
    }

    fn clock(&self) -> f64 {
        Agent::clock(self)
    }

    fn exhaustions(&self) -> u64 {
        Agent::exhaustions(self)
    }

    fn regrow_estimate(&self) -> f64 {
        Agent::regrow_estimate(self)
    }

    fn params(&self) -> AgentParams {
        Agent::params(self)
    }

    fn to_value(&self) -> serde_json::Result<Value> {
        serde_json::to_value(self)
    }

    fn clone_box(&self) -> Box<dyn Dyn> {
        Box::new(self.clone())
    }
}

macro_rules! sizes {
    ($(($d:literal, $a:literal, $n:literal)),* $(,)?) => {
        /// The sizes (sensations, action components, capacity) an Agent can have.
        pub const SIZES: &[(usize, usize, usize)] = &[$(($d, $a, $n)),*];

        fn build(
            p: AgentParams,
            (d, a, n): (usize, usize, usize),
            low: &[f64],
            high: &[f64],
        ) -> Result<Box<dyn Dyn>, anticipate::Error> {
            match (d, a, n) {
                $(($d, $a, $n) => Ok(Box::new(p.build::<$d, $a, $n>(
                    low.try_into().unwrap_or([0.0; $a]),
                    high.try_into().unwrap_or([0.0; $a]),
                )?)),)*
                _ => Err(anticipate::Error::InvalidParameter {
                    name: "capacity",
                    value: n as f64,
                    expected: "a size listed in anticipate.AGENT_SIZES",
                }),
            }
        }

        fn restore(
            (d, a, n): (usize, usize, usize),
            value: Value,
        ) -> Result<Box<dyn Dyn>, String> {
            match (d, a, n) {
                // With the path inside the agent to the field at fault (a cold test:
                // "invalid length 1" named no field).
                $(($d, $a, $n) => serde_path_to_error::deserialize::<_, Agent<$d, $a, $n>>(value)
                    .map(|x| Box::new(x) as Box<dyn Dyn>)
                    .map_err(|e| match e.path().to_string().as_str() {
                        "." => e.inner().to_string(),
                        path => format!("at {path}: {}", e.inner()),
                    }),)*
                _ => Err(format!("sizes ({d}, {a}, {n}) are not among anticipate.AGENT_SIZES")),
            }
        }
    };
}

// Sensations 1–8, action components 1–3, capacity 8 or 16: Gymnasium's classic-control
// environments have at most 6 observations and one action component.
sizes! {
    (1, 1, 8), (1, 1, 16), (1, 2, 8), (1, 2, 16), (1, 3, 8), (1, 3, 16),
    (2, 1, 8), (2, 1, 16), (2, 2, 8), (2, 2, 16), (2, 3, 8), (2, 3, 16),
    (3, 1, 8), (3, 1, 16), (3, 2, 8), (3, 2, 16), (3, 3, 8), (3, 3, 16),
    (4, 1, 8), (4, 1, 16), (4, 2, 8), (4, 2, 16), (4, 3, 8), (4, 3, 16),
    (5, 1, 8), (5, 1, 16), (5, 2, 8), (5, 2, 16), (5, 3, 8), (5, 3, 16),
    (6, 1, 8), (6, 1, 16), (6, 2, 8), (6, 2, 16), (6, 3, 8), (6, 3, 16),
    (7, 1, 8), (7, 1, 16), (7, 2, 8), (7, 2, 16), (7, 3, 8), (7, 3, 16),
    (8, 1, 8), (8, 1, 16), (8, 2, 8), (8, 2, 16), (8, 3, 8), (8, 3, 16),
}

fn bounds(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let x = arrays::read(obj, what)?;
    match x.shape.as_slice() {
        [_] => {}
        [] => {}
        s => {
            return Err(value_error(format!(
                "{what} has shape {}: expected one bound per action component, shape (A,)",
                shape_text(s)
            )))
        }
    }
    let s = x.slice()?;
    Ok((0..x.shape.first().copied().unwrap_or(1))
        .map(|i| s.get(i))
        .collect())
}

/// An agent that acts on what it anticipates (`anticipate-agent`, issue 12): each step,
/// `act(s, r, dt)` learns the sample (its many-rewards learner says where rewards and
/// punishments are, as sensations; an online model learns how its actions move its
/// sensations) and returns the action to take until the next step, within the bounds.
///
/// Agent(dim, low, high, *, capacity=8, seed=0, k=400.0, prominence=0.1, smoothing=0.7,
///       merge_widths=1.0, forget_after=inf, model_forgetting=0.98, warmup=20.0,
///       horizon=4.0, stay=50.0, regrow=300.0, settle=10.0, repel_widths=3.0, turn=100.0,
///       spiral=32.0, dither=0.1, names=None, background=0.1)
///
/// `low` and `high` bound each action component (shape (A,)); the sizes (dim, A,
/// capacity) must be among `anticipate.AGENT_SIZES`. Times (warmup, horizon, stay, …) are
/// in the units of `dt`. The parameters are those of the Rust `AgentParams` and
/// `ManyParams`, whose docs give their meaning and ranges; bad ones raise ValueError.
/// `prominence` is in reward units (0.1 suits rewards of order 1). The learner smooths
/// the reward (`smoothing` per unit of `dt`): a reward the agent crosses in a step or two
/// is smoothed into a low peak beside its place. Position in [−10, 10], velocity in
/// [−1, 1], dt = 1, a reward of 1 where |x − 3| < 0.5: with the defaults 3 of seeds 0–7
/// never collect it (0.02 a step over steps 4000–5000), with `smoothing=0.3` every seed
/// does (0.90–1.0).
#[pyclass(module = "anticipate", name = "Agent")]
#[derive(Debug)]
pub struct PyAgent {
    agent: Box<dyn Dyn>,
    sizes: (usize, usize, usize),
    low: Vec<f64>,
    high: Vec<f64>,
    names: Vec<String>,
}

impl PyAgent {
    fn to_value(&self) -> PyResult<Value> {
        let agent = self
            .agent
            .to_value()
            .map_err(|e| value_error(format!("agent cannot be written: {e}")))?;
        let (d, a, n) = self.sizes;
        Ok(json!({
            "format": FORMAT,
            "version": VERSION,
            "dim": d,
            "actions": a,
            "capacity": n,
            "low": self.low,
            "high": self.high,
            "names": self.names,
            "agent": agent,
        }))
    }

    fn parse(text: &str) -> PyResult<PyAgent> {
        let bad = |m: String| value_error(format!("agent state: {m}"));
        let v: Value = serde_json::from_str(text).map_err(|e| bad(format!("not JSON: {e}")))?;
        if v.get("format").and_then(Value::as_str) != Some(FORMAT) {
            return Err(bad(format!("no \"format\": \"{FORMAT}\"")));
        }
        if v.get("version").and_then(Value::as_u64) != Some(VERSION) {
            return Err(bad(format!("expected \"version\": {VERSION}")));
        }
        let size = |key: &str| {
            v.get(key)
                .and_then(Value::as_u64)
                .map(|x| x as usize)
                .ok_or_else(|| bad(format!("field {key:?}: expected a count")))
        };
        let sizes = (size("dim")?, size("actions")?, size("capacity")?);
        let floats = |key: &str| -> PyResult<Vec<f64>> {
            serde_json::from_value(v.get(key).cloned().unwrap_or(Value::Null))
                .map_err(|e| bad(format!("field {key:?}: {e}")))
        };
        let (low, high) = (floats("low")?, floats("high")?);
        let names: Vec<String> =
            serde_json::from_value(v.get("names").cloned().unwrap_or(Value::Null))
                .map_err(|e| bad(format!("field \"names\": {e}")))?;
        if low.len() != sizes.1 || high.len() != sizes.1 || names.len() != sizes.0 {
            return Err(bad(
                "fields \"low\", \"high\" or \"names\" disagree with the sizes".into(),
            ));
        }
        let names = crate::learner::sensation_names(sizes.0, Some(names))
            .map_err(|e| bad(format!("field \"names\": {e}")))?;
        let inner = v.get("agent").cloned().unwrap_or(Value::Null);
        // The bounds `bounds` reports are the ones the agent acts within (an edited state
        // had them disagree: actions of 4.7 within "bounds" of ±1).
        for key in ["low", "high"] {
            let theirs: Option<Vec<f64>> = inner
                .get(key)
                .cloned()
                .and_then(|x| serde_json::from_value(x).ok());
            let ours = if key == "low" { &low } else { &high };
            if theirs.as_ref().is_some_and(|t| t != ours) {
                return Err(bad(format!(
                    "field {key:?} disagrees with the agent's own (\"agent\".{key:?})"
                )));
            }
        }
        let agent = restore(sizes, inner).map_err(|m| bad(format!("field \"agent\": {m}")))?;
        Ok(PyAgent {
            agent,
            sizes,
            low,
            high,
            names,
        })
    }
}

#[pymethods]
impl PyAgent {
    #[new]
    #[pyo3(signature = (dim, low, high, *, capacity=8, seed=0, k=400.0, prominence=0.1, smoothing=0.7, merge_widths=1.0, forget_after=f64::INFINITY, model_forgetting=0.98, warmup=20.0, horizon=4.0, stay=50.0, regrow=300.0, settle=10.0, repel_widths=3.0, turn=100.0, spiral=32.0, dither=0.1, names=None, background=0.1),
           text_signature = "(dim, low, high, *, capacity=8, seed=0, k=400.0, prominence=0.1, smoothing=0.7, merge_widths=1.0, forget_after=1e309, model_forgetting=0.98, warmup=20.0, horizon=4.0, stay=50.0, regrow=300.0, settle=10.0, repel_widths=3.0, turn=100.0, spiral=32.0, dither=0.1, names=None, background=0.1)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        dim: usize,
        low: &Bound<'_, PyAny>,
        high: &Bound<'_, PyAny>,
        capacity: usize,
        seed: u64,
        k: f64,
        prominence: f64,
        smoothing: f64,
        merge_widths: f64,
        forget_after: f64,
        model_forgetting: f64,
        warmup: f64,
        horizon: f64,
        stay: f64,
        regrow: f64,
        settle: f64,
        repel_widths: f64,
        turn: f64,
        spiral: f64,
        dither: f64,
        names: Option<Vec<String>>,
        background: f64,
    ) -> PyResult<Self> {
        let (low, high) = (bounds("low", low)?, bounds("high", high)?);
        if low.len() != high.len() {
            return Err(value_error(format!(
                "low has {} bounds, high {}: expected one of each per action component",
                low.len(),
                high.len()
            )));
        }
        let sizes = (dim, low.len(), capacity);
        if !SIZES.contains(&sizes) {
            return Err(value_error(format!(
                "dim = {dim}, {} action components, capacity = {capacity}: supported are dim 1–8, 1–3 action components, capacity 8 or 16 (anticipate.AGENT_SIZES)",
                low.len()
            )));
        }
        let names = crate::learner::sensation_names(dim, names)?;
        let mut p = AgentParams::new();
        p.many = ManyParams::new()
            .k(k)
            .prominence(prominence)
            .smoothing(smoothing)
            .merge_widths(merge_widths)
            .forget_after(forget_after)
            .background(background);
        p.model_forgetting = model_forgetting;
        p.warmup = warmup;
        p.horizon = horizon;
        p.stay = stay;
        p.regrow = regrow;
        p.settle = settle;
        p.repel_widths = repel_widths;
        p.turn = turn;
        p.spiral = spiral;
        p.dither = dither;
        p.seed = seed;
        let agent = build(p, sizes, &low, &high).map_err(|e| value_error(e.to_string()))?;
        Ok(PyAgent {
            agent,
            sizes,
            low,
            high,
            names,
        })
    }

    /// act(s, r, dt=1.0) -> numpy.ndarray
    ///
    /// Learns from one step (sensation `s` of shape (dim,), reward `r`, duration `dt` > 0
    /// since the previous call) and returns the action to take until the next step, shape
    /// (A,), within [low, high]. Raises ValueError, and changes nothing, on bad input.
    #[pyo3(signature = (s, r, dt=1.0))]
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        s: &Bound<'py, PyAny>,
        r: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dim = self.sizes.0;
        let x = arrays::read(s, "s")?;
        match x.shape.as_slice() {
            [d] if *d == dim => {}
            [] if dim == 1 => {}
            other => {
                return Err(value_error(format!(
                    "s has shape {}: expected ({dim},), one value per sensation component",
                    shape_text(other)
                )))
            }
        }
        let r = arrays::number(r, "r")?;
        let mut buf = vec![0.0; dim];
        let slice = x.slice()?;
        let row = slice.row(0, dim, &mut buf);
        let action = self
            .agent
            .act(row, r, dt)
            .map_err(|e| value_error(e.to_string()))?;
        Ok(PyArray1::from_vec(py, action))
    }

    /// anticipated() -> list[dict]
    ///
    /// What it anticipates now: rewards, highest first, then punishments, lowest first,
    /// each a dict shaped as the entries of `anticipate learn --many`'s summary: kind,
    /// sensation (by name), reward, weight, visits, width and last_seen, here the time on
    /// the agent's clock (the sum of the dt) of its last detection.
    fn anticipated<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for kind in [Kind::Reward, Kind::Punishment] {
            for e in self.agent.entries(kind) {
                let d = PyDict::new(py);
                d.set_item("kind", e.kind.name())?;
                let s = PyDict::new(py);
                for (name, v) in self.names.iter().zip(&e.sensation) {
                    s.set_item(name, *v)?;
                }
                d.set_item("sensation", s)?;
                d.set_item("reward", e.reward)?;
                d.set_item("weight", e.weight)?;
                d.set_item("visits", e.visits)?;
                d.set_item("width", e.width)?;
                d.set_item("last_seen", e.last_seen)?;
                out.append(d)?;
            }
        }
        Ok(out)
    }

    /// What it is doing: "explore", or "approach" (going for an anticipated reward).
    #[getter]
    fn mode(&self) -> &'static str {
        match self.agent.mode() {
            Mode::Explore => "explore",
            Mode::Approach { .. } => "approach",
        }
    }

    /// While approaching, the rank of its goal among `anticipated()`'s rewards; else None.
    #[getter]
    fn goal(&self) -> Option<usize> {
        match self.agent.mode() {
            Mode::Approach { rank } => Some(rank),
            Mode::Explore => None,
        }
    }

    /// The model's Jacobian, shape (dim, A): how fast each sensation changes per unit of
    /// each action component.
    #[getter]
    fn jacobian<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let (d, a, _) = self.sizes;
        PyArray1::from_vec(py, self.agent.jacobian()).reshape([d, a])
    }

    /// Time since it was built (the sum of the dt).
    #[getter]
    fn clock(&self) -> f64 {
        self.agent.clock()
    }

    /// Steps learned.
    #[getter]
    fn samples(&self) -> u64 {
        self.agent.samples()
    }

    /// How many times it judged its goal exhausted and left it.
    #[getter]
    fn exhaustions(&self) -> u64 {
        self.agent.exhaustions()
    }

    /// Its estimate of the time an exhausted reward takes to regrow.
    #[getter]
    fn regrow_estimate(&self) -> f64 {
        self.agent.regrow_estimate()
    }

    /// The typical reward of its many-rewards learner (the running median).
    #[getter]
    fn typical_reward(&self) -> f64 {
        self.agent.typical_reward()
    }

    /// Number of sensation components.
    #[getter]
    fn dim(&self) -> usize {
        self.sizes.0
    }

    /// The action bounds, (low, high), each of shape (A,).
    #[getter]
    fn bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        (
            PyArray1::from_slice(py, &self.low),
            PyArray1::from_slice(py, &self.high),
        )
    }

    /// Its capacity of anticipations.
    #[getter]
    fn capacity(&self) -> usize {
        self.sizes.2
    }

    /// The seed of its exploring directions and dither.
    #[getter]
    fn seed(&self) -> u64 {
        self.agent.params().seed
    }

    /// to_json() -> str: its whole state (the Rust agent's serde snapshot, with its sizes,
    /// bounds and names), which `Agent.from_json` resumes bit for bit.
    fn to_json(&self) -> PyResult<String> {
        Ok(self.to_value()?.to_string())
    }

    /// from_json(text) -> Agent
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Self::parse(text)
    }

    /// A copy, acting on independently.
    fn copy(&self) -> Self {
        PyAgent {
            agent: self.agent.clone_box(),
            sizes: self.sizes,
            low: self.low.clone(),
            high: self.high.clone(),
            names: self.names.clone(),
        }
    }

    fn __copy__(&self) -> Self {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy()
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyType>, Bound<'py, PyTuple>, String)> {
        let me = slf.borrow();
        let py = slf.py();
        let args = PyTuple::new(
            py,
            [
                me.sizes.0.into_pyobject(py)?.into_any(),
                PyList::new(py, &me.low)?.into_any(),
                PyList::new(py, &me.high)?.into_any(),
            ],
        )?;
        Ok((slf.get_type(), args, me.to_value()?.to_string()))
    }

    fn __setstate__(&mut self, text: &str) -> PyResult<()> {
        *self = Self::parse(text)?;
        Ok(())
    }

    fn __repr__(&self) -> String {
        let (d, a, n) = self.sizes;
        format!(
            "Agent(dim={d}, actions={a}, capacity={n}, seed={}, samples={}, mode='{}', anticipated={})",
            self.agent.params().seed,
            self.agent.samples(),
            self.mode(),
            self.agent.entries(Kind::Reward).len() + self.agent.entries(Kind::Punishment).len()
        )
    }
}
