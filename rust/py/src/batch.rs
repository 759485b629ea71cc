//! Batch runs: check the arguments, run the kernel with the GIL released (watching for Ctrl-C and
//! reporting progress), and hand back its output as one typed object.

use crate::convert::{array, views, Pick};
use crate::errors::{invalid, to_py, TyreRingError};
use crate::ring::{Excitation, Ring, RingBatch};
use numpy::{PyArray1, PyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::borrow::Cow;
use std::panic::AssertUnwindSafe;
use std::sync::mpsc;
use std::time::Duration;
use tyre_ring_core as core;

/// Runs of at most this many element updates ([`core::simulate::work`]: tens of ms) without a
/// progress callback run on the calling thread: a thread to watch for Ctrl-C would cost more than
/// waiting for the end (Python then raises the KeyboardInterrupt as the call returns).
const SHORT_WORK: u128 = 1 << 25;

/// Run `work` with the GIL released: a short run (`short`, no progress callback) on this thread;
/// any other on a worker thread, while this one wakes every 50 ms to let Python handle Ctrl-C
/// (which cancels the run) and to report progress. A panic becomes TyreRingError.
fn run_watched<T: Send>(
    py: Python<'_>,
    control: &core::Control,
    (total_steps, short): (u64, bool),
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce() -> core::Result<T> + Send,
) -> PyResult<T> {
    if short && progress.is_none() {
        return released(py, work);
    }
    let progress: Option<Py<PyAny>> = progress.map(|p| p.clone().unbind());
    let mut interrupt: Option<PyErr> = None;
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (done_tx, done_rx) = mpsc::channel::<()>();
            let handle = scope.spawn(move || {
                let r = std::panic::catch_unwind(AssertUnwindSafe(work));
                let _ = done_tx.send(());
                r
            });
            loop {
                match done_rx.recv_timeout(Duration::from_millis(50)) {
                    Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                }
                Python::attach(|py| {
                    if interrupt.is_none() {
                        if let Err(e) = py.check_signals() {
                            control.cancel();
                            interrupt = Some(e);
                        }
                    }
                    if let Some(p) = &progress {
                        if let Err(e) = p.call1(py, (control.steps_done(), total_steps)) {
                            control.cancel();
                            interrupt.get_or_insert(e);
                        }
                    }
                });
            }
            handle.join()
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    match outcome {
        Ok(Ok(r)) => r.map_err(to_py),
        Ok(Err(_)) | Err(_) => Err(internal_error()),
    }
}

/// Run `work` on this thread with the GIL released: a kernel error as its exception, a panic as
/// TyreRingError (no panic crosses into Python).
pub(crate) fn released<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> core::Result<T> + Send,
) -> PyResult<T> {
    match py.detach(|| std::panic::catch_unwind(AssertUnwindSafe(work))) {
        Ok(r) => r.map_err(to_py),
        Err(_) => Err(internal_error()),
    }
}

/// A panic in the kernel, as Python sees it.
fn internal_error() -> PyErr {
    TyreRingError::new_err(
        "internal error in the tyre-ring kernel (a bug: please report it with the inputs)",
    )
}

