//! Time-stepped runs of one ring or a batch of rings: plan, check, allocate, step, record, detect.

use crate::control::Control;
use crate::detector::{FrontDetection, FrontDetector, FrontSummary, LaneFrontDetector};
use crate::error::{invalid, Error, Result};
use crate::excitation::Excitation;
use crate::forcing::Forcing;
use crate::integrator::Integrator;
use crate::lanes::{Isa, LaneCoefficients, LaneState, LANES};
use crate::memory::check_fits;
use crate::modal_lanes::{self, GroupStop};
use crate::ring::{Ring, Uniform};
use crate::rolling::Contact;
use crate::stability::{check_step, default_dt};
use crate::stepper::Stepper;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// How to run: every field in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    /// Simulated time, s (>= 0). The run makes round(duration/dt) steps.
    pub duration: f64,
    /// Time step, s; None picks a safe default (see [`default_dt`]).
    pub dt: Option<f64>,
    pub integrator: Integrator,
    /// Elements recorded every `record_every` steps; None is [0, N/4, N/2, 3N/4] (the paper's four
    /// accelerometers).
    pub sensors: Option<Vec<usize>>,
    /// Record the sensors every this many steps (>= 1).
    pub record_every: usize,
    /// Record the whole ring's displacement every this many steps; None records no snapshots.
    pub snapshot_every: Option<usize>,
    /// The wave-front threshold as a fraction of the hit element's peak (0 < fraction < 1).
    pub front_fraction: f64,
    /// Run even above the stability limit (to watch an unstable integrator blow up).
    pub allow_unstable: bool,
    /// Which quantities of the sensors are recorded (the others come back empty).
    pub record: Record,
    /// Which stepping code runs (every choice gives the same bits).
    pub kernel: Kernel,
    /// How the wave-front detector reads the state.
    pub front_detection: FrontDetection,
}

/// The quantities recorded at the sensors. A quantity left out is not allocated: its output is empty.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Record {
    pub displacement: bool,
    pub velocity: bool,
    pub acceleration: bool,
}

impl Default for Record {
    fn default() -> Record {
        Record {
            displacement: true,
            velocity: true,
            acceleration: true,
        }
    }
}

impl Record {
    /// How many quantities are recorded.
    pub fn count(&self) -> usize {
        [self.displacement, self.velocity, self.acceleration]
            .iter()
            .filter(|&&q| q)
            .count()
    }
}

/// A quantity recorded at the sensors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Displacement, m.
    Displacement,
    /// Velocity, m/s.
    Velocity,
    /// Acceleration, m/s².
    Acceleration,
}

impl Quantity {
    /// Every quantity, in the order they are documented.
    pub const ALL: [Quantity; 3] = [
        Quantity::Displacement,
        Quantity::Velocity,
        Quantity::Acceleration,
    ];

    /// The name users write: "displacement", "velocity", "acceleration".
    pub fn name(&self) -> &'static str {
        match self {
            Quantity::Displacement => "displacement",
            Quantity::Velocity => "velocity",
            Quantity::Acceleration => "acceleration",
        }
    }
}

impl Record {
    /// Record exactly these quantities.
    pub fn of(quantities: &[Quantity]) -> Record {
        Record {
            displacement: quantities.contains(&Quantity::Displacement),
            velocity: quantities.contains(&Quantity::Velocity),
            acceleration: quantities.contains(&Quantity::Acceleration),
        }
    }
}

/// The stepping code of a batch. Every choice gives bit-identical results; they differ in speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// The lane kernel where a run allows it (explicit integrators, uniform rings, no moving load,
    /// four rings or more), the batched modal kernel for `exact` on uniform rings without a moving
    /// load (any number), else each ring alone.
    #[default]
    Auto,
    /// Each ring stepped alone: the straightforward path, the reference of the others.
    Scalar,
    /// [`LANES`] rings stepped together (structure-of-arrays over the batch) where the run allows
    /// it, else each ring alone.
    Lanes,
}

impl Kernel {
    /// Every kernel choice, in the order they are documented.
    pub const ALL: [Kernel; 3] = [Kernel::Auto, Kernel::Scalar, Kernel::Lanes];

    /// The name users write: "auto", "scalar", "lanes".
    pub fn name(&self) -> &'static str {
        match self {
            Kernel::Auto => "auto",
            Kernel::Scalar => "scalar",
            Kernel::Lanes => "lanes",
        }
    }

    pub fn from_name(name: &str) -> Result<Kernel> {
        Kernel::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .map_or_else(
                || {
                    invalid(format!(
                        "unknown kernel '{name}': choose 'auto', 'scalar' or 'lanes'"
                    ))
                },
                Ok,
            )
    }
}

impl Default for RunConfig {
    fn default() -> RunConfig {
        RunConfig {
            duration: 0.05,
            dt: None,
            integrator: Integrator::SymplecticEuler,
            sensors: None,
            record_every: 1,
            snapshot_every: None,
            front_fraction: 0.05,
            allow_unstable: false,
            record: Record::default(),
            kernel: Kernel::default(),
            front_detection: FrontDetection::default(),
        }
    }
}

