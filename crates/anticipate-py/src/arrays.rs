//! Reading numpy arrays: float64 and float32 as they are when C-contiguous, anything else
//! converted (`numpy.asarray(x, dtype=float64)`, one copy); shapes checked with messages that
//! name the argument, its shape and the shape expected.

use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt};

/// The numbers of an array argument, borrowed from numpy where the layout allows.
pub enum Floats<'py> {
    /// A C-contiguous float64 array, read in place.
    F64(PyReadonlyArrayDyn<'py, f64>),
    /// A C-contiguous float32 array, read in place and widened (exactly) per value.
    F32(PyReadonlyArrayDyn<'py, f32>),
    /// Anything else, converted to float64 in C order.
    Owned(Vec<f64>),
}

/// An array argument: its numbers and its shape.
pub struct Input<'py> {
    /// The numbers, in C order.
    pub data: Floats<'py>,
    /// The shape.
    pub shape: Vec<usize>,
    /// Made by `numpy.asarray` from something else (a list, integers).
    pub converted: bool,
}

impl std::fmt::Debug for Input<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Input").field("shape", &self.shape).finish()
    }
}

/// The numbers of an [`Input`] as one slice, in C order.
#[derive(Clone, Copy, Debug)]
pub enum Slice<'a> {
    /// float64, read in place.
    F64(&'a [f64]),
    /// float32, widened to f64 when read (exact).
    F32(&'a [f32]),
}

impl<'a> Slice<'a> {
    /// Value `i`, as f64.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Slice::F64(s) => s[i],
            Slice::F32(s) => f64::from(s[i]),
        }
    }

    /// Row `i` of a (T, d) array: in place for float64, widened into `buf` for float32.
    #[inline]
    pub fn row<'b>(&'b self, i: usize, d: usize, buf: &'b mut [f64]) -> &'b [f64] {
        match self {
            Slice::F64(s) => &s[i * d..(i + 1) * d],
            Slice::F32(s) => {
                for (b, &v) in buf.iter_mut().zip(&s[i * d..(i + 1) * d]) {
                    *b = f64::from(v);
                }
                &buf[..d]
            }
        }
    }
}

impl<'py> Input<'py> {
    /// The numbers as one slice.
    pub fn slice(&self) -> PyResult<Slice<'_>> {
        let gone = |_| PyValueError::new_err("an array changed layout while it was read");
        Ok(match &self.data {
            Floats::F64(a) => Slice::F64(a.as_slice().map_err(gone)?),
            Floats::F32(a) => Slice::F32(a.as_slice().map_err(gone)?),
            Floats::Owned(v) => Slice::F64(v),
        })
    }

    /// Whether it was read without a copy.
    pub fn borrowed(&self) -> bool {
        !self.converted && !matches!(self.data, Floats::Owned(_))
    }
}

/// A shape as Python writes a tuple: `(3, 2)`, `(3,)`, `()`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn borrow_error(what: &str) -> impl Fn(numpy::BorrowError) -> PyErr + '_ {
    move |e| PyValueError::new_err(format!("{what} cannot be read: {e}"))
}

fn of_f64<'py>(a: &Bound<'py, PyArrayDyn<f64>>, what: &str) -> PyResult<Input<'py>> {
    let ro = a.try_readonly().map_err(borrow_error(what))?;
    let shape = ro.shape().to_vec();
    // `as_slice` also takes Fortran-ordered arrays, in their memory order: rows need C order.
    // An unaligned buffer (`np.frombuffer(…, offset=1)`) cannot be a slice: it is copied.
    let data = if ro.is_c_contiguous() && ro.as_slice().is_ok() {
        Floats::F64(ro)
    } else {
        Floats::Owned(owned(ro.as_array().iter().copied(), ro.len(), what)?)
    };
    Ok(Input {
        data,
        shape,
        converted: false,
    })
}

fn of_f32<'py>(a: &Bound<'py, PyArrayDyn<f32>>, what: &str) -> PyResult<Input<'py>> {
    let ro = a.try_readonly().map_err(borrow_error(what))?;
    let shape = ro.shape().to_vec();
    let data = if ro.is_c_contiguous() && ro.as_slice().is_ok() {
        Floats::F32(ro)
    } else {
        Floats::Owned(owned(
            ro.as_array().iter().map(|&v| f64::from(v)),
            ro.len(),
            what,
        )?)
    };
    Ok(Input {
        data,
        shape,
        converted: false,
    })
}