/// What a batch run produced: float64 arrays in SI units with the batch axis first (B tyres,
/// n_records record times, n_sensors sensors, n_snapshots snapshots, N elements). No copy was
/// made: the time series (t, the three records, snapshots, load angle, contact force) are views of
/// one array that owns the kernel's buffer, so any one of them keeps the whole buffer alive (copy it
/// to keep it alone).
#[pyclass(module = "tyre_ring._core", frozen)]
pub(crate) struct BatchOutput {
    /// The integrator that stepped the batch.
    #[pyo3(get)]
    integrator: &'static str,
    /// The time step, s.
    #[pyo3(get)]
    dt: f64,
    /// The steps made.
    #[pyo3(get)]
    n_steps: u64,
    /// The sensor elements (n_sensors,).
    #[pyo3(get)]
    sensors: Py<PyArray1<i64>>,
    /// Record times (n_records,), s.
    #[pyo3(get)]
    t: Py<PyArrayDyn<f64>>,
    /// (B, n_records, n_sensors), m; (B, 0, n_sensors) when not recorded.
    #[pyo3(get)]
    displacement: Py<PyArrayDyn<f64>>,
    /// (B, n_records, n_sensors), m/s; (B, 0, n_sensors) when not recorded.
    #[pyo3(get)]
    velocity: Py<PyArrayDyn<f64>>,
    /// (B, n_records, n_sensors), m/s²; (B, 0, n_sensors) when not recorded.
    #[pyo3(get)]
    acceleration: Py<PyArrayDyn<f64>>,
    /// Snapshot times (n_snapshots,), s.
    #[pyo3(get)]
    snapshot_t: Py<PyArrayDyn<f64>>,
    /// Displacement of every element (B, n_snapshots, N), m.
    #[pyo3(get)]
    snapshots: Py<PyArrayDyn<f64>>,
    /// The hammer's wave front at each sensor (B, n_sensors), s; NaN where none came.
    #[pyo3(get)]
    arrival_time: Py<PyArrayDyn<f64>>,
    /// Front speed (B,), m/s.
    #[pyo3(get)]
    front_speed: Py<PyArrayDyn<f64>>,
    /// Arrival at the point opposite the hit (B,), s.
    #[pyo3(get)]
    half_delay: Py<PyArrayDyn<f64>>,
    /// The integrator's largest stable step for each tyre (B,), s.
    #[pyo3(get)]
    stability_limit: Py<PyArrayDyn<f64>>,
    /// The moving load's contact angle (B, n_records), rad; (B, 0) when no tyre has a moving load.
    #[pyo3(get)]
    load_angle: Py<PyArrayDyn<f64>>,
    /// The contact angle at each snapshot (B, n_snapshots), rad.
    #[pyo3(get)]
    snapshot_load_angle: Py<PyArrayDyn<f64>>,
    /// The road's normal force of a penalty contact (B, n_records), N; (B, 0) when no tyre has one.
    #[pyo3(get)]
    contact_force: Py<PyArrayDyn<f64>>,
}

impl BatchOutput {
    fn new(
        py: Python<'_>,
        mut out: core::BatchOutput,
        cfg: &core::RunConfig,
    ) -> PyResult<BatchOutput> {
        let b = out.batch;
        let (nr, ns, nn, nsnap) = (
            out.plan.n_records,
            out.plan.sensors.len(),
            out.plan.n_elements,
            out.plan.n_snapshots,
        );
        // a quantity not recorded has no rows, nor a road quantity the kernel did not keep
        let rows = |q: bool| if q { nr } else { 0 };
        let r = cfg.record;
        let (nd, nv, na) = (rows(r.displacement), rows(r.velocity), rows(r.acceleration));
        let (n_angle, n_force) = (
            rows(!out.load_angle().is_empty()),
            rows(!out.contact_force().is_empty()),
        );
        let shapes: [&[usize]; 9] = [
            &[nr],
            &[b, nd, ns],
            &[b, nv, ns],
            &[b, na, ns],
            &[nsnap],
            &[b, nsnap, nn],
            &[b, n_angle],
            &[b, nsnap],
            &[b, n_force],
        ];
        let sensors = out.plan.sensors.iter().map(|&s| s as i64).collect();
        let (integrator, dt, n_steps) = (cfg.integrator.name(), out.plan.dt, out.plan.n_steps);
        let own = |data: &mut Vec<f64>, shape: &[usize]| {
            array(py, std::mem::take(data), shape).map(Bound::unbind)
        };
        let (arrival_time, front_speed, half_delay, stability_limit) = (
            own(&mut out.arrival_time, &[b, ns])?,
            own(&mut out.front_speed, &[b])?,
            own(&mut out.half_delay, &[b])?,
            own(&mut out.stability_limit, &[b])?,
        );
        // the series stay in the kernel's one buffer: views of one array that owns it (no copy)
        let (data, ranges) = out.into_buffer();
        let series = views(py, data, ranges, shapes)?;
        let summaries = [arrival_time, front_speed, half_delay, stability_limit];
        let sensors = PyArray1::from_vec(py, sensors).unbind();
        BatchOutput::assemble(
            integrator,
            dt,
            n_steps,
            sensors,
            series.into_iter().chain(summaries),
        )
    }