/// Sizes and step of a checked run.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub dt: f64,
    pub n_steps: u64,
    pub n_records: usize,
    pub n_snapshots: usize,
    pub sensors: Vec<usize>,
    pub n_elements: usize,
}

/// A time series of a [`BatchOutput`]: one of the arrays kept in its one buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Series {
    /// Record times, s (n_records).
    T,
    /// Sensor displacements, m (batch × n_records × n_sensors; empty when not recorded).
    Displacement,
    /// Sensor velocities, m/s (as displacement).
    Velocity,
    /// Sensor accelerations, m/s² (as displacement).
    Acceleration,
    /// Snapshot times, s (n_snapshots).
    SnapshotT,
    /// Every element's displacement at each snapshot, m (batch × n_snapshots × N).
    Snapshots,
    /// Moving load: the contact angle φ at each record, rad (batch × n_records; empty when no
    /// excitation of the batch is a moving load, NaN for the rings of a batch that have none).
    LoadAngle,
    /// Moving load: the contact angle at each snapshot, rad (batch × n_snapshots).
    SnapshotLoadAngle,
    /// Penalty contact: the road's total normal force at each record, N (batch × n_records; empty
    /// when no excitation of the batch is a penalty contact, NaN for the other rings).
    ContactForce,
}

impl Series {
    /// Every series, in the order they lie in the buffer.
    pub const ALL: [Series; 9] = [
        Series::T,
        Series::Displacement,
        Series::Velocity,
        Series::Acceleration,
        Series::SnapshotT,
        Series::Snapshots,
        Series::LoadAngle,
        Series::SnapshotLoadAngle,
        Series::ContactForce,
    ];
}

/// What a batch of runs produced. Arrays are row-major with the batch index first:
/// `displacement[b][record][sensor]`, `snapshots[b][snapshot][element]`.
///
/// The time series lie in one buffer (see [`Series`]): one allocation rather than nine, so that
/// the allocator keeps its memory for the next run of the same size instead of handing it back to
/// the system and faulting it in again (with three separate record arrays, glibc's trim threshold,
/// twice the largest block freed, fell below their sum: every run of one ring paid ~600 page faults).
#[derive(Debug, Clone, PartialEq)]
pub struct BatchOutput {
    pub plan: Plan,
    pub batch: usize,
    data: Vec<f64>,
    ranges: [std::ops::Range<usize>; 9],
    /// Arrival times, s (batch × n_sensors; NaN where no front came or no hammer).
    pub arrival_time: Vec<f64>,
    /// Front speed, m/s (batch).
    pub front_speed: Vec<f64>,
    /// Arrival at the point opposite the hit, s (batch).
    pub half_delay: Vec<f64>,
    /// The integrator's stability limit for each ring, s.
    pub stability_limit: Vec<f64>,
}

impl BatchOutput {
    /// One time series.
    pub fn series(&self, s: Series) -> &[f64] {
        let k = Series::ALL
            .iter()
            .position(|&x| x == s)
            .expect("Series::ALL lists every series");
        &self.data[self.ranges[k].clone()]
    }

    /// The buffer and where each series lies in it (in the order of [`Series::ALL`]), to hand
    /// the memory on without a copy.
    pub fn into_buffer(self) -> (Vec<f64>, [std::ops::Range<usize>; 9]) {
        (self.data, self.ranges)
    }
}

/// `BatchOutput::displacement()` and the like: [`BatchOutput::series`] by name.
macro_rules! series_accessors {
    ($($name:ident => $series:ident),* $(,)?) => {
        impl BatchOutput {
            $(
                #[doc = concat!("[`Series::", stringify!($series), "`].")]
                pub fn $name(&self) -> &[f64] {
                    self.series(Series::$series)
                }
            )*
        }
    };
}

series_accessors! {
    t => T,
    displacement => Displacement,
    velocity => Velocity,
    acceleration => Acceleration,
    snapshot_t => SnapshotT,
    snapshots => Snapshots,
    load_angle => LoadAngle,
    snapshot_load_angle => SnapshotLoadAngle,
    contact_force => ContactForce,
}

const MAX_STEPS: u64 = 1 << 40;
/// The state's health is checked every this many steps (and at the end).
pub(crate) const HEALTH_EVERY: u64 = 8;
/// The lane kernel's health check: a group that fails it is rerun ring by ring (which checks every
/// [`HEALTH_EVERY`] steps and reports the step), so it may look less often.
const LANE_HEALTH_EVERY: u64 = 64;
const CONTROL_EVERY: u64 = 1024;
/// Slack over the physical bound of the displacement before a run is called diverged: numerical
/// integrators inside their limit stay within a modest factor of it; a blow-up passes it fast.
pub(crate) const BOUND_SLACK: f64 = 1e6;

