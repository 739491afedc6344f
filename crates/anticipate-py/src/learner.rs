//! `anticipate.Anticipator` and `anticipate.ManyRewards`: a state of `anticipate learn`
//! (`--state`, with `--many` for the second), learned from numpy arrays.

use crate::arrays::{self, shape_text, Durations, Slice};
use crate::pyjson;
use anticipate::{Forgetting, ManyParams, ManyRewardsDyn, Output, Params};
use anticipate_stream::input::Columns;
use anticipate_stream::session::{self, State};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};

/// The largest dim a learner is built with (2^16: 9 MB of state).
const MAX_DIM: usize = 1 << 16;

fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// The forgetting rule from Python's keywords: `memory` (rows, or units of `dt`) sets the
/// discount rule's γ = e^(−1/memory) instead of `gamma`.
fn rule(gamma: f64, forgetting: &str, memory: Option<f64>) -> PyResult<Forgetting> {
    let rule = Forgetting::from_name(forgetting, gamma).ok_or_else(|| {
        value_error(format!(
            "forgetting = {forgetting:?}: expected \"discount\" or \"power\""
        ))
    })?;
    match memory {
        None => Ok(rule),
        Some(_) if gamma != 0.9 => Err(value_error(
            "gamma and memory both given: memory sets gamma = exp(-1/memory); give one of them",
        )),
        Some(_) if forgetting == "power" => Err(value_error(
            "memory sets the discount rule's gamma; under forgetting=\"power\" gamma is the exponent of the learning rate: give gamma",
        )),
        Some(n) => match Forgetting::discount_time_constant(n) {
            Ok(f) if f.gamma() > 0.0 => Ok(f),
            _ => Err(value_error(format!(
                "memory = {n}: expected a number of samples > 0 long enough that gamma = exp(-1/memory) > 0"
            ))),
        },
    }
}

/// The core's parameters from Python's keywords; the core checks them.
fn params(k: f64, gamma: f64, l: f64, forgetting: &str) -> PyResult<Params> {
    let rule = rule(gamma, forgetting, None)?;
    Params::new()
        .k(k)
        .l(l)
        .forgetting(rule)
        .validate()
        .map_err(|e| value_error(e.to_string()))
}

/// The state file's columns: the sensations' names (`s0`, `s1`, … by default) and the
/// reward's; no time column (the Python learners take durations, not time stamps).
fn columns(dim: usize, names: Option<Vec<String>>, reward_name: String) -> PyResult<Columns> {
    if dim == 0 {
        return Err(value_error(
            "dim = 0: expected at least one sensation component",
        ));
    }
    // A learner of D components holds 18·D numbers: a dim past this is a mistake, and its
    // allocation would abort the interpreter rather than raise.
    if dim > MAX_DIM {
        return Err(value_error(format!(
            "dim = {dim}: expected at most {MAX_DIM} sensation components"
        )));
    }
    let c = Columns {
        sensation: sensation_names(dim, names)?,
        reward: reward_name,
        time: None,
    };
    c.check().map_err(|e| value_error(e.to_string()))?;
    Ok(c)
}

/// The sensations' names, one per component (`s0`, `s1`, … by default): each without a
/// comma, and no two alike (an Agent named `p, p` had shown one of them; a cold test).
pub(crate) fn sensation_names(dim: usize, names: Option<Vec<String>>) -> PyResult<Vec<String>> {
    let sensation = match names {
        Some(n) if n.len() != dim => {
            return Err(value_error(format!(
                "names has {} names, dim is {dim}: expected one name per sensation component",
                n.len()
            )))
        }
        Some(n) => n,
        None => (0..dim).map(|j| format!("s{j}")).collect(),
    };
    // `anticipate learn --sensation a,b` splits at commas, so a state with such a name
    // could not be resumed there, nor its columns named.
    if let Some((j, name)) = sensation.iter().enumerate().find(|(_, n)| n.contains(',')) {
        return Err(value_error(format!(
            "names[{j}] = {name:?}: expected a name without a comma (`anticipate learn \
             --sensation` splits names at commas, so it could not resume this state)"
        )));
    }
    // The sensation columns' own rules (empty names, names given twice), as a log's.
    Columns {
        sensation: sensation.clone(),
        reward: "\u{0}reward".into(),
        time: None,
    }
    .check()
    .map_err(|e| value_error(format!("names: {e}")))?;
    Ok(sensation)
}

