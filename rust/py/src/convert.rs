//! Arguments in, arrays out: numpy arrays to vectors, names to the kernel's enums, vectors to numpy.

use crate::errors::{invalid, TyreRingError};
use numpy::{
    PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArray1, PyReadwriteArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PySlice, PyString, PyTuple};
use tyre_ring_core as core;

/// A 1-D float64 numpy array (nothing else is accepted: no lists, no other dtype), or
/// InvalidParameterError naming the argument.
pub(crate) fn vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    typed_vector(obj, name, "float64")
}

/// A 1-D numpy array of element type `T` (numpy's `dtype`), copied, or InvalidParameterError naming
/// the argument.
pub(crate) fn typed_vector<T: numpy::Element + Clone>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    dtype: &str,
) -> PyResult<Vec<T>> {
    let array: PyReadonlyArray1<'_, T> = obj.extract().map_err(|_| {
        invalid(format!(
            "{name} must be a 1-D {dtype} numpy array (got {})",
            describe(obj)
        ))
    })?;
    Ok(array.as_array().to_vec())
}

/// The caller's output buffer of element type `T` (numpy's `dtype`) as one slice, once it has the
/// shape `expected` (named by `layout`, e.g. "(n_bins, n_orders)") and is C-contiguous: a buffer of
/// the right size but another shape would be filled in an order its caller does not read.
pub(crate) fn writable<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    array: &'a mut PyReadwriteArray<'_, T, D>,
    name: &str,
    (expected, layout): (&[usize], &str),
    dtype: &str,
) -> PyResult<&'a mut [T]> {
    let shape = array.shape().to_vec();
    if shape != expected {
        return Err(invalid(format!(
            "{name} has shape {shape:?}, expected {expected:?}: {layout}"
        )));
    }
    array
        .as_slice_mut()
        .map_err(|_| invalid(format!("{name} must be a C-contiguous {dtype} array")))
}

/// What an argument is, for a refusal: its dtype and shape, or its type.
pub(crate) fn describe(obj: &Bound<'_, PyAny>) -> String {
    if let Ok(a) = obj.cast::<numpy::PyUntypedArray>() {
        format!("an array of dtype {} and shape {:?}", a.dtype(), a.shape())
    } else {
        obj.get_type()
            .name()
            .map_or_else(|_| "an object".into(), |n| n.to_string())
    }
}

/// A numpy array that owns `data` (no copy), in the given row-major shape.
pub(crate) fn array<'py>(
    py: Python<'py>,
    data: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    PyArray1::from_vec(py, data).reshape(shape.to_vec())
}

/// Row-major views of `data`, one per range with its shape, all of one numpy array that owns
/// `data` (no copy): each keeps the whole buffer alive.
pub(crate) fn views<const K: usize>(
    py: Python<'_>,
    data: Vec<f64>,
    ranges: [std::ops::Range<usize>; K],
    shapes: [&[usize]; K],
) -> PyResult<[Py<PyArrayDyn<f64>>; K]> {
    let base = PyArray1::from_vec(py, data);
    let mut views = Vec::with_capacity(K);
    for (range, shape) in ranges.into_iter().zip(shapes) {
        let part = base.get_item(PySlice::new(
            py,
            range.start as isize,
            range.end as isize,
            1,
        ))?;
        let view = part.call_method1("reshape", (PyTuple::new(py, shape)?,))?;
        views.push(view.cast_into::<PyArrayDyn<f64>>()?.unbind());
    }
    views
        .try_into()
        .map_err(|_| TyreRingError::new_err("internal error: fewer views than ranges"))
}

/// One of a fixed set of names: a kernel enum as Python spells it.
pub(crate) trait Choice: Copy + 'static {
    /// Every choice, in the order they are documented.
    const ALL: &'static [Self];
    /// What is being chosen ("integrator"), for the refusal.
    const WHAT: &'static str;
    fn name(self) -> &'static str;

    /// The message refusing `got` (its repr).
    fn refusal(got: &str) -> String {
        format!(
            "unknown {} {got}: choose one of {}",
            Self::WHAT,
            Self::choices()
        )
    }

    /// 'a', 'b', 'c'.
    fn choices() -> String {
        Self::ALL
            .iter()
            .map(|c| format!("'{}'", c.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The runtime twin of the stub's alias: Union[Literal[name], ...] of every name (the form
    /// mypy gives a Literal of several names, which is what stubtest compares).
    fn literal(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
        let typing = py.import("typing")?;
        let literal = typing.getattr("Literal")?;
        let each = Self::ALL
            .iter()
            .map(|c| literal.get_item(c.name()))
            .collect::<PyResult<Vec<_>>>()?;
        typing.getattr("Union")?.get_item(PyTuple::new(py, each)?)
    }
}

/// A choice taken from a Python string; anything else is refused with the list of choices.
#[derive(Clone, Copy)]
pub(crate) struct Pick<T>(pub T);

impl<'a, 'py, T: Choice> FromPyObject<'a, 'py> for Pick<T> {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let found = obj
            .cast::<PyString>()
            .ok()
            .and_then(|s| s.to_str().ok().map(str::to_owned))
            .and_then(|name| T::ALL.iter().copied().find(|c| c.name() == name));
        match found {
            Some(c) => Ok(Pick(c)),
            None => {
                let got = obj
                    .repr()
                    .map_or_else(|_| "value".to_string(), |r| r.to_string());
                Err(invalid(T::refusal(&got)))
            }
        }
    }
}

/// [`Choice`] for a kernel enum that has `ALL` and `name()`: what is chosen, then any method of
/// the trait it words differently.
macro_rules! kernel_choice {
    ($ty:ty, $what:literal $(, $custom:item)*) => {
        impl Choice for $ty {
            const ALL: &'static [Self] = &<$ty>::ALL;
            const WHAT: &'static str = $what;
            fn name(self) -> &'static str {
                <$ty>::name(&self)
            }
            $($custom)*
        }
    };
}

kernel_choice!(core::Integrator, "integrator");
kernel_choice!(core::Kernel, "kernel");
kernel_choice!(core::FrontDetection, "front detection");
kernel_choice!(
    core::Quantity,
    "quantity",
    fn refusal(got: &str) -> String {
        format!("cannot record {got}: choose among {}", Self::choices())
    }
);
kernel_choice!(
    core::rotating::RotatingIntegrator,
    "rotating-ring integrator"
);

/// How the road acts on the ring of a moving load (the kernel's `Contact` without its numbers).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum ContactMode {
    Prescribed,
    Penalty,
    Force,
}

impl Choice for ContactMode {
    const ALL: &'static [Self] = &[
        ContactMode::Prescribed,
        ContactMode::Penalty,
        ContactMode::Force,
    ];
    const WHAT: &'static str = "contact";
    fn name(self) -> &'static str {
        match self {
            ContactMode::Prescribed => "prescribed",
            ContactMode::Penalty => "penalty",
            ContactMode::Force => "force",
        }
    }
}

/// Add the runtime type of every choice to the module, under the stub's private names.
pub(crate) fn add_literals(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("_Integrator", core::Integrator::literal(py)?)?;
    m.add("_Kernel", core::Kernel::literal(py)?)?;
    m.add("_FrontDetection", core::FrontDetection::literal(py)?)?;
    m.add("_Quantity", core::Quantity::literal(py)?)?;
    m.add("_Contact", ContactMode::literal(py)?)?;
    m.add(
        "_RotatingIntegrator",
        core::rotating::RotatingIntegrator::literal(py)?,
    )?;
    Ok(())
}