fn plan(rings: &[Ring], excitations: &[Excitation], cfg: &RunConfig) -> Result<Plan> {
    let first = rings
        .first()
        .ok_or_else(|| Error::InvalidParameter("the batch holds no tyre".into()))?;
    let n = first.n();
    if let Some((k, r)) = rings.iter().enumerate().find(|(_, r)| r.n() != n) {
        return invalid(format!(
            "every tyre of a batch needs the same number of elements: tyre 0 has {n}, tyre {k} has {}",
            r.n()
        ));
    }
    if excitations.len() != 1 && excitations.len() != rings.len() {
        return invalid(format!(
            "give one excitation for the whole batch or one per tyre: {} excitations for {} tyres",
            excitations.len(),
            rings.len()
        ));
    }
    for (k, r) in rings.iter().enumerate() {
        excitation_of(excitations, k)
            .validate(r)
            .map_err(|e| in_batch(e, k, rings.len()))?;
    }
    if !(cfg.duration.is_finite() && cfg.duration >= 0.0) {
        return invalid(format!(
            "duration = {} s must be finite and not negative",
            cfg.duration
        ));
    }
    let dt = match cfg.dt {
        Some(dt) => {
            if !(dt.is_finite() && dt > 0.0) {
                return invalid(format!("dt = {dt} s must be positive and finite"));
            }
            dt
        }
        None => rings
            .iter()
            .enumerate()
            .map(|(k, r)| default_dt(r, cfg.integrator, Some(excitation_of(excitations, k))))
            .fold(f64::INFINITY, f64::min),
    };
    if cfg.record_every == 0 {
        return invalid("record_every must be at least 1");
    }
    if cfg.snapshot_every == Some(0) {
        return invalid("snapshot_every must be at least 1 (or None for no snapshots)");
    }
    if cfg.front_detection == FrontDetection::Continuous
        && !(cfg.kernel != Kernel::Scalar && modal_lanes::applies(rings, excitations, cfg))
    {
        return invalid(
            "front_detection = 'continuous' locates crossings from the closed form of the modes: it \
             needs integrator 'exact' on uniform tyres without a moving load (and a kernel other \
             than 'scalar')",
        );
    }
    if !(cfg.front_fraction > 0.0 && cfg.front_fraction < 1.0) {
        return invalid(format!(
            "front_fraction = {} must lie strictly between 0 and 1",
            cfg.front_fraction
        ));
    }
    let sensors = match &cfg.sensors {
        Some(s) => s.clone(),
        None => vec![0, n / 4, n / 2, 3 * n / 4],
    };
    if sensors.is_empty() {
        return invalid("at least one sensor is needed");
    }
    if let Some(&s) = sensors.iter().find(|&&s| s >= n) {
        return invalid(format!(
            "sensor element {s} is out of range: the ring has elements 0..{}",
            n - 1
        ));
    }
    let steps = (cfg.duration / dt).round();
    if steps > MAX_STEPS as f64 {
        return invalid(format!(
            "duration/dt = {steps:.3e} steps is more than this kernel runs in one call ({MAX_STEPS})"
        ));
    }
    let n_steps = steps as u64;
    let n_records = (n_steps / cfg.record_every as u64 + 1) as usize;
    let n_snapshots = cfg
        .snapshot_every
        .map_or(0, |s| (n_steps / s as u64 + 1) as usize);
    Ok(Plan {
        dt,
        n_steps,
        n_records,
        n_snapshots,
        sensors,
        n_elements: n,
    })
}

/// The excitation of ring k: the shared one, or its own.
pub(crate) fn excitation_of(excitations: &[Excitation], k: usize) -> &Excitation {
    if excitations.len() == 1 {
        &excitations[0]
    } else {
        &excitations[k]
    }
}

fn in_batch(e: Error, k: usize, batch: usize) -> Error {
    if batch == 1 {
        return e;
    }
    match e {
        Error::InvalidParameter(m) => {
            Error::InvalidParameter(format!("tyre {k} of the batch: {m}"))
        }
        Error::UnstableStep {
            integrator,
            dt,
            limit,
            advice,
        } => Error::UnstableStep {
            integrator,
            dt,
            limit,
            advice: format!("(tyre {k} of the batch) {advice}"),
        },
        Error::Divergence { step, time, detail } => Error::Divergence {
            step,
            time,
            detail: format!("tyre {k} of the batch: {detail}"),
        },
        other => other,
    }
}

/// Bytes a batch run will allocate, from its plan: the records and snapshots, and little more.
pub fn estimate_bytes(
    plan: &Plan,
    batch: usize,
    integrator: Integrator,
    uniform: bool,
    record: Record,
) -> u128 {
    let f = 8u128;
    let per_ring = record.count() as u128 * plan.n_records as u128 * plan.sensors.len() as u128
        + plan.n_snapshots as u128 * plan.n_elements as u128
        + plan.sensors.len() as u128
        + 3;
    let n = plan.n_elements as u128;
    let working = match (integrator, uniform) {
        (Integrator::Exact, false) => 9 * n * n + 8 * n,
        (Integrator::Exact, true) => n * n + 8 * n,
        _ => 8 * n,
    } * rayon::current_num_threads() as u128;
    f * (batch as u128 * per_ring + plan.n_records as u128 + plan.n_snapshots as u128 + working)
}

