//! Time-stepped runs of one ring or a batch of rings: plan, check, allocate, step, record, detect.
//!
//! The stages, one file each: `config` (how to run), `plan` (the checked run, which kernel can
//! run it, its memory and work), `output` (the batch's buffer and each ring's share),
//! `health` (the growth bound, the checks and how often loops look), the stepping loops
//! `scalar` (one ring alone), `lanes` (explicit integrators on lane groups), `moving_lanes`
//! (the same under moving loads: footprints and prescribed patches) and `modal_lanes` (`exact`
//! on lane groups), with `lane_batch` what the two lane kernels share.
//! This file is the entry and the dispatch: which loop runs which rings, on which threads.

mod config;
pub(crate) mod health;
mod lane_batch;
mod lanes;
mod modal_lanes;
mod moving_lanes;
mod output;
mod plan;
mod scalar;

pub use config::{Kernel, Quantity, Record, RunConfig};
pub use output::{BatchOutput, Series};
pub use plan::{estimate_bytes, prepare, work, Plan};

use crate::control::Control;
use crate::detector::FrontSummary;
use crate::error::{Error, Result};
use crate::excitation::Excitation;
use crate::lanes::{Isa, LANES};
use crate::memory::check_fits;
use crate::ring::Ring;
use lane_batch::{GroupStop, LaneBatch};
use output::RingOut;
use plan::{excitation_of, in_batch, lanes_apply, modal_applies, LaneLoop};
use rayon::prelude::*;
use scalar::run_ring;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Run every ring of a batch with one excitation and one configuration, in parallel over rings.
/// Results are bit-identical for any number of threads: each ring is stepped by one thread alone.
pub fn simulate_batch(
    rings: &[Ring],
    excitations: &[Excitation],
    cfg: &RunConfig,
    threads: Option<usize>,
    control: &Control,
) -> Result<BatchOutput> {
    PreparedBatch::new(rings, excitations, cfg)?.run(threads, control)
}

/// A batch checked and planned ([`prepare`]) and not yet run: a caller that needs the plan before
/// the run (the binding, for the progress total) asks for it here, and the checks and stability
/// limits are not found a second time when the batch runs.
pub struct PreparedBatch<'a> {
    rings: &'a [Ring],
    excitations: &'a [Excitation],
    cfg: &'a RunConfig,
    plan: Plan,
    limits: Vec<f64>,
}

impl<'a> PreparedBatch<'a> {
    /// Check and plan the batch: the errors [`simulate_batch`] gives before it steps.
    pub fn new(
        rings: &'a [Ring],
        excitations: &'a [Excitation],
        cfg: &'a RunConfig,
    ) -> Result<PreparedBatch<'a>> {
        let (plan, limits) = prepare(rings, excitations, cfg)?;
        Ok(PreparedBatch {
            rings,
            excitations,
            cfg,
            plan,
            limits,
        })
    }

    /// The run's plan.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Run the batch ([`simulate_batch`]).
    pub fn run(self, threads: Option<usize>, control: &Control) -> Result<BatchOutput> {
        let PreparedBatch {
            rings,
            excitations,
            cfg,
            plan,
            limits,
        } = self;
        run_prepared(rings, excitations, cfg, plan, limits, threads, control)
    }
}

fn run_prepared(
    rings: &[Ring],
    excitations: &[Excitation],
    cfg: &RunConfig,
    plan: Plan,
    limits: Vec<f64>,
    threads: Option<usize>,
    control: &Control,
) -> Result<BatchOutput> {
    let batch = rings.len();
    // each ring's uniformity, found once (a comparison of every element's parameters)
    let uniforms: Vec<_> = rings.iter().map(Ring::as_uniform).collect();
    let uniform = uniforms.iter().all(Option::is_some);
    check_fits(estimate_bytes(
        &plan,
        batch,
        cfg.integrator,
        uniform,
        cfg.record,
    ))?;
    let n_sens = plan.sensors.len();
    let (mut data, ranges) = output::allocate(&plan, cfg, excitations, batch)?;
    let outs = output::ring_outs(&mut data, &ranges, batch);

    let wanted = |applies: bool| match cfg.kernel {
        Kernel::Scalar => false,
        Kernel::Lanes => applies,
        Kernel::Auto => batch >= LANES / 2 && applies,
    };
    let lane_loop = lanes_apply(uniform, excitations, cfg);
    let lanes = wanted(lane_loop.is_some());
    // `exact` on uniform rings: the modal kernel for any batch size (continuous front detection
    // needs it)
    let modal = cfg.kernel != Kernel::Scalar && modal_applies(uniform, excitations, cfg);
    let scalar = |(k, mut out): (usize, RingOut<'_>)| {
        let e = excitation_of(excitations, k);
        run_ring(&rings[k], e, cfg, &plan, limits[k], &mut out, control)
    };
    let jobs: Vec<_> = outs.into_iter().enumerate().collect();
    let context = LaneBatch {
        rings,
        uniforms: &uniforms,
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
        let run_group = |m: &mut [(usize, RingOut<'_>)]| match lane_loop {
            Some(LaneLoop::MovingLoad) => context.run_moving_lanes(m),
            _ => context.run_lanes(m),
        };
        run_groups(groups, threads, run_group, scalar)?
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

/// Consecutive groups of [`LANES`] items (the last may be shorter), each its own small vector.
// NOTE: one pass taking LANES at a time: splitting the tail off would copy it per group, and each
// group would keep the tail's capacity (memory quadratic in the batch).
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