/// `len` values into a new vector, or a MemoryError (never an abort) when they do not fit.
fn owned(values: impl Iterator<Item = f64>, len: usize, what: &str) -> PyResult<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "{what}: a copy of its {len} values (it is not a C-ordered float64 or float32 array) does not fit in memory"
        ))
    })?;
    v.extend(values);
    Ok(v)
}

/// Reads an array argument called `what` in messages: float64 and float32 arrays as they
/// are, arrays of integers or booleans and anything `numpy.asarray` makes numbers of
/// (lists, scalars) converted to float64; other dtypes (complex, strings, objects) refused.
pub fn read<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Input<'py>> {
    // A masked array is an ndarray whose data under the mask is not the data: read as an
    // array, its mask was ignored (a cold test). Looked for only in subclasses of ndarray,
    // off the path of plain arrays.
    if obj.is_instance_of::<PyUntypedArray>() && !obj.is_exact_instance_of::<PyUntypedArray>() {
        let masked = obj.py().import("numpy.ma")?.getattr("MaskedArray")?;
        if obj.is_instance(&masked)? {
            return Err(PyTypeError::new_err(format!(
                "{what} is a masked array: its mask would be ignored; pass a.filled(value), or \
                 a.compressed() of the rows to keep"
            )));
        }
    }
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return of_f64(a, what);
    }
    if let Ok(a) = obj.cast::<PyArrayDyn<f32>>() {
        return of_f32(a, what);
    }
    let numbers_only = |a: &Bound<'py, PyAny>| -> PyResult<()> {
        if let Ok(u) = a.cast::<PyUntypedArray>() {
            let dtype = u.dtype();
            // numpy's dtype kinds: b boolean, i signed, u unsigned, f floating point
            // (https://numpy.org/doc/stable/reference/generated/numpy.dtype.kind.html).
            if !matches!(dtype.kind(), b'b' | b'i' | b'u' | b'f') {
                return Err(PyTypeError::new_err(format!(
                    "{what} has dtype {}: expected numbers (float64, float32, integers)",
                    dtype.str()?
                )));
            }
        }
        Ok(())
    };
    numbers_only(obj)?;
    let py = obj.py();
    let np = py.import("numpy")?;
    // Lists and other sequences as numpy reads them first: strings ("0.5"), None and
    // objects (Decimal) are refused as in an array, where float64 would have parsed or
    // turned them into NaN (a cold test).
    let plain = np
        .call_method1("asarray", (obj,))
        .map_err(|e| PyTypeError::new_err(format!("{what} cannot be read as numbers: {e}")))?;
    numbers_only(&plain)?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let converted = np
        .call_method("asarray", (plain,), Some(&kwargs))
        .map_err(|e| PyTypeError::new_err(format!("{what} cannot be read as numbers: {e}")))?;
    let a = converted.cast::<PyArrayDyn<f64>>().map_err(|_| {
        PyTypeError::new_err(format!("{what} cannot be read as an array of float64"))
    })?;
    let mut input = of_f64(a, what)?;
    input.converted = true;
    Ok(input)
}

/// A number argument called `what`: a Python int or float, a numpy scalar, a 0-d array.
pub fn number(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        return obj.extract::<f64>();
    }
    let x = read(obj, what)?;
    if !x.shape.is_empty() {
        return Err(PyValueError::new_err(format!(
            "{what} has shape {}: expected a number",
            shape_text(&x.shape)
        )));
    }
    Ok(x.slice()?.get(0))
}

/// A duration argument: None, a number, or an array of shape (t,).
pub enum Durations<'py> {
    /// Every sample lasts 1 (the paper's discrete time).
    Unit,
    /// Every sample lasts this long.
    Each(f64),
    /// Sample i lasts `dt[i]`.
    Array(Input<'py>),
}

/// Reads the `dt` of `learn`: None, a number, or an array of shape (t,).
pub fn durations<'py>(obj: Option<&Bound<'py, PyAny>>, t: usize) -> PyResult<Durations<'py>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Durations::Unit);
    };
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() {
        return Ok(Durations::Each(obj.extract::<f64>()?));
    }
    let x = read(obj, "dt")?;
    match x.shape.as_slice() {
        [] => Ok(Durations::Each(x.slice()?.get(0))),
        [n] if *n == t => Ok(Durations::Array(x)),
        s => Err(PyValueError::new_err(format!(
            "dt has shape {}: expected None, a number or shape ({t},), one duration per row",
            shape_text(s)
        ))),
    }
}