fn try_zeros(len: usize) -> Result<Vec<f64>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| Error::TooLarge {
        bytes: 8 * len as u128,
        available: crate::memory::available_bytes().unwrap_or(0),
    })?;
    v.resize(len, 0.0);
    Ok(v)
}

/// The slices of the batch output that belong to one ring.
pub(crate) struct RingOut<'o> {
    pub displacement: &'o mut [f64],
    pub velocity: &'o mut [f64],
    pub acceleration: &'o mut [f64],
    pub snapshots: &'o mut [f64],
    pub load_angle: &'o mut [f64],
    pub snapshot_load_angle: &'o mut [f64],
    pub contact_force: &'o mut [f64],
}

/// The largest displacement a passive ring can reach from this excitation, with slack, m.
pub(crate) fn growth_bound(
    ring: &Ring,
    excitation: &Excitation,
    x0: &[f64],
    v0: &[f64],
    plan: &Plan,
) -> f64 {
    let energy = excitation.energy_bound(ring, x0, v0);
    let x_start = x0.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    displacement_bound(ring, energy, x_start, plan.n_steps as f64, plan.dt)
}

/// The largest displacement a passive ring reaches from `energy` J and a start at most `x_start` m
/// from rest within `steps` steps of `dt` s, with [`BOUND_SLACK`], m.
pub(crate) fn displacement_bound(
    ring: &Ring,
    energy: f64,
    x_start: f64,
    steps: f64,
    dt: f64,
) -> f64 {
    let m_min = ring.mass.iter().fold(f64::INFINITY, |a, &b| a.min(b));
    let v_max = (2.0 * energy / m_min).sqrt();
    BOUND_SLACK * (x_start + v_max * steps * dt)
}

/// The state's health at step `k`: [`Error::Divergence`] when it is not finite or (given a bound)
/// beyond it, naming the step, the time, the integrator and its stability limit.
pub(crate) fn check_health(
    stepper: &Stepper<'_>,
    k: u64,
    dt: f64,
    bound: Option<f64>,
    integrator: Integrator,
    limit: f64,
) -> Result<()> {
    let (big, finite) = stepper.health();
    if finite && !bound.is_some_and(|b| big > b) {
        return Ok(());
    }
    let what = if finite {
        format!(
            "|x| reached {big:.3e} m, beyond anything this excitation can cause ({:.3e} m)",
            bound.unwrap_or(f64::NAN) / BOUND_SLACK
        )
    } else {
        "the state is no longer finite".to_string()
    };
    Err(Error::Divergence {
        step: k,
        time: k as f64 * dt,
        detail: format!(
            "{what}; {} with dt = {dt:.3e} s (stability limit for this tyre: {})",
            integrator.name(),
            describe_limit(limit)
        ),
    })
}

/// Run one ring, writing its records into `out`.
fn run_ring(
    ring: &Ring,
    excitation: &Excitation,
    cfg: &RunConfig,
    plan: &Plan,
    limit: f64,
    out: &mut RingOut<'_>,
    control: &Control,
) -> Result<FrontSummary> {
    let n = ring.n();
    let dt = plan.dt;
    let n_sens = plan.sensors.len();
    let mut x0 = vec![0.0; n];
    let mut v0 = vec![0.0; n];
    excitation.initial_state(ring, &mut x0, &mut v0);
    let mut stepper = Stepper::new(ring, cfg.integrator, dt);
    stepper.set_state(&x0, &v0);

    let bound = growth_bound(ring, excitation, &x0, &v0, plan);
    let record = cfg.record;
    let check_growth = !cfg.allow_unstable;

    let mut detector = excitation
        .hit_element()
        .map(|hit| FrontDetector::new(ring, hit, &plan.sensors, cfg.front_fraction));
    let mut forcing = Forcing::new(ring, excitation);
    forcing.hold(ring, &mut stepper, 0.0);
    let (mut rec, mut snap) = (0usize, 0usize);
    // countdowns to the next record and snapshot (no division in the loop)
    let mut to_record = 0usize;
    let mut to_snapshot = 0usize;
    let mut since_control = 0u64;

    for k in 0..=plan.n_steps {
        let t = k as f64 * dt;
        let now = forcing.at(ring, &stepper, t);
        let f = now.force;

        if to_record == 0 {
            to_record = cfg.record_every;
            let rows = |q: &'_ mut [f64], on: bool| -> std::ops::Range<usize> {
                let row = if on { rec * n_sens } else { 0 };
                row..row + if on && !q.is_empty() { n_sens } else { 0 }
            };
            let (dr, vr, ar) = (
                rows(out.displacement, record.displacement),
                rows(out.velocity, record.velocity),
                rows(out.acceleration, record.acceleration),
            );
            stepper.record(
                &plan.sensors,
                f,
                &mut out.displacement[dr],
                &mut out.velocity[vr],
                &mut out.acceleration[ar],
            );
            if let Some(angle) = out.load_angle.get_mut(rec) {
                *angle = now.road.map_or(f64::NAN, |r| r.angle);
            }
            if let Some(force) = out.contact_force.get_mut(rec) {
                *force = now.normal_force;
            }
            rec += 1;
        }
        to_record -= 1;
        if let Some(every) = cfg.snapshot_every {
            if to_snapshot == 0 {
                to_snapshot = every;
                stepper.displacements(&mut out.snapshots[snap * n..(snap + 1) * n]);
                out.snapshot_load_angle[snap] = now.road.map_or(f64::NAN, |r| r.angle);
                snap += 1;
            }
            to_snapshot -= 1;
        }
        if let Some(d) = detector.as_mut() {
            d.update(t, dt, |i| stepper.displacement(i));
        }
        if k % HEALTH_EVERY == 0 || k == plan.n_steps {
            check_health(
                &stepper,
                k,
                dt,
                check_growth.then_some(bound),
                cfg.integrator,
                limit,
            )?;
        }
        if k == plan.n_steps {
            break;
        }
        stepper.step(f);
        forcing.hold(ring, &mut stepper, (k + 1) as f64 * dt);
        since_control += 1;
        if since_control == CONTROL_EVERY {
            control.add_steps(since_control);
            since_control = 0;
            if control.is_cancelled() {
                return Err(Error::Cancelled);
            }
        }
    }
    control.add_steps(since_control);
    Ok(match detector {
        Some(d) => d.finish(ring),
        None => FrontSummary {
            arrival_time: vec![f64::NAN; n_sens],
            front_speed: f64::NAN,
            half_delay: f64::NAN,
        },
    })
}