/// States learned from a time column (`anticipate learn --time`) hold the last time stamp,
/// from which the CLI computes the next row's duration; the Python learners take
/// durations, which would leave it behind. Such a state is read, not continued.
fn refuse_timed(state: &State) -> PyResult<()> {
    match &state.columns.time {
        Some(t) => Err(value_error(format!(
            "this state was learned from the time column {t:?} (anticipate learn --time): \
             update and learn take durations and would leave its last time stamp behind; \
             continue it with anticipate learn --time"
        ))),
        None => Ok(()),
    }
}

/// One sample into the state, as `anticipate learn` learns a row: the paper's learner,
/// then the many-rewards learner (which checks the same and so cannot refuse what the
/// first took), then the row count.
#[inline]
fn step(state: &mut State, s: &[f64], r: f64, dt: Option<f64>) -> Result<(), anticipate::Error> {
    // A row without a duration lasts 1, as `anticipate learn` without `--time` learns it.
    state.learn_sample(s, r, dt.unwrap_or(1.0), None)?;
    state.rows_total += 1;
    Ok(())
}

/// A state of `anticipate learn` continued here no longer holds just the rows of the input
/// it records: resumed by `learn`, it would skip that many rows of the file and splice
/// these samples in between, without a word (a cold test). Without the record, `learn`
/// says so and learns the file from its first row. Once per call, off the per-row loop.
fn forget_input(state: &mut State) {
    state.input = None;
    state.trace = None;
}

/// Durations as plain data, so that the loop runs without the GIL.
#[derive(Clone, Copy)]
enum Dt<'a> {
    Unit,
    Each(f64),
    Per(Slice<'a>),
}

impl Dt<'_> {
    #[inline]
    fn get(&self, i: usize) -> Option<f64> {
        match self {
            Dt::Unit => None,
            Dt::Each(dt) => Some(*dt),
            Dt::Per(s) => Some(s.get(i)),
        }
    }
}

/// The learned sensations after each row, as `anticipate learn --trace` writes them.
struct Trace {
    outputs: [Vec<f64>; 6],
    anticipated: Option<Vec<i64>>,
}

impl Trace {
    fn new(t: usize, dim: usize, many: bool) -> PyResult<Trace> {
        let n = t
            .checked_mul(dim)
            .ok_or_else(|| value_error("trace too large"))?;
        let vec = |n: usize| -> PyResult<Vec<f64>> {
            let mut v = Vec::new();
            v.try_reserve_exact(n).map_err(|_| {
                pyo3::exceptions::PyMemoryError::new_err(format!(
                    "trace of {t} rows of {dim} components: not enough memory"
                ))
            })?;
            Ok(v)
        };
        Ok(Trace {
            outputs: [vec(n)?, vec(n)?, vec(n)?, vec(n)?, vec(n)?, vec(n)?],
            anticipated: many.then(|| Vec::with_capacity(t)),
        })
    }

    #[inline]
    fn record(&mut self, state: &State) {
        for (out, what) in self.outputs.iter_mut().zip(Output::ALL) {
            out.extend_from_slice(state.learner.get(what));
        }
        if let (Some(a), Some(m)) = (self.anticipated.as_mut(), state.many.as_ref()) {
            a.push(m.len() as i64);
        }
    }
}

/// Why [`run`] stopped before the end.
enum Stopped {
    /// The learner refused this row.
    Row(usize, anticipate::Error),
    /// A signal's handler raised (Ctrl-C: KeyboardInterrupt).
    Signal(PyErr),
}

/// Rows between two looks at Python's signals: ~1 ms of learning, so that Ctrl-C stops a
/// long `learn` at once (it had waited for the end, then raised with every row learned; a
/// cold test), at a cost the loop does not feel.
const ROWS_BETWEEN_SIGNALS: usize = 1 << 14;

