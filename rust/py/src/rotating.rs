//! The rotating ring (docs/rotating.md) as a Python class.

use crate::convert::{array, vector, Pick};
use crate::errors::{invalid, to_py};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tyre_ring_core as core;

fn complex_vector(
    re: &Bound<'_, PyAny>,
    im: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<Vec<core::rotating::C64>> {
    let (re, im) = (vector(re, name)?, vector(im, name)?);
    if re.len() != im.len() {
        return Err(invalid(format!(
            "{name}: real and imaginary parts differ in length"
        )));
    }
    Ok(re
        .into_iter()
        .zip(im)
        .map(|(a, b)| core::rotating::C64::new(a, b))
        .collect())
}

/// A state per order, [W, V, Ẇ, V̇] each, from its flattened real and imaginary parts.
fn order_states(
    re: &Bound<'_, PyAny>,
    im: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<Vec<[core::rotating::C64; 4]>> {
    let flat = complex_vector(re, im, name)?;
    if flat.len() % 4 != 0 {
        return Err(invalid(format!(
            "{name} must hold 4 values ([W, V, Ẇ, V̇]) per order"
        )));
    }
    Ok(flat.chunks(4).map(|s| [s[0], s[1], s[2], s[3]]).collect())
}

/// The inverse of [`order_states`]: `{name}_re` and `{name}_im` in `d`, (orders, 4) each.
fn set_order_states(
    d: &Bound<'_, PyDict>,
    name: &str,
    states: &[[core::rotating::C64; 4]],
) -> PyResult<()> {
    let py = d.py();
    let k = states.len();
    let re = states.iter().flatten().map(|z| z.re).collect();
    let im = states.iter().flatten().map(|z| z.im).collect();
    d.set_item(format!("{name}_re"), array(py, re, &[k, 4])?)?;
    d.set_item(format!("{name}_im"), array(py, im, &[k, 4])?)
}

/// A checked rotating ring (SI units, per length; see tyre_ring.RotatingTyre).
#[pyclass(module = "tyre_ring._core", frozen)]
pub(crate) struct RotatingRing {
    inner: core::rotating::RotatingRing,
}

#[pymethods]
impl RotatingRing {
    #[new]
    #[pyo3(signature = (radius, mass_per_length, membrane_stiffness, bending_stiffness, pretension,
                        radial_stiffness, tangential_stiffness, radial_damping, tangential_damping,
                        belt_damping, centrifugal_share, max_order, radial_only))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        radius: f64,
        mass_per_length: f64,
        membrane_stiffness: f64,
        bending_stiffness: f64,
        pretension: f64,
        radial_stiffness: f64,
        tangential_stiffness: f64,
        radial_damping: f64,
        tangential_damping: f64,
        belt_damping: f64,
        centrifugal_share: f64,
        max_order: usize,
        radial_only: bool,
    ) -> PyResult<RotatingRing> {
        let inner = core::rotating::RotatingRing {
            radius,
            mass_per_length,
            membrane_stiffness,
            bending_stiffness,
            pretension,
            radial_stiffness,
            tangential_stiffness,
            radial_damping,
            tangential_damping,
            belt_damping,
            centrifugal_share,
            max_order,
            radial_only,
        };
        inner.validate().map_err(to_py)?;
        Ok(RotatingRing { inner })
    }

    /// Waves of the given orders at spin Ω (rad/s): dict of forward, backward, forward_decay,
    /// backward_decay (n_orders, dof) in rad/s and 1/s, rotating frame; stable (n_orders,).
    fn waves<'py>(
        &self,
        py: Python<'py>,
        orders: Vec<usize>,
        spin: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        if !spin.is_finite() {
            return Err(invalid(format!("spin = {spin} rad/s must be finite")));
        }
        let ring = &self.inner;
        let waves: Vec<_> =
            py.detach(|| orders.iter().map(|&n| ring.order_waves(n, spin)).collect());
        let d = ring.dof();
        let k = orders.len();
        let flat = |f: &dyn Fn(&core::rotating::OrderWaves) -> &Vec<f64>| -> Vec<f64> {
            waves.iter().flat_map(|w| f(w).clone()).collect()
        };
        let out = PyDict::new(py);
        out.set_item("forward", array(py, flat(&|w| &w.forward), &[k, d])?)?;
        out.set_item("backward", array(py, flat(&|w| &w.backward), &[k, d])?)?;
        out.set_item(
            "forward_decay",
            array(py, flat(&|w| &w.forward_decay), &[k, d])?,
        )?;
        out.set_item(
            "backward_decay",
            array(py, flat(&|w| &w.backward_decay), &[k, d])?,
        )?;
        out.set_item(
            "stable",
            waves.iter().map(|w| w.stable).collect::<Vec<bool>>(),
        )?;
        Ok(out)
    }

    /// The lowest spin (rad/s) at which a ground-fixed load resonates with `order`, or None.
    fn standing_spin(&self, order: usize) -> Option<f64> {
        self.inner.standing_spin(order)
    }

    /// Steady response to a ground-fixed radial load (per order 0..=max_order, N/m) at spin Ω:
    /// dict of w_re, w_im, v_re, v_im (max_order + 1,), m.
    fn steady_response<'py>(
        &self,
        py: Python<'py>,
        spin: f64,
        load_re: &Bound<'py, PyAny>,
        load_im: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let load = complex_vector(load_re, load_im, "load")?;
        let ring = &self.inner;
        let u = py
            .detach(|| ring.steady_response(spin, &load))
            .map_err(to_py)?;
        let out = PyDict::new(py);
        let k = u.len();
        // (name, 0 for w or 1 for v, imaginary part)
        for (name, wave, imaginary) in [
            ("w_re", 0, false),
            ("w_im", 0, true),
            ("v_re", 1, false),
            ("v_im", 1, true),
        ] {
            let part =
                |z: &[core::rotating::C64; 2]| if imaginary { z[wave].im } else { z[wave].re };
            out.set_item(name, array(py, u.iter().map(part).collect(), &[k])?)?;
        }
        Ok(out)
    }

    /// Step in time (Rust). `initial_re/_im`: (max_order + 1) × [W, V, Ẇ, V̇] flattened; `load_re/_im`:
    /// the ground-fixed load per order (N/m) or empty. Returns dict of t, radial, tangential
    /// (n_records, n_points), hamiltonian, final_re, final_im ((max_order + 1) × 4), n_steps.
    #[pyo3(signature = (spin, duration, dt, integrator, record_every, n_points, initial_re, initial_im,
                        load_re, load_im, load_ramp))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        spin: f64,
        duration: f64,
        dt: f64,
        integrator: Pick<core::rotating::RotatingIntegrator>,
        record_every: usize,
        n_points: usize,
        initial_re: &Bound<'py, PyAny>,
        initial_im: &Bound<'py, PyAny>,
        load_re: &Bound<'py, PyAny>,
        load_im: &Bound<'py, PyAny>,
        load_ramp: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let initial = order_states(initial_re, initial_im, "the initial state")?;
        let run = core::rotating::RotatingRun {
            spin,
            duration,
            dt,
            integrator: integrator.0,
            record_every,
            n_points,
            initial,
            load: complex_vector(load_re, load_im, "load")?,
            load_ramp,
        };
        let ring = &self.inner;
        let out = py.detach(|| ring.simulate(&run)).map_err(to_py)?;
        let nr = out.t.len();
        let d = PyDict::new(py);
        d.set_item("t", array(py, out.t, &[nr])?)?;
        d.set_item("radial", array(py, out.radial, &[nr, n_points])?)?;
        d.set_item("tangential", array(py, out.tangential, &[nr, n_points])?)?;
        d.set_item("hamiltonian", array(py, out.hamiltonian, &[nr])?)?;
        set_order_states(&d, "final", &out.final_state)?;
        d.set_item("n_steps", out.n_steps)?;
        Ok(d)
    }

    /// The exact split of a state per order ((max_order + 1) × [W, V, Ẇ, V̇] flattened, real and
    /// imaginary parts) at spin Ω into its flexural and extensional parts: dict of flexural_re,
    /// flexural_im, extensional_re, extensional_im, each ((max_order + 1), 4).
    fn split_branches<'py>(
        &self,
        py: Python<'py>,
        spin: f64,
        state_re: &Bound<'py, PyAny>,
        state_im: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let state = order_states(state_re, state_im, "the state")?;
        let ring = &self.inner;
        let split = py
            .detach(|| ring.split_branches(spin, &state))
            .map_err(to_py)?;
        let d = PyDict::new(py);
        set_order_states(&d, "flexural", &split.flexural)?;
        set_order_states(&d, "extensional", &split.extensional)?;
        Ok(d)
    }
}