fn describe_limit(limit: f64) -> String {
    if limit.is_infinite() {
        "none".into()
    } else if limit == 0.0 {
        "no stable step".into()
    } else {
        format!("dt < {limit:.3e} s")
    }
}

/// How much work a planned run is, in element updates: N per ring and step, N² where the step is
/// a dense propagator (`exact` on a non-uniform ring). A rough measure of its time (about a
/// nanosecond each on the explicit paths), to decide whether a run is short.
pub fn work(plan: &Plan, rings: &[Ring], integrator: Integrator) -> u128 {
    let n = plan.n_elements as u128;
    let steps = plan.n_steps as u128 + 1;
    rings
        .iter()
        .map(|r| match (integrator, r.as_uniform()) {
            (Integrator::Exact, None) => n * n,
            _ => n,
        })
        .sum::<u128>()
        * steps
}

/// Check a run without running it: its plan and the stability limit of each ring.
pub fn prepare(
    rings: &[Ring],
    excitations: &[Excitation],
    cfg: &RunConfig,
) -> Result<(Plan, Vec<f64>)> {
    let plan = plan(rings, excitations, cfg)?;
    let mut limits = Vec::with_capacity(rings.len());
    for (k, r) in rings.iter().enumerate() {
        let e = excitation_of(excitations, k);
        let limit = check_step(r, cfg.integrator, e, plan.dt, cfg.allow_unstable)
            .map_err(|e| in_batch(e, k, rings.len()))?;
        limits.push(limit);
    }
    Ok((plan, limits))
}

