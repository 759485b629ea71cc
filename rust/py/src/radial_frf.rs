//! The radial ring's H1 of a truncated record at the sensors and its partials (core::radial_frf), for
//! the radial FRF fit (python/tyre_ring/identify/model.py): arguments checked and copied, the loop
//! run with the GIL released, into the caller's (planes, n_bins, n_channels) complex array.

use crate::batch::released;
use crate::convert::{describe, typed_vector, vector, writable};
use crate::errors::invalid;
use numpy::{
    Complex64, PyReadonlyArrayDyn, PyReadwriteArray2, PyReadwriteArray3, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use tyre_ring_core as core;

/// A 1-D complex128 numpy array, copied.
fn complex_vector(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Complex64>> {
    typed_vector(obj, name, "complex128")
}

/// A float64 array of `ndim` dimensions, copied in row-major order, and its shape.
fn matrices(obj: &Bound<'_, PyAny>, name: &str, ndim: usize) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let refusal = || {
        invalid(format!(
            "{name} must be a {ndim}-D float64 numpy array (got {})",
            describe(obj)
        ))
    };
    let array: PyReadonlyArrayDyn<'_, f64> = obj.extract().map_err(|_| refusal())?;
    if array.ndim() != ndim {
        return Err(refusal());
    }
    Ok((
        array.as_array().iter().copied().collect(),
        array.shape().to_vec(),
    ))
}

/// The channels' weights: the value's (n_channels, n_orders) matrix and the stiffness and damping
/// planes' stacks (k, n_channels, n_orders), all of one (n_channels, n_orders).
struct Weights {
    channels: usize,
    value: Vec<f64>,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
}

impl Weights {
    fn new(
        value: &Bound<'_, PyAny>,
        stiffness: &Bound<'_, PyAny>,
        damping: &Bound<'_, PyAny>,
        n_orders: usize,
    ) -> PyResult<Weights> {
        let (value, shape) = matrices(value, "value_weights", 2)?;
        let (channels, orders) = (shape[0], shape[1]);
        if orders != n_orders {
            return Err(invalid(format!(
                "value_weights has {orders} orders, the orders' arrays {n_orders}"
            )));
        }
        let stack = |obj: &Bound<'_, PyAny>, name: &str| -> PyResult<Vec<f64>> {
            let (data, shape) = matrices(obj, name, 3)?;
            if shape[1..] != [channels, orders] {
                return Err(invalid(format!(
                    "{name} has shape {shape:?}: (k, {channels}, {orders}) expected"
                )));
            }
            Ok(data)
        };
        Ok(Weights {
            channels,
            stiffness: stack(stiffness, "stiffness_weights")?,
            damping: stack(damping, "damping_weights")?,
            value,
        })
    }

    fn shapes(&self) -> core::radial_frf::Shapes<'_> {
        core::radial_frf::Shapes {
            channels: self.channels,
            value: &self.value,
            stiffness: &self.stiffness,
            damping: &self.damping,
        }
    }
}

/// The radial ring's H1 of a truncated record (see core::radial_frf) at every bin of `omega`
/// (rad/s, with e^{−iωΔ} `step_back` and 1/F(ω) `over_force`) for every channel, written to `out`
/// (planes, n_bins, n_channels): plane 0 the value through `value_weights` (n_channels, n_orders),
/// then ∂/∂ω_n² through each of `stiffness_weights` (k, n_channels, n_orders) and ∂/∂(c_n/m)
/// through each of `damping_weights`. Per order `stiffness` ω_n² and `damping` c_n/m; per pole (two
/// an order) `root` Q, `decay` e^{pΔ}, `amplitude` A_p and, with partials, `slope`.
#[pyfunction]
#[pyo3(signature = (
    omega, step_back, over_force, stiffness, damping, root, decay, amplitude, gain, power, dt,
    value_weights, stiffness_weights, damping_weights, out, slope=None
))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn radial_truncated_frf(
    py: Python<'_>,
    omega: &Bound<'_, PyAny>,
    step_back: &Bound<'_, PyAny>,
    over_force: &Bound<'_, PyAny>,
    stiffness: &Bound<'_, PyAny>,
    damping: &Bound<'_, PyAny>,
    root: &Bound<'_, PyAny>,
    decay: &Bound<'_, PyAny>,
    amplitude: &Bound<'_, PyAny>,
    gain: f64,
    power: u32,
    dt: f64,
    value_weights: &Bound<'_, PyAny>,
    stiffness_weights: &Bound<'_, PyAny>,
    damping_weights: &Bound<'_, PyAny>,
    mut out: PyReadwriteArray3<'_, Complex64>,
    slope: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    let omega = vector(omega, "omega")?;
    let [step_back, over_force] =
        [(step_back, "step_back"), (over_force, "over_force")].map(|(o, n)| complex_vector(o, n));
    let (step_back, over_force) = (step_back?, over_force?);
    let stiffness = vector(stiffness, "stiffness")?;
    let damping = vector(damping, "damping")?;
    let root = complex_vector(root, "root")?;
    let decay = complex_vector(decay, "decay")?;
    let amplitude = complex_vector(amplitude, "amplitude")?;
    let slope = slope.map(|s| complex_vector(s, "slope")).transpose()?;
    let weights = Weights::new(
        value_weights,
        stiffness_weights,
        damping_weights,
        stiffness.len(),
    )?;
    let shapes = weights.shapes();
    let planes = shapes
        .planes(stiffness.len())
        .map_err(crate::errors::to_py)?;
    let expected = [planes, omega.len(), weights.channels];
    let layout = "(planes, n_bins, n_channels)";
    let out = writable(&mut out, "out", (&expected, layout), "complex128")?;
    let bins = core::radial_frf::Bins {
        omega: &omega,
        step_back: &step_back,
        over_force: &over_force,
    };
    let orders = core::radial_frf::Orders {
        stiffness: &stiffness,
        damping: &damping,
        root: &root,
        decay: &decay,
        amplitude: &amplitude,
        slope: slope.as_deref(),
    };
    let record = core::radial_frf::Record { gain, power, dt };
    released(py, || {
        core::radial_frf::truncated_frf_into(&bins, &orders, record, &shapes, out)
    })
}

/// The measured force's Laplace sums at the record's end (see core::radial_frf): per pole of `poles`
/// Σ_k c_k e^{p(ℓ₀ + kΔ)} and Σ_k c'_k e^{p(ℓ₀ + kΔ)} over the `samples` c_k (from the latest back)
/// and their `weighted` c'_k, written to `out` (n_poles, 2).
#[pyfunction]
pub(crate) fn radial_force_sums(
    py: Python<'_>,
    poles: &Bound<'_, PyAny>,
    samples: &Bound<'_, PyAny>,
    weighted: &Bound<'_, PyAny>,
    first_lag: f64,
    dt: f64,
    mut out: PyReadwriteArray2<'_, Complex64>,
) -> PyResult<()> {
    let poles = complex_vector(poles, "poles")?;
    let samples = vector(samples, "samples")?;
    let weighted = vector(weighted, "weighted")?;
    let layout = "(n_poles, 2)";
    let out = writable(&mut out, "out", (&[poles.len(), 2], layout), "complex128")?;
    released(py, || {
        core::radial_frf::force_laplace_sums_into(&poles, &samples, &weighted, first_lag, dt, out)
    })
}