fn run(
    state: &mut State,
    s: Slice<'_>,
    r: Slice<'_>,
    dt: Dt<'_>,
    t: usize,
    dim: usize,
    mut trace: Option<&mut Trace>,
) -> Result<(), Stopped> {
    let mut buf = vec![0.0; dim];
    if t > 0 {
        forget_input(state);
    }
    for i in 0..t {
        if i > 0 && i % ROWS_BETWEEN_SIGNALS == 0 {
            Python::attach(|py| py.check_signals()).map_err(Stopped::Signal)?;
        }
        let row = s.row(i, dim, &mut buf);
        step(state, row, r.get(i), dt.get(i)).map_err(|e| Stopped::Row(i, e))?;
        if let Some(tr) = trace.as_deref_mut() {
            tr.record(state);
        }
    }
    Ok(())
}

/// `learn` for both classes: checks the shapes, learns every row without the GIL, and on
/// an error, or an exception from a signal's handler (Ctrl-C), restores the state as it
/// was; an error names the row.
fn learn<'py>(
    py: Python<'py>,
    state: &mut State,
    s: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
    dt: Option<&Bound<'py, PyAny>>,
    trace: bool,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    refuse_timed(state)?;
    let dim = state.learner.dim();
    let sensations = arrays::read(s, "S")?;
    let t = match sensations.shape.as_slice() {
        [t, d] if *d == dim => *t,
        [t] if dim == 1 => *t,
        other => {
            return Err(value_error(format!(
            "S has shape {}: expected (T, {dim}), one row of {dim} sensation components per sample",
            shape_text(other)
        )))
        }
    };
    let rewards = arrays::read(r, "r")?;
    if rewards.shape != [t] {
        return Err(value_error(format!(
            "r has shape {}: expected ({t},), one reward per row of S",
            shape_text(&rewards.shape)
        )));
    }
    let durations = arrays::durations(dt, t)?;
    let dt = match &durations {
        Durations::Unit => Dt::Unit,
        Durations::Each(v) => Dt::Each(*v),
        Durations::Array(x) => Dt::Per(x.slice()?),
    };
    let (ss, rs) = (sensations.slice()?, rewards.slice()?);
    let mut buffer = if trace {
        Some(Trace::new(t, dim, state.many.is_some())?)
    } else {
        None
    };
    let backup = state.clone();
    let result = py.detach(|| run(state, ss, rs, dt, t, dim, buffer.as_mut()));
    match result {
        Ok(()) => {}
        Err(Stopped::Row(i, e)) => {
            *state = backup;
            return Err(value_error(format!("row {i}: {e}")));
        }
        Err(Stopped::Signal(e)) => {
            *state = backup;
            return Err(e);
        }
    }
    let Some(buffer) = buffer else {
        return Ok(None);
    };
    let out = PyDict::new(py);
    for (values, name) in buffer.outputs.into_iter().zip(anticipate::OUTPUTS) {
        let a = PyArray1::from_vec(py, values).reshape([t, dim])?;
        out.set_item(name, a)?;
    }
    if let Some(a) = buffer.anticipated {
        out.set_item("anticipated", PyArray1::from_vec(py, a))?;
    }
    Ok(Some(out))
}

/// `update` for both classes.
fn update(
    state: &mut State,
    s: &Bound<'_, PyAny>,
    r: &Bound<'_, PyAny>,
    dt: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    refuse_timed(state)?;
    let dim = state.learner.dim();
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
    let dt = match dt.filter(|d| !d.is_none()) {
        Some(d) => Some(arrays::number(d, "dt")?),
        None => None,
    };
    let mut buf = vec![0.0; dim];
    let slice = x.slice()?;
    let row = slice.row(0, dim, &mut buf);
    let before = (state.input.take(), state.trace.take());
    step(state, row, r, dt).map_err(|e| {
        // Refused: the state as it was, its record of the input included.
        (state.input, state.trace) = before;
        value_error(e.to_string())
    })
}

/// One learned sensation as a read-only array; NaN before any sample (the CLI's `null`).
fn output<'py>(
    py: Python<'py>,
    state: &State,
    what: Output,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let values = match state.learned() {
        Some(l) => l.values[what as usize].clone(),
        None => vec![f64::NAN; state.learner.dim()],
    };
    let a = PyArray1::from_vec(py, values);
    let kwargs = PyDict::new(py);
    kwargs.set_item("write", false)?;
    a.call_method("setflags", (), Some(&kwargs))?;
    Ok(a)
}