/// Run every ring of a batch with one excitation and one configuration, in parallel over rings.
/// Results are bit-identical for any number of threads: each ring is stepped by one thread alone.
pub fn simulate_batch(
    rings: &[Ring],
    excitations: &[Excitation],
    cfg: &RunConfig,
    threads: Option<usize>,
    control: &Control,
) -> Result<BatchOutput> {
    let (plan, limits) = prepare(rings, excitations, cfg)?;
    let batch = rings.len();
    let uniform = rings.iter().all(|r| r.as_uniform().is_some());
    check_fits(estimate_bytes(
        &plan,
        batch,
        cfg.integrator,
        uniform,
        cfg.record,
    ))?;
    let n_sens = plan.sensors.len();
    let rec_len = plan.n_records * n_sens;
    let recorded = |q: bool| if q { rec_len } else { 0 };
    let (d_len, v_len, a_len) = (
        recorded(cfg.record.displacement),
        recorded(cfg.record.velocity),
        recorded(cfg.record.acceleration),
    );
    let snap_len = plan.n_snapshots * plan.n_elements;
    // the road's angle and force exist only with a moving load (penalty contact for the force)
    let moving = excitations.iter().any(|e| e.moving_load().is_some());
    let penalty = excitations.iter().any(|e| {
        e.moving_load()
            .is_some_and(|l| matches!(l.contact, Contact::Penalty { .. }))
    });
    let la_len = if moving { plan.n_records } else { 0 };
    let cf_len = if penalty { plan.n_records } else { 0 };
    // the buffer holds the series in the order of Series::ALL (the two time axes are the batch's)
    let lengths = Series::ALL.map(|series| match series {
        Series::T => plan.n_records,
        Series::Displacement => batch * d_len,
        Series::Velocity => batch * v_len,
        Series::Acceleration => batch * a_len,
        Series::SnapshotT => plan.n_snapshots,
        Series::Snapshots => batch * snap_len,
        Series::LoadAngle => batch * la_len,
        Series::SnapshotLoadAngle => batch * plan.n_snapshots,
        Series::ContactForce => batch * cf_len,
    });
    let mut data = try_zeros(lengths.iter().sum())?;
    let mut start = 0;
    let ranges = lengths.map(|len| {
        start += len;
        start - len..start
    });
    let mut rest = data.as_mut_slice();
    let [t, mut d, mut v, mut a, snapshot_t, mut s, mut la, mut sla, mut cf] = lengths.map(|len| {
        let (part, tail) = std::mem::take(&mut rest).split_at_mut(len);
        rest = tail;
        part
    });

    let mut outs: Vec<RingOut<'_>> = Vec::with_capacity(batch);
    for _ in 0..batch {
        let (d0, d1) = d.split_at_mut(d_len);
        let (v0, v1) = v.split_at_mut(v_len);
        let (a0, a1) = a.split_at_mut(a_len);
        let (s0, s1) = s.split_at_mut(snap_len);
        let (la0, la1) = la.split_at_mut(la_len);
        let (sla0, sla1) = sla.split_at_mut(plan.n_snapshots);
        let (cf0, cf1) = cf.split_at_mut(cf_len);
        outs.push(RingOut {
            displacement: d0,
            velocity: v0,
            acceleration: a0,
            snapshots: s0,
            load_angle: la0,
            snapshot_load_angle: sla0,
            contact_force: cf0,
        });
        (d, v, a, s) = (d1, v1, a1, s1);
        (la, sla, cf) = (la1, sla1, cf1);
    }
    for (r, tr) in t.iter_mut().enumerate() {
        *tr = (r * cfg.record_every) as f64 * plan.dt;
    }
    for (r, ts) in snapshot_t.iter_mut().enumerate() {
        *ts = (r * cfg.snapshot_every.unwrap_or(1)) as f64 * plan.dt;
    }

    let wanted = |applies: bool| match cfg.kernel {
        Kernel::Scalar => false,
        Kernel::Lanes => applies,
        Kernel::Auto => batch >= LANES / 2 && applies,
    };
    let lanes = wanted(lanes_apply(rings, excitations, cfg));
    // `exact` on uniform rings: the modal kernel for any batch size (continuous front detection
    // needs it)
    let modal = cfg.kernel != Kernel::Scalar && modal_lanes::applies(rings, excitations, cfg);
    let scalar = |(k, mut out): (usize, RingOut<'_>)| {
        let e = excitation_of(excitations, k);
        run_ring(&rings[k], e, cfg, &plan, limits[k], &mut out, control)
    };
    let jobs: Vec<_> = outs.into_iter().enumerate().collect();
    let context = LaneBatch {
        rings,
        excitations,
        cfg,
        plan: &plan,
        control,
        isa: Isa::detect(),
    };
    let results: Vec<Result<FrontSummary>> = if modal {
        // groups of LANES tyres in batch order
        let basis = modal_lanes::ModalBasis::new(plan.n_elements);
        let run = modal_lanes::ModalRun {
            batch: context,
            basis: &basis,
        };
        run_groups(in_groups(jobs), threads, |m| run.run_group(m), scalar)?
    } else if lanes {
        // groups of LANES rings in batch order, rings with bending stiffness apart from the others
        let (bent, flat): (Vec<_>, Vec<_>) =
            jobs.into_iter().partition(|(k, _)| rings[*k].s_b != 0.0);
        let mut groups = in_groups(flat);
        groups.extend(in_groups(bent));
        run_groups(groups, threads, |m| context.run_lanes(m), scalar)?
    } else if batch == 1 {
        jobs.into_iter().map(scalar).collect()
    } else {
        let pool = worker_pool(threads)?;
        pool.install(|| jobs.into_par_iter().map(scalar).collect())
    };

    let mut arrival_time = Vec::with_capacity(batch * n_sens);
    let mut front_speed = Vec::with_capacity(batch);
    let mut half_delay = Vec::with_capacity(batch);
    for (k, r) in results.into_iter().enumerate() {
        let s = r.map_err(|e| in_batch(e, k, batch))?;
        arrival_time.extend_from_slice(&s.arrival_time);
        front_speed.push(s.front_speed);
        half_delay.push(s.half_delay);
    }
    Ok(BatchOutput {
        plan,
        batch,
        data,
        ranges,
        arrival_time,
        front_speed,
        half_delay,
        stability_limit: limits,
    })
}