    /// A BatchOutput from its scalars, its sensors and its arrays in the order of [`ARRAYS`].
    fn assemble(
        integrator: &'static str,
        dt: f64,
        n_steps: u64,
        sensors: Py<PyArray1<i64>>,
        arrays: impl IntoIterator<Item = Py<PyArrayDyn<f64>>>,
    ) -> PyResult<BatchOutput> {
        let arrays: [Py<PyArrayDyn<f64>>; ARRAYS.len()] = arrays
            .into_iter()
            .collect::<Vec<_>>()
            .try_into()
            .map_err(|_| internal_error())?;
        let [t, displacement, velocity, acceleration, snapshot_t, snapshots, load_angle, snapshot_load_angle, contact_force, arrival_time, front_speed, half_delay, stability_limit] =
            arrays;
        Ok(BatchOutput {
            integrator,
            dt,
            n_steps,
            sensors,
            t,
            displacement,
            velocity,
            acceleration,
            snapshot_t,
            snapshots,
            arrival_time,
            front_speed,
            half_delay,
            stability_limit,
            load_angle,
            snapshot_load_angle,
            contact_force,
        })
    }
}

#[pymethods]
impl BatchOutput {
    /// The number of tyres B.
    fn __len__(&self, py: Python<'_>) -> usize {
        self.front_speed.bind(py).len()
    }

    /// Pickle as the fields by name (each array pickles as its own copy).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let state = PyDict::new(slf.py());
        for name in ["integrator", "dt", "n_steps", "sensors"]
            .iter()
            .chain(&ARRAYS)
        {
            state.set_item(name, slf.getattr(name)?)?;
        }
        Ok((slf.get_type().getattr("_restore")?, (state,)))
    }

    /// A BatchOutput from the fields `__reduce__` gave (for pickle).
    #[staticmethod]
    fn _restore(state: &Bound<'_, PyDict>) -> PyResult<BatchOutput> {
        let get = |name: &str| -> PyResult<Bound<'_, PyAny>> {
            state
                .get_item(name)?
                .ok_or_else(|| invalid(format!("a pickled BatchOutput without {name}")))
        };
        let arrays = ARRAYS
            .iter()
            .map(|&name| Ok(get(name)?.cast_into::<PyArrayDyn<f64>>()?.unbind()))
            .collect::<PyResult<Vec<_>>>()?;
        BatchOutput::assemble(
            get("integrator")?
                .extract::<Pick<core::Integrator>>()?
                .0
                .name(),
            get("dt")?.extract()?,
            get("n_steps")?.extract()?,
            get("sensors")?.cast_into::<PyArray1<i64>>()?.unbind(),
            arrays,
        )
    }
}

/// [`BatchOutput`]'s arrays: the time series in the order of `core::Series::ALL`, then the
/// per-tyre summaries.
const ARRAYS: [&str; 13] = [
    "t",
    "displacement",
    "velocity",
    "acceleration",
    "snapshot_t",
    "snapshots",
    "load_angle",
    "snapshot_load_angle",
    "contact_force",
    "arrival_time",
    "front_speed",
    "half_delay",
    "stability_limit",
];

