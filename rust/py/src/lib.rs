//! Python bindings of tyre-ring: convert and check arguments while attached, run the core with the
//! GIL released, map the core's errors to the exceptions of `tyre_ring.errors`. No physics here.

mod batch;
mod convert;
mod errors;
mod inplane_frf;
mod radial_frf;
mod ring;
mod rotating;
mod stepper;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ring::Ring>()?;
    m.add_class::<ring::RingBatch>()?;
    m.add_class::<ring::Excitation>()?;
    m.add_class::<batch::BatchOutput>()?;
    m.add_function(wrap_pyfunction!(batch::simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch::integrators, m)?)?;
    m.add_function(wrap_pyfunction!(batch::kernel_isa, m)?)?;
    m.add_function(wrap_pyfunction!(inplane_frf::inplane_compliance, m)?)?;
    m.add_function(wrap_pyfunction!(radial_frf::radial_truncated_frf, m)?)?;
    m.add_function(wrap_pyfunction!(radial_frf::radial_force_sums, m)?)?;
    m.add_class::<rotating::RotatingRing>()?;
    m.add_class::<stepper::Stepper>()?;
    convert::add_literals(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
