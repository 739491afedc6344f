//! Python bindings of anticipate: `import anticipate`.
//!
//! The Rust crates stay the single source of behaviour; this crate converts and delegates:
//!
//! - [`learner::PyAnticipator`] (`anticipate.Anticipator`) and [`learner::PyManyRewards`]
//!   (`anticipate.ManyRewards`) each hold an [`anticipate_stream::session::State`], the
//!   content of a state file of `anticipate learn --state` (with `--many` for the second):
//!   their learners are the core's, their JSON is the state file's, read and written by the
//!   stream crate's serde code and checked by its checks.
//! - [`agent::PyAgent`] (`anticipate.Agent`) holds an [`anticipate_agent::Agent`], whose
//!   sizes are const generics: one monomorphization per supported size, behind a trait
//!   object.
//! - [`arrays`] reads numpy arrays (float64 and float32 without a copy when they are
//!   C-contiguous, anything else through `numpy.asarray`), and names what is wrong with one.
//!
//! Every error is a Python exception (`ValueError` for bad input, with the Rust message);
//! a learner that refuses an input is left as it was.

#![deny(missing_docs)]
#![deny(missing_debug_implementations)]
#![forbid(unsafe_code)]

mod agent;
mod arrays;
mod learner;
mod pyjson;

use pyo3::prelude::*;

/// Whether `learn` reads `array` where it is (a C-contiguous float64 or float32 array),
/// rather than a float64 copy of it. For tests and for users who want to know.
#[pyfunction]
#[pyo3(name = "_reads_in_place")]
fn reads_in_place(array: &Bound<'_, PyAny>) -> PyResult<bool> {
    Ok(arrays::read(array, "array")?.borrowed())
}

/// The benchmarks' baseline: the seconds the bare Rust learner takes to learn `s` (a
/// C-contiguous float64 array of shape (T, dim)) with rewards `r` (float64, shape (T,)),
/// as a Rust program would: `anticipate::Anticipator::update` on each row of the slices,
/// without the GIL. `Anticipator.learn` on the same arrays is timed against it
/// (crates/anticipate-py/bench/bench.py).
#[pyfunction]
#[pyo3(name = "_rust_learn_seconds")]
fn rust_learn_seconds(
    py: Python<'_>,
    s: numpy::PyReadonlyArray2<'_, f64>,
    r: numpy::PyReadonlyArray1<'_, f64>,
) -> PyResult<f64> {
    use numpy::PyUntypedArrayMethods;
    let dim = s.shape()[1];
    let bad = |e: numpy::AsSliceError| pyo3::exceptions::PyValueError::new_err(e.to_string());
    let (s, r) = (s.as_slice().map_err(bad)?, r.as_slice().map_err(bad)?);
    let seconds = py.detach(|| {
        let mut learner = anticipate::Params::new().build::<f64, _>(vec![0.0; dim])?;
        let start = std::time::Instant::now();
        for (row, &reward) in s.chunks_exact(dim.max(1)).zip(r) {
            learner.update(row, reward)?;
        }
        std::hint::black_box(&learner);
        Ok::<f64, anticipate::Error>(start.elapsed().as_secs_f64())
    });
    seconds.map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
}

/// Seconds the same rows take through what `Anticipator.learn` calls per row in Rust,
/// `anticipate_stream::session::State::learn_sample` (the paper's system and what the run
/// saw, `seen`, for the summary and its warnings; issue 11), without the GIL: the baseline
/// that leaves only the boundary's cost (bench.py).
#[pyfunction]
#[pyo3(name = "_rust_state_seconds")]
fn rust_state_seconds(
    py: Python<'_>,
    s: numpy::PyReadonlyArray2<'_, f64>,
    r: numpy::PyReadonlyArray1<'_, f64>,
) -> PyResult<f64> {
    use numpy::PyUntypedArrayMethods;
    let dim = s.shape()[1];
    let bad = |e: numpy::AsSliceError| pyo3::exceptions::PyValueError::new_err(e.to_string());
    let (s, r) = (s.as_slice().map_err(bad)?, r.as_slice().map_err(bad)?);
    let columns = anticipate_stream::input::Columns {
        sensation: (0..dim).map(|j| format!("s{j}")).collect(),
        reward: "reward".into(),
        time: None,
    };
    let mut state =
        anticipate_stream::session::State::fresh(anticipate::Params::new(), columns, None)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    let seconds = py.detach(|| {
        let start = std::time::Instant::now();
        for (row, &reward) in s.chunks_exact(dim.max(1)).zip(r) {
            state.learn_sample(row, reward, 1.0, None)?;
            state.rows_total += 1;
        }
        std::hint::black_box(&state);
        Ok::<f64, anticipate::Error>(start.elapsed().as_secs_f64())
    });
    seconds.map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
}