/// The rings of a batch: built from arrays on this side, or one checked ring per tyre.
#[derive(FromPyObject)]
pub(crate) enum Rings<'py> {
    Batch(PyRef<'py, RingBatch>),
    Each(Vec<PyRef<'py, Ring>>),
}

impl Rings<'_> {
    fn kernel_rings(&self) -> Cow<'_, [core::Ring]> {
        match self {
            Rings::Batch(b) => Cow::Borrowed(b.rings.as_slice()),
            Rings::Each(each) => Cow::Owned(each.iter().map(|r| r.inner.clone()).collect()),
        }
    }
}

/// Run a batch of rings with one excitation, or one per ring.
#[pyfunction]
#[pyo3(signature = (rings, excitations, *, duration, dt, integrator, sensors, record_every,
                    snapshot_every, front_fraction, allow_unstable, threads, progress=None,
                    record=None, kernel=Pick(core::Kernel::Auto),
                    front_detection=Pick(core::FrontDetection::Steps)),
       text_signature = "(rings, excitations, *, duration, dt, integrator, sensors, record_every, \
                         snapshot_every, front_fraction, allow_unstable, threads, progress=None, \
                         record=None, kernel='auto', front_detection='steps')")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_batch<'py>(
    py: Python<'py>,
    rings: Rings<'py>,
    excitations: Vec<PyRef<'py, Excitation>>,
    duration: f64,
    dt: Option<f64>,
    integrator: Pick<core::Integrator>,
    sensors: Option<Vec<i64>>,
    record_every: i64,
    snapshot_every: Option<i64>,
    front_fraction: f64,
    allow_unstable: bool,
    threads: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
    record: Option<Vec<Pick<core::Quantity>>>,
    kernel: Pick<core::Kernel>,
    front_detection: Pick<core::FrontDetection>,
) -> PyResult<BatchOutput> {
    let index = |v: i64, what: &str| -> PyResult<usize> {
        usize::try_from(v).map_err(|_| invalid(format!("{what} = {v} must not be negative")))
    };
    let sensors = match sensors {
        Some(s) => Some(
            s.into_iter()
                .map(|e| index(e, "sensor element"))
                .collect::<PyResult<Vec<_>>>()?,
        ),
        None => None,
    };
    let record = match record {
        Some(names) => core::Record::of(&names.iter().map(|q| q.0).collect::<Vec<_>>()),
        None => core::Record::default(),
    };
    let cfg = core::RunConfig {
        duration,
        dt,
        integrator: integrator.0,
        sensors,
        record_every: index(record_every, "record_every")?,
        snapshot_every: snapshot_every
            .map(|s| index(s, "snapshot_every"))
            .transpose()?,
        front_fraction,
        allow_unstable,
        record,
        kernel: kernel.0,
        front_detection: front_detection.0,
    };
    if threads == Some(0) {
        return Err(invalid("threads must be at least 1 (or None)"));
    }
    let rings = rings.kernel_rings();
    let rings: &[core::Ring] = &rings;
    let excitations: Vec<core::Excitation> = excitations.iter().map(|e| e.inner.clone()).collect();
    let control = core::Control::new();
    // check first so that the total for progress is known
    let prepared = py
        .detach(|| core::simulate::PreparedBatch::new(rings, &excitations, &cfg))
        .map_err(to_py)?;
    let plan = prepared.plan();
    let total = plan.n_steps * rings.len() as u64;
    let short = core::simulate::work(plan, rings, cfg.integrator) <= SHORT_WORK;
    let out = run_watched(py, &control, (total, short), progress, || {
        prepared.run(threads, &control)
    })?;
    BatchOutput::new(py, out, &cfg)
}

/// The instruction set the batch kernel uses on this CPU ("baseline", "avx2" or "avx512f").
#[pyfunction]
pub(crate) fn kernel_isa() -> &'static str {
    core::lanes::Isa::detect().name()
}

/// The names of the integrators the kernel knows.
#[pyfunction]
pub(crate) fn integrators() -> Vec<&'static str> {
    core::Integrator::ALL.iter().map(|i| i.name()).collect()
}