fn parse(text: &str) -> PyResult<State> {
    State::from_json_str(text).map_err(|m| value_error(format!("state: {m}")))
}

fn to_json(state: &State) -> PyResult<String> {
    state
        .to_json_string()
        .map_err(|e| value_error(format!("state cannot be written: {e}")))
}

fn describe_params(state: &State) -> String {
    let p = state.parameters;
    format!(
        "k={:?}, gamma={:?}, l={:?}, forgetting='{}'",
        p.k,
        p.forgetting.gamma(),
        p.l,
        p.forgetting.name()
    )
}

/// The paper's learning system (eqs. (4)–(7)): from each sample (a sensation vector `s`,
/// a reward `r`, optionally its duration `dt`) it learns the desired sensation (weighted
/// by e^{k·r}) and the avoided one (e^{−k·r}), partly forgetting the past, and the extremes
/// each reaches (eq. (7), weighted by e^{±l·S̄}).
///
/// Anticipator(dim, k=400.0, gamma=0.9, l=0.1, forgetting="discount", *, memory=None,
///             names=None, reward_name="reward")
///
/// The defaults are the paper's section 3. `forgetting` is "discount" (constant memory of
/// 1/(1−γ) samples, the behaviour of the paper's Fig. 10) or "power" (eq. (6) as printed).
/// `memory` (samples, or units of `dt`) sets the discount rule's γ = e^{−1/memory} in
/// place of `gamma`, as `anticipate learn --memory` does.
/// `names` (default s0, s1, …) and `reward_name` name the columns in the state file
/// (`to_json`), as `anticipate learn --sensation … --reward …` does.
///
/// The state is that of `anticipate learn --state`: `to_json()` writes a state file the
/// command line resumes, `Anticipator.from_json()` reads one it wrote. Pickling and
/// `copy()` keep every bit. Bad input raises ValueError with the Rust message and changes
/// nothing; so does Ctrl-C during `learn` (KeyboardInterrupt).
///
/// One thread at a time: while `learn` runs without the GIL, another thread's call on the
/// same learner raises RuntimeError ("Already borrowed"), and the arrays it reads in place
/// must not change until it returns.
#[pyclass(module = "anticipate", name = "Anticipator", subclass)]
#[derive(Debug)]
pub struct PyAnticipator {
    pub(crate) state: State,
}

