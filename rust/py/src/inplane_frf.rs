//! The in-plane ring's dynamic compliance per unit mass (core::inplane_frf), for the in-plane fit
//! (python/tyre_ring/identify/inplane_fit.py): arguments checked and copied, the loop run with the
//! GIL released, into the caller's (n_bins, n_orders) arrays.

use crate::batch::released;
use crate::convert::{vector, writable};
use crate::errors::{invalid, to_py};
use numpy::PyReadwriteArray2;
use pyo3::prelude::*;
use tyre_ring_core as core;

/// The five order entries and the bins, as owned vectors.
struct Arguments {
    omega: Vec<f64>,
    entries: [Vec<f64>; 5],
}

impl Arguments {
    fn new(omega: &Bound<'_, PyAny>, entries: [&Bound<'_, PyAny>; 5]) -> PyResult<Arguments> {
        let names = ["k_ww", "k_vv", "k_wv", "c_ww", "c_vv"];
        let mut out: [Vec<f64>; 5] = Default::default();
        for ((slot, obj), name) in out.iter_mut().zip(entries).zip(names) {
            *slot = vector(obj, name)?;
        }
        Ok(Arguments {
            omega: vector(omega, "omega")?,
            entries: out,
        })
    }

    fn entries(&self) -> core::inplane_frf::OrderEntries<'_> {
        let [k_ww, k_vv, k_wv, c_ww, c_vv] = &self.entries;
        core::inplane_frf::OrderEntries {
            k_ww,
            k_vv,
            k_wv,
            c_ww,
            c_vv,
        }
    }

    /// `work` with the GIL released ([`released`]).
    fn run<T: Send>(
        &self,
        py: Python<'_>,
        work: impl FnOnce(&[f64], &core::inplane_frf::OrderEntries<'_>) -> core::Result<T> + Send,
    ) -> PyResult<T> {
        let entries = self.entries();
        let omega = &self.omega;
        released(py, || work(omega, &entries))
    }
}

/// The (rows, cols) float64 buffer `name` as one slice ([`writable`]).
fn buffer<'a>(
    array: &'a mut PyReadwriteArray2<'_, f64>,
    name: &str,
    (rows, cols): (usize, usize),
) -> PyResult<&'a mut [f64]> {
    let layout = "(n_bins, n_orders), or (n_bins, 3 n_orders) for the partials";
    writable(array, name, (&[rows, cols], layout), "float64")
}

/// ww = d/(a d − x²) of every order at every bin (see core::inplane_frf), written to `ww_re` and
/// `ww_im` (n_bins, n_orders): the caller's buffers, so that a fit's thousand calls allocate nothing.
/// With `partial_re` and `partial_im` (n_bins, 3 n_orders), also ∂ww/∂a of every order, then ∂ww/∂d,
/// then ∂ww/∂x.
#[pyfunction]
#[pyo3(signature = (omega, k_ww, k_vv, k_wv, c_ww, c_vv, ww_re, ww_im, partial_re=None, partial_im=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn inplane_compliance(
    py: Python<'_>,
    omega: &Bound<'_, PyAny>,
    k_ww: &Bound<'_, PyAny>,
    k_vv: &Bound<'_, PyAny>,
    k_wv: &Bound<'_, PyAny>,
    c_ww: &Bound<'_, PyAny>,
    c_vv: &Bound<'_, PyAny>,
    mut ww_re: PyReadwriteArray2<'_, f64>,
    mut ww_im: PyReadwriteArray2<'_, f64>,
    partial_re: Option<PyReadwriteArray2<'_, f64>>,
    partial_im: Option<PyReadwriteArray2<'_, f64>>,
) -> PyResult<()> {
    let args = Arguments::new(omega, [k_ww, k_vv, k_wv, c_ww, c_vv])?;
    let cells = (args.omega.len(), args.entries().orders().map_err(to_py)?);
    let (re, im) = (
        buffer(&mut ww_re, "ww_re", cells)?,
        buffer(&mut ww_im, "ww_im", cells)?,
    );
    match (partial_re, partial_im) {
        (None, None) => args.run(py, |omega, entries| {
            core::inplane_frf::compliance_into(omega, entries, re, im)
        }),
        (Some(mut p_re), Some(mut p_im)) => {
            let out = core::inplane_frf::PartialsOut {
                ww_re: re,
                ww_im: im,
                partial_re: buffer(&mut p_re, "partial_re", (cells.0, 3 * cells.1))?,
                partial_im: buffer(&mut p_im, "partial_im", (cells.0, 3 * cells.1))?,
            };
            args.run(py, |omega, entries| {
                core::inplane_frf::compliance_partials_into(omega, entries, out)
            })
        }
        _ => Err(invalid("partial_re and partial_im go together")),
    }
}
