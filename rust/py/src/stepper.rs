//! The stepper (a ring held in the kernel and stepped on demand) as a Python class: conversion
//! and error mapping only.

use crate::convert::Pick;
use crate::errors::{invalid, to_py};
use crate::ring::{Excitation, Ring};
use numpy::PyArray1;
use pyo3::prelude::*;
use tyre_ring_core as core;

/// A ring whose state the kernel keeps between calls (see tyre_ring.Stepper).
#[pyclass(module = "tyre_ring._core")]
pub(crate) struct Stepper {
    inner: core::stepper::Stepper,
}

/// A new 1-D array that owns `data` (no copy).
type Array1<'py> = Bound<'py, PyArray1<f64>>;

fn array<'py>(py: Python<'py>, data: Vec<f64>) -> Array1<'py> {
    PyArray1::from_vec(py, data)
}

/// Where the road is: (speed m/s, angle rad, angular speed rad/s, depth m, normal force N).
type Road = (f64, f64, f64, f64, f64);

#[pymethods]
impl Stepper {
    #[new]
    #[pyo3(signature = (ring, integrator, dt, sensors, front_fraction, allow_unstable))]
    fn new(
        py: Python<'_>,
        ring: PyRef<'_, Ring>,
        integrator: Pick<core::Integrator>,
        dt: Option<f64>,
        sensors: Option<Vec<usize>>,
        front_fraction: f64,
        allow_unstable: bool,
    ) -> PyResult<Stepper> {
        let cfg = core::stepper::StepperConfig {
            integrator: integrator.0,
            dt,
            sensors,
            front_fraction,
            allow_unstable,
        };
        let ring = ring.inner.clone();
        let inner = py
            .detach(|| core::stepper::Stepper::new(ring, &cfg))
            .map_err(to_py)?;
        Ok(Stepper { inner })
    }

    /// Advance n steps with the GIL released.
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let inner = &mut self.inner;
        py.detach(|| inner.step(n)).map_err(to_py)
    }

    /// (displacement m, velocity m/s) of every element: new arrays.
    fn state<'py>(&self, py: Python<'py>) -> (Array1<'py>, Array1<'py>) {
        let n = self.inner.ring().n();
        let (mut x, mut v) = (vec![0.0; n], vec![0.0; n]);
        self.inner.state(&mut x, &mut v);
        (array(py, x), array(py, v))
    }

    /// The acceleration of every element under the forces acting now, m/s²: a new array.
    fn acceleration<'py>(&mut self, py: Python<'py>) -> Array1<'py> {
        let n = self.inner.ring().n();
        let mut a = vec![0.0; n];
        self.inner.acceleration(&mut a);
        array(py, a)
    }

    #[pyo3(signature = (element, impulse, duration))]
    fn hit(&mut self, element: usize, impulse: f64, duration: f64) -> PyResult<()> {
        self.inner.hit(element, impulse, duration).map_err(to_py)
    }

    #[pyo3(signature = (order, amplitude, phase))]
    fn start_mode(&mut self, order: usize, amplitude: f64, phase: f64) -> PyResult<()> {
        self.inner
            .start_mode(order, amplitude, phase)
            .map_err(to_py)
    }

    /// Put on the moving load of a moving-load excitation (its clock starts now).
    fn set_load(&mut self, py: Python<'_>, load: PyRef<'_, Excitation>) -> PyResult<()> {
        let Some(load) = load.inner.moving_load().copied() else {
            return Err(invalid("set_load needs a moving-load excitation"));
        };
        let inner = &mut self.inner;
        py.detach(|| inner.set_load(load)).map_err(to_py)
    }

    fn clear_load(&mut self) {
        self.inner.clear_load()
    }

    /// The road now, if a load is on.
    fn road(&self) -> Option<Road> {
        self.inner
            .load()
            .map(|(load, road, normal)| (load.speed, road.angle, road.omega, road.depth, normal))
    }

    /// Change the ring (same number of elements) and optionally the step; refused when unstable.
    #[pyo3(signature = (ring, dt=None))]
    fn set_ring(&mut self, py: Python<'_>, ring: PyRef<'_, Ring>, dt: Option<f64>) -> PyResult<()> {
        let ring = ring.inner.clone();
        let inner = &mut self.inner;
        py.detach(|| inner.set_ring(ring, dt)).map_err(to_py)
    }

    fn reset(&mut self) {
        self.inner.reset()
    }

    /// The last hit's front: (arrival time at each sensor s, half delay s, front speed m/s).
    fn front<'py>(&self, py: Python<'py>) -> Option<(Array1<'py>, f64, f64)> {
        self.inner
            .front()
            .map(|f| (array(py, f.arrival_time), f.half_delay, f.front_speed))
    }

    /// (element, time since the hit s) of the last hit.
    fn last_hit(&self) -> Option<(usize, f64)> {
        self.inner.last_hit()
    }

    #[getter]
    fn n_elements(&self) -> usize {
        self.inner.ring().n()
    }

    #[getter]
    fn integrator(&self) -> &'static str {
        self.inner.integrator().name()
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt()
    }

    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }

    #[getter]
    fn stability_limit(&self) -> f64 {
        self.inner.stability_limit()
    }

    #[getter]
    fn sensors(&self) -> Vec<usize> {
        self.inner.sensors().to_vec()
    }
}
