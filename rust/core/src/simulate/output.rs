//! What a batch produces: its time series in one buffer, and each ring's share of it.

use super::config::RunConfig;
use super::plan::Plan;
use crate::error::{Error, Result};
use crate::excitation::Excitation;
use crate::rolling::Contact;
use std::ops::Range;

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
    /// Where the series lies in [`Series::ALL`].
    fn index(self) -> usize {
        Series::ALL
            .iter()
            .position(|&x| x == self)
            .expect("Series::ALL lists every series")
    }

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
/// The time series lie in one buffer (see [`Series`]).
// NOTE: one allocation, not one per series: the allocator keeps a block this size for the next run
// of the same size rather than handing it back to the system and faulting it in again.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchOutput {
    pub plan: Plan,
    pub batch: usize,
    pub(super) data: Vec<f64>,
    pub(super) ranges: [Range<usize>; 9],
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
        &self.data[self.ranges[s.index()].clone()]
    }

    /// The buffer and where each series lies in it (in the order of [`Series::ALL`]), to hand
    /// the memory on without a copy.
    pub fn into_buffer(self) -> (Vec<f64>, [Range<usize>; 9]) {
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

/// `len` zeros, or [`Error::TooLarge`] when they cannot be had. Asked of the allocator as zeroed
/// memory, which for a large batch is fresh pages that are zero already: nothing is written until
/// the loops write their records (filling 0.0 first was a pass over the whole output, about 2 % of
/// a hammer batch's time).
fn try_zeros(len: usize) -> Result<Vec<f64>> {
    let too_large = || Error::TooLarge {
        bytes: 8 * len as u128,
        available: crate::memory::available_bytes().unwrap_or(0),
    };
    if len == 0 {
        return Ok(Vec::new());
    }
    let layout = std::alloc::Layout::array::<f64>(len).map_err(|_| too_large())?;
    // SAFETY: the layout's size is not zero (len > 0)
    let zeros = unsafe { std::alloc::alloc_zeroed(layout) }.cast::<f64>();
    if zeros.is_null() {
        return Err(too_large());
    }
    // SAFETY: allocated by the global allocator with the layout of `len` f64 (its size and
    // alignment), all of it initialised (all-zero bits are 0.0), owned by nothing else
    Ok(unsafe { Vec::from_raw_parts(zeros, len, len) })
}

/// When a record (or a snapshot) falls due: at step 0 and every `every` steps after. Asked once
/// per step, in step order; it counts down, so the loop divides nothing.
pub(super) struct Cadence {
    every: usize,
    left: usize,
}

impl Cadence {
    pub(super) fn new(every: usize) -> Cadence {
        Cadence { every, left: 0 }
    }

    /// Whether this step is due; moves on to the next step.
    pub(super) fn due(&mut self) -> bool {
        let due = self.left == 0;
        if due {
            self.left = self.every;
        }
        self.left -= 1;
        due
    }

    /// How many of the steps after the one last asked about are certainly not due.
    pub(super) fn quiet_steps(&self) -> usize {
        self.left
    }

    /// Move on over `steps` steps that are not due (at most [`Cadence::quiet_steps`]).
    pub(super) fn pass_quiet(&mut self, steps: usize) {
        assert!(steps <= self.left, "a quiet stretch has no due step");
        self.left -= steps;
    }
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

/// The zeroed buffer of a batch's time series, its record and snapshot times written, and where
/// each series lies in it (in the order of [`Series::ALL`]; the two time axes are the batch's).
pub(super) fn allocate(
    plan: &Plan,
    cfg: &RunConfig,
    excitations: &[Excitation],
    batch: usize,
) -> Result<(Vec<f64>, [Range<usize>; 9])> {
    let rec_len = plan.n_records * plan.sensors.len();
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
    for (r, tr) in data[ranges[Series::T.index()].clone()]
        .iter_mut()
        .enumerate()
    {
        *tr = (r * cfg.record_every) as f64 * plan.dt;
    }
    for (r, ts) in data[ranges[Series::SnapshotT.index()].clone()]
        .iter_mut()
        .enumerate()
    {
        *ts = (r * cfg.snapshot_every.unwrap_or(1)) as f64 * plan.dt;
    }
    Ok((data, ranges))
}

/// Each ring's share of the buffer [`allocate`] made for a batch of `batch` rings.
pub(super) fn ring_outs<'o>(
    data: &'o mut [f64],
    ranges: &[Range<usize>; 9],
    batch: usize,
) -> Vec<RingOut<'o>> {
    let mut rest = data;
    let [_, mut d, mut v, mut a, _, mut s, mut la, mut sla, mut cf] = ranges.clone().map(|r| {
        let (part, tail) = std::mem::take(&mut rest).split_at_mut(r.len());
        rest = tail;
        part
    });
    let share = |part: &[f64]| part.len() / batch;
    let (d_len, v_len, a_len) = (share(d), share(v), share(a));
    let (snap_len, la_len, sla_len, cf_len) = (share(s), share(la), share(sla), share(cf));
    let mut outs: Vec<RingOut<'_>> = Vec::with_capacity(batch);
    for _ in 0..batch {
        let (d0, d1) = d.split_at_mut(d_len);
        let (v0, v1) = v.split_at_mut(v_len);
        let (a0, a1) = a.split_at_mut(a_len);
        let (s0, s1) = s.split_at_mut(snap_len);
        let (la0, la1) = la.split_at_mut(la_len);
        let (sla0, sla1) = sla.split_at_mut(sla_len);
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
    outs
}