#[pymethods]
impl PyAnticipator {
    #[new]
    #[pyo3(signature = (dim, k=400.0, gamma=0.9, l=0.1, forgetting="discount", *, memory=None, names=None, reward_name="reward".to_string()),
           text_signature = "(dim, k=400.0, gamma=0.9, l=0.1, forgetting='discount', *, memory=None, names=None, reward_name='reward')")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        dim: usize,
        k: f64,
        gamma: f64,
        l: f64,
        forgetting: &str,
        memory: Option<f64>,
        names: Option<Vec<String>>,
        reward_name: String,
    ) -> PyResult<Self> {
        let p = params(k, gamma, l, forgetting)?.forgetting(rule(gamma, forgetting, memory)?);
        let c = columns(dim, names, reward_name)?;
        let state = State::fresh(p, c, None).map_err(|e| value_error(e.to_string()))?;
        Ok(PyAnticipator { state })
    }

    /// Anticipator.scale_free(reward_spread, spreads, k_range=400.0, l_range=50.0,
    ///                        gamma=0.9, forgetting="discount", *, memory=None, names=None,
    ///                        reward_name="reward")
    ///
    /// A learner with scale-free parameters (`anticipate learn --scale-free`,
    /// docs/parameters.md): k = k_range / reward_spread and, per column j, l_j = l_range /
    /// spreads[j]. `anticipate.spreads(S, r)` measures them as the command line does (the
    /// reward's max − median, each column's range). The defaults are the paper's parameters
    /// in these units (k = 400 on rewards of height 1, l = 0.1 on a sensor of 0–500).
    #[classmethod]
    #[pyo3(signature = (reward_spread, spreads, k_range=400.0, l_range=50.0, gamma=0.9, forgetting="discount", *, memory=None, names=None, reward_name="reward".to_string()),
           text_signature = "(reward_spread, spreads, k_range=400.0, l_range=50.0, gamma=0.9, forgetting='discount', *, memory=None, names=None, reward_name='reward')")]
    #[allow(clippy::too_many_arguments)]
    fn scale_free(
        cls: &Bound<'_, PyType>,
        reward_spread: f64,
        spreads: Vec<f64>,
        k_range: f64,
        l_range: f64,
        gamma: f64,
        forgetting: &str,
        memory: Option<f64>,
        names: Option<Vec<String>>,
        reward_name: String,
    ) -> PyResult<Self> {
        if !cls.is(cls.py().get_type::<PyAnticipator>()) {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "{}.scale_free is not available: it builds the paper's learner (Anticipator); a scale-free many-rewards state comes from `anticipate learn --many --scale-free` and loads with from_json",
                cls.name()?
            )));
        }
        let c = columns(spreads.len(), names, reward_name)?;
        let bad = |what: &str, v: f64| {
            value_error(format!(
                "{what} = {v}: expected a spread > 0 and finite (the range a column or the reward varies over)"
            ))
        };
        if !(reward_spread > 0.0 && reward_spread.is_finite()) {
            return Err(bad("reward_spread", reward_spread));
        }
        if let Some((j, &v)) = spreads
            .iter()
            .enumerate()
            .find(|(_, v)| !(**v > 0.0 && v.is_finite()))
        {
            return Err(bad(&format!("spreads[{j}]"), v));
        }
        let spec = anticipate::ScaleFree::new()
            .k_range(k_range)
            .l_range(l_range);
        for &v in &spreads {
            spec.l(v).map_err(|e| value_error(e.to_string()))?;
        }
        spec.k(reward_spread)
            .map_err(|e| value_error(e.to_string()))?;
        let given = c
            .sensation
            .iter()
            .chain(std::iter::once(&c.reward))
            .cloned()
            .collect();
        let spreads = anticipate_stream::scales::Spreads {
            k_range,
            l_range,
            reward: reward_spread,
            columns: spreads,
            given,
            constant: Vec::new(),
            measured_on: None,
        };
        let state = State::fresh_scale_free(rule(gamma, forgetting, memory)?, c, None, spreads)
            .map_err(|e| value_error(e.to_string()))?;
        Ok(PyAnticipator { state })
    }

    /// The warnings of the summary (a list of dicts with `warning`, `message` and, for a
    /// column, `column`): what `anticipate learn` prints on standard error
    /// (docs/parameters.md).
    #[getter]
    fn warnings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let w = serde_json::to_value(session::warnings(&self.state))
            .map_err(|e| value_error(e.to_string()))?;
        pyjson::to_python(py, &w)
    }

    /// l of each column's extremes (one value for all, unless built scale-free), shape (dim,).
    #[getter]
    fn l_columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = &self.state.learner;
        let values: Vec<f64> = (0..a.dim())
            .map(|j| a.l_of(j).unwrap_or(f64::NAN))
            .collect();
        Ok(PyArray1::from_vec(py, values))
    }

    /// update(s, r, dt=None)
    ///
    /// Learns one sample: `s` of shape (dim,) (a number if dim is 1), the reward `r`, and
    /// its duration `dt` > 0 (None: the paper's unit step). Raises ValueError, and changes
    /// nothing, on a non-finite value, a wrong shape or a duration that is not > 0.
    #[pyo3(signature = (s, r, dt=None))]
    fn update(
        &mut self,
        s: &Bound<'_, PyAny>,
        r: &Bound<'_, PyAny>,
        dt: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        update(&mut self.state, s, r, dt)
    }

    /// learn(S, r, dt=None, trace=False)
    ///
    /// Learns every row of `S` (shape (T, dim); (T,) if dim is 1) with its reward `r[i]`
    /// (shape (T,)) and duration: `dt` None (unit steps), a number, or shape (T,). float64
    /// and float32 arrays are read in place when C-contiguous; the GIL is released while
    /// learning. With `trace=True`, returns a dict of arrays of shape (T, dim), keyed
    /// desired, avoided, desired_max, desired_min, avoided_max, avoided_min: the learned
    /// sensations after each row (those of `anticipate learn --trace`). Otherwise None.
    ///
    /// An invalid row raises ValueError naming its index ("row 17: reward is NaN: …")
    /// and leaves the learner as it was before the call.
    #[pyo3(signature = (S, r, dt=None, trace=false))]
    #[allow(non_snake_case)]
    fn learn<'py>(
        &mut self,
        py: Python<'py>,
        S: &Bound<'py, PyAny>,
        r: &Bound<'py, PyAny>,
        dt: Option<&Bound<'py, PyAny>>,
        trace: bool,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        learn(py, &mut self.state, S, r, dt, trace)
    }

    /// The desired sensation S̄^{k,γ} (eq. (6)), shape (dim,); NaN before any sample.
    #[getter]
    fn desired<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        output(py, &self.state, Output::Desired)
    }

    /// The avoided sensation S̄^{−k,γ} (eq. (6)), shape (dim,); NaN before any sample.
    #[getter]
    fn avoided<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        output(py, &self.state, Output::Avoided)
    }

    /// The largest value the desired sensation reached, Ŝ^{k,γ,l} (eq. (7)).
    #[getter]
    fn desired_max<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        output(py, &self.state, Output::DesiredMax)
    }

    /// The smallest value the desired sensation reached, Ŝ^{k,γ,−l} (eq. (7)).
    #[getter]
    fn desired_min<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        output(py, &self.state, Output::DesiredMin)
    }

    /// The largest value the avoided sensation reached, Ŝ^{−k,γ,l} (eq. (7)).
    #[getter]
    fn avoided_max<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        output(py, &self.state, Output::AvoidedMax)
    }

    /// The smallest value the avoided sensation reached, Ŝ^{−k,γ,−l} (eq. (7)).
    #[getter]
    fn avoided_min<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        output(py, &self.state, Output::AvoidedMin)
    }

    /// Number of sensation components.
    #[getter]
    fn dim(&self) -> usize {
        self.state.learner.dim()
    }

    /// Samples learned.
    #[getter]
    fn samples(&self) -> u64 {
        self.state.learner.samples()
    }

    /// k, the scale of the reward weights e^{±k·r}.
    #[getter]
    fn k(&self) -> f64 {
        self.state.parameters.k
    }

    /// γ, the forgetting parameter.
    #[getter]
    fn gamma(&self) -> f64 {
        self.state.parameters.forgetting.gamma()
    }

    /// l, the scale of the extremes' weights e^{±l·S̄} (eq. (7)).
    #[getter]
    fn l(&self) -> f64 {
        self.state.parameters.l
    }

    /// The forgetting rule: "discount" or "power".
    #[getter]
    fn forgetting(&self) -> &'static str {
        self.state.parameters.forgetting.name()
    }

    /// The columns of the state file: {"sensation": [...], "reward": ..., "time": ...}.
    #[getter]
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = &self.state.columns;
        let d = PyDict::new(py);
        d.set_item("sensation", PyList::new(py, &c.sensation)?)?;
        d.set_item("reward", &c.reward)?;
        d.set_item("time", c.time.as_deref())?;
        Ok(d)
    }

    /// The summary `anticipate learn` prints for this state (its `rows_read` and
    /// `rows_skipped` are 0: they count one run's rows): parameters, columns, row counts,
    /// the six learned sensations by column (None before any sample), and with many
    /// rewards `anticipated`.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pyjson::to_python(py, &session::summary(&self.state, 0, 0))
    }

    /// to_json() -> str
    ///
    /// The state as `anticipate learn --state` writes it: `anticipate learn` resumes it
    /// (with the same parameters and column names), and `from_json` reads it back, bit for bit.
    fn to_json(&self) -> PyResult<String> {
        to_json(&self.state)
    }

    /// from_json(text) -> Anticipator
    ///
    /// Reads a state written by `to_json` or by `anticipate learn --state` (without
    /// `--many`: use ManyRewards.from_json for those). Raises ValueError naming the field
    /// of a state that is malformed, of another format or version, or edited into values
    /// no learner could hold.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let state = parse(text)?;
        if state.many.is_some() {
            return Err(value_error(
                "this state holds many rewards (anticipate learn --many): read it with anticipate.ManyRewards.from_json",
            ));
        }
        Ok(PyAnticipator { state })
    }

    /// A copy, learning on independently.
    fn copy(&self) -> Self {
        PyAnticipator {
            state: self.state.clone(),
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
        let dim = me.state.learner.dim();
        Ok((
            slf.get_type(),
            PyTuple::new(slf.py(), [dim])?,
            to_json(&me.state)?,
        ))
    }

    fn __setstate__(&mut self, text: &str) -> PyResult<()> {
        let state = parse(text)?;
        if state.many.is_some() != self.state.many.is_some() {
            return Err(value_error("pickled state of the other class"));
        }
        self.state = state;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "Anticipator(dim={}, {}, samples={})",
            self.state.learner.dim(),
            describe_params(&self.state),
            self.state.learner.samples()
        )
    }
}