/// Run lane groups of (batch index, outputs) in parallel with `run_group`; a group that stops
/// with a diverged state is stepped ring by ring with `scalar`, which reports it as a single run
/// does. The results come back in batch order.
fn run_groups<'o>(
    groups: Vec<Vec<(usize, RingOut<'o>)>>,
    threads: Option<usize>,
    run_group: impl Fn(&mut [(usize, RingOut<'o>)]) -> std::result::Result<Vec<FrontSummary>, GroupStop>
        + Sync,
    scalar: impl Fn((usize, RingOut<'o>)) -> Result<FrontSummary> + Sync,
) -> Result<Vec<Result<FrontSummary>>> {
    let group = |mut members: Vec<(usize, RingOut<'o>)>| -> Vec<(usize, Result<FrontSummary>)> {
        let keys: Vec<usize> = members.iter().map(|(k, _)| *k).collect();
        let results: Vec<Result<FrontSummary>> = match run_group(&mut members) {
            Ok(summaries) => summaries.into_iter().map(Ok).collect(),
            Err(GroupStop::Cancelled) => members.iter().map(|_| Err(Error::Cancelled)).collect(),
            Err(GroupStop::Diverged) => members.into_iter().map(&scalar).collect(),
        };
        keys.into_iter().zip(results).collect()
    };
    let pool = worker_pool(threads)?;
    let mut keyed = pool.install(|| {
        groups
            .into_par_iter()
            .flat_map_iter(group)
            .collect::<Vec<_>>()
    });
    keyed.sort_by_key(|(k, _)| *k);
    Ok(keyed.into_iter().map(|(_, r)| r).collect())
}

/// The worker pool of `threads` threads (None: rayon's default, every core or RAYON_NUM_THREADS as
/// it was at the first call), built once per thread count and reused by every later batch.
fn worker_pool(threads: Option<usize>) -> Result<Arc<rayon::ThreadPool>> {
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let key = threads.unwrap_or(0);
    // a poisoned lock only means another caller panicked while inserting: the map is still whole
    let mut pools = POOLS
        .get_or_init(Mutex::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(pool) = pools.get(&key) {
        return Ok(Arc::clone(pool));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(key)
        .build()
        .map_err(|e| Error::InvalidParameter(format!("cannot start the worker threads: {e}")))?;
    let pool = Arc::new(pool);
    pools.insert(key, Arc::clone(&pool));
    Ok(pool)
}

/// Consecutive groups of [`LANES`] items (the last may be shorter), each its own small vector: a
/// linear pass (splitting the tail off again and again copied it each time, and every group kept
/// the capacity of the tail it was cut from, so memory grew with the square of the batch).
fn in_groups<T>(items: Vec<T>) -> Vec<Vec<T>> {
    let mut groups = Vec::with_capacity(items.len().div_ceil(LANES));
    let mut items = items.into_iter();
    loop {
        let group: Vec<T> = items.by_ref().take(LANES).collect();
        if group.is_empty() {
            return groups;
        }
        groups.push(group);
    }
}

/// Whether the lane kernel can run this batch: an explicit integrator, uniform rings and no
/// moving load.
fn lanes_apply(rings: &[Ring], excitations: &[Excitation], cfg: &RunConfig) -> bool {
    matches!(
        cfg.integrator,
        Integrator::Euler | Integrator::SymplecticEuler
    ) && rings.iter().all(|r| r.as_uniform().is_some())
        && excitations.iter().all(|e| e.moving_load().is_none())
}

/// What every group of a lane-kernel batch shares.
/// What the lane groups of a batch share (the lane kernel's and the modal kernel's).
pub(crate) struct LaneBatch<'r> {
    pub rings: &'r [Ring],
    pub excitations: &'r [Excitation],
    pub cfg: &'r RunConfig,
    pub plan: &'r Plan,
    pub control: &'r Control,
    pub isa: Isa,
}

impl LaneBatch<'_> {
    /// The batch index of each lane of a group (a short group repeats its last ring in the
    /// spare lanes, which record nothing) and the lanes' uniform parameters.
    pub fn lanes(&self, members: &[(usize, RingOut<'_>)]) -> ([usize; LANES], [Uniform; LANES]) {
        let m = members.len();
        let index: [usize; LANES] = std::array::from_fn(|l| members[l.min(m - 1)].0);
        let uniform = std::array::from_fn(|l| {
            self.rings[index[l]]
                .as_uniform()
                .expect("lane groups hold uniform rings")
        });
        (index, uniform)
    }

    /// The hammer's force at time t on each lane (element, N), or None.
    pub fn hammer_forces(&self, index: &[usize; LANES], t: f64) -> [Option<(usize, f64)>; LANES] {
        if let [shared] = self.excitations {
            [shared.hammer_force(t); LANES]
        } else {
            std::array::from_fn(|l| excitation_of(self.excitations, index[l]).hammer_force(t))
        }
    }

    /// Step up to [`LANES`] rings together, doing for each what [`run_ring`] does for one (same
    /// records, detector, health checks and progress), with the same arithmetic.
    fn run_lanes(
        &self,
        members: &mut [(usize, RingOut<'_>)],
    ) -> std::result::Result<Vec<FrontSummary>, GroupStop> {
        let (cfg, plan) = (self.cfg, self.plan);
        let m = members.len();
        let n = plan.n_elements;
        let dt = plan.dt;
        let (index, uniform) = self.lanes(members);
        let ring = |l: usize| &self.rings[index[l]];
        let excitation = |l: usize| excitation_of(self.excitations, index[l]);
        let coefficients = LaneCoefficients::new(&uniform);
        let mut state = LaneState::new(n);
        let mut bound = [0.0; LANES];
        let mut detectors: Vec<Option<FrontDetector>> = Vec::with_capacity(m);
        let (mut x0, mut v0) = (vec![0.0; n], vec![0.0; n]);
        for (l, bound_l) in bound.iter_mut().enumerate() {
            excitation(l).initial_state(ring(l), &mut x0, &mut v0);
            state.set_lane(l, &x0, &v0);
            *bound_l = growth_bound(ring(l), excitation(l), &x0, &v0, plan);
            if l < m {
                detectors.push(excitation(l).hit_element().map(|hit| {
                    FrontDetector::new(ring(l), hit, &plan.sensors, cfg.front_fraction)
                }));
            }
        }
        state.wrap();
        // rings that share the hit element (all of them, spare lanes too) share one detector on rows
        let hits: [Option<usize>; LANES] = std::array::from_fn(|l| excitation(l).hit_element());
        let mut shared_front = match hits[0] {
            Some(h) if hits.iter().all(|&x| x == Some(h)) => {
                detectors.clear();
                Some(LaneFrontDetector::new(
                    n,
                    h,
                    &plan.sensors,
                    cfg.front_fraction,
                ))
            }
            _ => None,
        };
        let symplectic = cfg.integrator == Integrator::SymplecticEuler;
        let record = cfg.record;
        let check_growth = !cfg.allow_unstable;
        let n_sens = plan.sensors.len();
        let record_every = cfg.record_every as u64;
        let snapshot_every = cfg.snapshot_every.map(|s| s as u64);
        let mut force = vec![vec![0.0; n]; LANES];
        let (mut rec, mut snap) = (0usize, 0usize);
        let mut since_control = 0u64;

        for k in 0..=plan.n_steps {
            let t = k as f64 * dt;
            let hammer = self.hammer_forces(&index, t);
            let recording = k % record_every == 0;
            if k < plan.n_steps || (recording && record.acceleration) {
                state.evaluate(&coefficients, self.isa);
            }
            if recording {
                let row = rec * n_sens;
                for (l, (_, out)) in members.iter_mut().enumerate() {
                    for (s, &e) in plan.sensors.iter().enumerate() {
                        if record.displacement {
                            out.displacement[row + s] = state.x(e)[l];
                        }
                        if record.velocity {
                            out.velocity[row + s] = state.v(e)[l];
                        }
                        if record.acceleration {
                            let f_e = match hammer[l] {
                                Some((i, value)) if i == e => value,
                                _ => 0.0,
                            };
                            out.acceleration[row + s] =
                                state.recorded_acceleration(&coefficients, l, e, f_e);
                        }
                    }
                }
                rec += 1;
            }
            if let Some(every) = snapshot_every {
                if k % every == 0 {
                    for (l, (_, out)) in members.iter_mut().enumerate() {
                        for (i, s) in out.snapshots[snap * n..(snap + 1) * n]
                            .iter_mut()
                            .enumerate()
                        {
                            *s = state.x(i)[l];
                        }
                        out.snapshot_load_angle[snap] = f64::NAN;
                    }
                    snap += 1;
                }
            }
            if let Some(d) = shared_front.as_mut() {
                d.update(t, dt, |i| state.x(i));
            }
            for (l, d) in detectors.iter_mut().enumerate() {
                if let Some(d) = d {
                    d.update(t, dt, |i| state.x(i)[l]);
                }
            }
            // a lane that goes wrong is rerun alone, which finds the step it went wrong at: the
            // group need not look as often
            if k % LANE_HEALTH_EVERY == 0 || k == plan.n_steps {
                let (big, finite) = state.health();
                if (0..m).any(|l| !finite[l] || (check_growth && big[l] > bound[l])) {
                    return Err(GroupStop::Diverged);
                }
            }
            if k == plan.n_steps {
                break;
            }
            for (l, h) in hammer.iter().enumerate() {
                if let Some((i, value)) = *h {
                    force[l][i] = value;
                }
            }
            let forces: [Option<&[f64]>; LANES] =
                std::array::from_fn(|l| hammer[l].map(|_| force[l].as_slice()));
            state.step(&coefficients, symplectic, dt, self.isa, &forces);
            for (l, h) in hammer.iter().enumerate() {
                if let Some((i, _)) = *h {
                    force[l][i] = 0.0;
                }
            }
            since_control += 1;
            if since_control == CONTROL_EVERY {
                self.control.add_steps(since_control * m as u64);
                since_control = 0;
                if self.control.is_cancelled() {
                    return Err(GroupStop::Cancelled);
                }
            }
        }
        self.control.add_steps(since_control * m as u64);
        if let Some(d) = shared_front {
            return Ok((0..m).map(|l| d.finish(ring(l), l)).collect());
        }
        Ok(detectors
            .into_iter()
            .enumerate()
            .map(|(l, d)| match d {
                Some(d) => d.finish(ring(l)),
                None => FrontSummary {
                    arrival_time: vec![f64::NAN; n_sens],
                    front_speed: f64::NAN,
                    half_delay: f64::NAN,
                },
            })
            .collect())
    }
}

/// Run one ring.
pub fn simulate(
    ring: &Ring,
    excitation: &Excitation,
    cfg: &RunConfig,
    control: &Control,
) -> Result<BatchOutput> {
    simulate_batch(
        std::slice::from_ref(ring),
        std::slice::from_ref(excitation),
        cfg,
        Some(1),
        control,
    )
}