/// spreads(S, r) -> (reward_spread, [column ranges])
///
/// The spreads `anticipate learn --scale-free` measures over a log, for
/// `Anticipator.scale_free`: the reward's max − median (P², as the command line), and each
/// column's range (max − min); a spread of 0 (a constant column or reward) is 1.
#[pyfunction]
#[allow(non_snake_case)]
fn spreads(S: &Bound<'_, PyAny>, r: &Bound<'_, PyAny>) -> PyResult<(f64, Vec<f64>)> {
    let x = arrays::read(S, "S")?;
    let rewards = arrays::read(r, "r")?;
    let (t, dim) = match x.shape.as_slice() {
        [t] => (*t, 1),
        [t, d] => (*t, *d),
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "S has shape {}: expected (T, dim) or (T,)",
                arrays::shape_text(other)
            )))
        }
    };
    if rewards.shape.as_slice() != [t] {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "r has shape {}: expected ({t},), one reward per row of S",
            arrays::shape_text(&rewards.shape)
        )));
    }
    // No rows, or rows of nothing, have no spread: 1 had been returned as if measured.
    if t == 0 || dim == 0 {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "S has shape {}: expected at least one row of at least one sensation component",
            arrays::shape_text(&x.shape)
        )));
    }
    let (xs, rs) = (x.slice()?, rewards.slice()?);
    let or_one = |v: f64| if v > 0.0 { v } else { 1.0 };
    let mut spread = anticipate_stream::scales::Spread::default();
    for i in 0..t {
        let v = rs.get(i);
        if !v.is_finite() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "row {i}: reward is {v}: expected a finite number"
            )));
        }
        spread.push(v);
    }
    let mut columns = Vec::with_capacity(dim);
    for j in 0..dim {
        let column = (0..t).map(|i| xs.get(i * dim + j));
        if let Some((i, v)) = (0..t)
            .map(|i| (i, xs.get(i * dim + j)))
            .find(|(_, v)| !v.is_finite())
        {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "row {i}: sensation component {j} is {v}: expected a finite number"
            )));
        }
        columns.push(or_one(anticipate_stream::scales::range(column)));
    }
    Ok((or_one(spread.value()), columns))
}

/// The native part of the `anticipate` package (`anticipate._anticipate`): the learners,
/// the agent and `spreads`, which the package's modules wrap.
#[pymodule]
fn _anticipate(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<learner::PyAnticipator>()?;
    m.add_class::<learner::PyManyRewards>()?;
    m.add_class::<agent::PyAgent>()?;
    m.add_function(wrap_pyfunction!(reads_in_place, m)?)?;
    m.add_function(wrap_pyfunction!(spreads, m)?)?;
    m.add_function(wrap_pyfunction!(rust_learn_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(rust_state_seconds, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("STATE_FORMAT", anticipate_stream::session::STATE_FORMAT)?;
    m.add("STATE_VERSION", anticipate_stream::session::STATE_VERSION)?;
    m.add("OUTPUTS", anticipate::OUTPUTS.to_vec())?;
    m.add(
        "AGENT_SIZES",
        agent::SIZES
            .iter()
            .map(|&(d, a, n)| (d, a, n))
            .collect::<Vec<_>>(),
    )?;
    Ok(())
}