/// As many rewards and punishments as there are (beyond the paper: its Fig. 12), each a
/// whole sensation vector with its reward level, learned along with the paper's system:
/// the state of `anticipate learn --many`.
///
/// ManyRewards(dim, capacity=16, k=400.0, prominence=0.1, smoothing=0.7, merge_widths=1.0,
///             forget_after=inf, gamma=0.9, l=0.1, forgetting="discount", *, names=None,
///             reward_name="reward", background=0.1)
///
/// `capacity` is 4, 8, 16, 32 or 64 entries; k, prominence (reward units), smoothing
/// (γ_s), merge_widths, forget_after and background (the share of the time the reward is
/// below the typical reward where rewards cover the time) are the many-rewards learner's (the core's
/// `ManyParams`, whose docs give each range); k, gamma, l and forgetting also set the
/// paper's learner, which it is too (the six properties of Anticipator). `anticipated()`
/// lists what it anticipates, as the CLI's summary does; `learn(..., trace=True)` adds to
/// the six arrays `anticipated`, the count after each row (the trace's last column).
///
/// Smoothing and forgetting are per unit of `dt`, as γ is: a sample of duration dt keeps
/// the smoothed reward of the past at smoothing^dt, so the same samples given dt = 0.1 instead of 1 are smoothed
/// over ten times as many and can show other peaks; choose the unit of `dt` so that a
/// reward lasts several, or scale `smoothing`. `typical_reward` is 0.0 before any sample.
#[pyclass(module = "anticipate", name = "ManyRewards", extends = PyAnticipator)]
#[derive(Debug)]
pub struct PyManyRewards;

fn many_state<'a>(
    slf: &'a PyRef<'_, PyManyRewards>,
) -> Result<&'a ManyRewardsDyn<f64, Vec<f64>>, PyErr> {
    slf.as_super()
        .state
        .many
        .as_ref()
        .ok_or_else(|| value_error("no many-rewards learner in this state"))
}

fn with_many(state: State) -> PyClassInitializer<PyManyRewards> {
    PyClassInitializer::from(PyAnticipator { state }).add_subclass(PyManyRewards)
}

#[pymethods]
impl PyManyRewards {
    #[new]
    #[pyo3(signature = (dim, capacity=16, k=400.0, prominence=0.1, smoothing=0.7, merge_widths=1.0, forget_after=f64::INFINITY, gamma=0.9, l=0.1, forgetting="discount", *, names=None, reward_name="reward".to_string(), background=0.1),
           text_signature = "(dim, capacity=16, k=400.0, prominence=0.1, smoothing=0.7, merge_widths=1.0, forget_after=1e309, gamma=0.9, l=0.1, forgetting='discount', *, names=None, reward_name='reward', background=0.1)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        dim: usize,
        capacity: usize,
        k: f64,
        prominence: f64,
        smoothing: f64,
        merge_widths: f64,
        forget_after: f64,
        gamma: f64,
        l: f64,
        forgetting: &str,
        names: Option<Vec<String>>,
        reward_name: String,
        background: f64,
    ) -> PyResult<PyClassInitializer<Self>> {
        let err = |e: anticipate::Error| value_error(e.to_string());
        let many = ManyParams::new()
            .k(k)
            .prominence(prominence)
            .smoothing(smoothing)
            .merge_widths(merge_widths)
            .forget_after(forget_after)
            .background(background);
        // Checked first: its k must be finite, where the paper's learner beside it takes
        // +∞, so that k = 0 is not refused as "(+∞ allowed)" and k = ∞ then refused.
        many.validate().map_err(err)?;
        let p = params(k, gamma, l, forgetting)?;
        let c = columns(dim, names, reward_name)?;
        let learner = ManyRewardsDyn::build(many, capacity, vec![0.0; dim]).map_err(err)?;
        let mut state =
            State::fresh(p, c, Some(capacity)).map_err(|e| value_error(e.to_string()))?;
        state.many = Some(learner);
        Ok(with_many(state))
    }

    /// anticipated() -> list[dict]
    ///
    /// What it anticipates now: the rewards, highest first, then the punishments, lowest
    /// first, each a dict as the entries of `anticipate learn --many`'s summary:
    /// kind ("reward" or "punishment"), sensation (by column name), reward (its level, in
    /// reward units), weight, visits, width and last_seen (the CLI's convention without a
    /// time column: the 1-based index of the row of its last detection, when every row
    /// lasts 1; with durations, 1 + the rounded sum of the durations up to it).
    fn anticipated<'py>(slf: PyRef<'py, Self>, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let summary = session::summary(&slf.as_super().state, 0, 0);
        let out = PyList::empty(py);
        for (key, kind) in [("rewards", "reward"), ("punishments", "punishment")] {
            let entries = summary["anticipated"][key]
                .as_array()
                .cloned()
                .unwrap_or_default();
            for e in entries {
                let d = PyDict::new(py);
                d.set_item("kind", kind)?;
                if let Ok(entry) = pyjson::to_python(py, &e)?.cast_into::<PyDict>() {
                    d.update(entry.as_mapping())?;
                }
                out.append(d)?;
            }
        }
        Ok(out)
    }

    /// How many rewards and punishments it anticipates now.
    fn __len__(slf: PyRef<'_, Self>) -> PyResult<usize> {
        Ok(many_state(&slf)?.len())
    }

    /// The most entries it keeps.
    #[getter]
    fn capacity(slf: PyRef<'_, Self>) -> PyResult<usize> {
        Ok(many_state(&slf)?.capacity())
    }

    /// The typical reward (0 before any): the background that peaks and troughs are measured
    /// against, the median of the smoothed reward where it spends half of the time within
    /// one prominence, else its `background` quantile corrected for reward noise.
    #[getter]
    fn typical_reward(slf: PyRef<'_, Self>) -> PyResult<f64> {
        Ok(many_state(&slf)?.typical_reward())
    }

    /// The many-rewards learner's parameters: k, prominence, smoothing, merge_widths,
    /// forget_after, background.
    #[getter]
    fn many_params<'py>(slf: PyRef<'py, Self>, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = many_state(&slf)?.params();
        let d = PyDict::new(py);
        d.set_item("k", p.k)?;
        d.set_item("prominence", p.prominence)?;
        d.set_item("smoothing", p.smoothing)?;
        d.set_item("merge_widths", p.merge_widths)?;
        d.set_item("forget_after", p.forget_after)?;
        d.set_item("background", p.background)?;
        Ok(d)
    }

    /// from_json(text) -> ManyRewards
    ///
    /// Reads a state written by `to_json` or by `anticipate learn --many --state`.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Py<Self>> {
        let state = parse(text)?;
        if state.many.is_none() {
            return Err(value_error(
                "this state holds no many-rewards learner (saved without anticipate learn --many): read it with anticipate.Anticipator.from_json",
            ));
        }
        Py::new(py, with_many(state))
    }

    /// A copy, learning on independently.
    fn copy(slf: PyRef<'_, Self>, py: Python<'_>) -> PyResult<Py<Self>> {
        Py::new(py, with_many(slf.as_super().state.clone()))
    }

    fn __copy__(slf: PyRef<'_, Self>, py: Python<'_>) -> PyResult<Py<Self>> {
        Self::copy(slf, py)
    }

    fn __deepcopy__(
        slf: PyRef<'_, Self>,
        py: Python<'_>,
        _memo: &Bound<'_, PyAny>,
    ) -> PyResult<Py<Self>> {
        Self::copy(slf, py)
    }

    fn __repr__(slf: PyRef<'_, Self>) -> PyResult<String> {
        let m = many_state(&slf)?;
        let state = &slf.as_super().state;
        Ok(format!(
            "ManyRewards(dim={}, capacity={}, {}, samples={}, anticipated={})",
            state.learner.dim(),
            m.capacity(),
            describe_params(state),
            state.learner.samples(),
            m.len()
        ))
    }
}
