//! The moving-load lane loop: [`LANES`] uniform rings under moving loads (a force footprint or a
//! prescribed patch, docs/physics.md §6) stepped together by an explicit integrator.
//!
//! The ring's springs and dampers and the update are the hammer's lane kernel ([`LaneState`]):
//! steps without a recorded acceleration are its fused pass ([`fused_step`]), with a footprint's
//! f/m rows added in it, run back to back in one call of the instruction set ([`moving_steps`],
//! up to the next health check, snapshot or the end of a block of instants), the contact of each
//! step inside the same call and the sensors' rows kept as the hammer keeps them. The contact is
//! the scalar path's own formulas
//! (`rolling::road_at`, `patch_at`, `footprint_value`, their sines from [`crate::trig`]) evaluated
//! for the eight lanes at once (vectorised, a copy per instruction set) over the scalar path's
//! window round each lane's contact (`rolling::ContactWindow`), a superset of every element it can
//! touch, in its order: one sine and cosine at the window's first element, turned from one element
//! to the next. It enters the rows as f/m (a footprint) or as held elements after each step (a
//! patch). The roads and footprints depend on time only, so they
//! are computed `BLOCK` instants at a time. The arithmetic is the scalar path's ([`run_ring`] with
//! [`Forcing`]), so the results are bit-identical to it and to any grouping or thread count.
//!
//! [`run_ring`]: super::scalar::run_ring
//! [`Forcing`]: crate::forcing::Forcing

use super::health::growth_bound;
use super::lane_batch::{GroupStop, LaneBatch};
use super::output::{Cadence, RingOut};
use super::plan::excitation_of;
use crate::detector::FrontSummary;
use crate::integrator::Integrator;
use crate::lanes::{
    fused_step, isa_variants, keep_taps, Isa, LaneCoefficients, LaneState, Row, Taps, Vector, LANES,
};
use crate::ring::Ring;
use crate::rolling::{
    footprint_value, patch_at, road_at, turn, window_offset, ContactWindow, MovingLoad,
    RoadConstants, RoadState,
};
use crate::trig::sin_cos;

const _: () = assert!(LANES <= 8, "a window's held lanes are the bits of a u8");

/// Each lane's load as rows of its constants (`rolling::RoadConstants`, `FootprintConstants`,
/// `PatchConstants`, one row per field), and the window of elements the lanes evaluate.
struct Loads {
    start_angle: Row,
    omega_final: Row,
    ramp_angle: Row,
    speed_ramp: Row,
    inv_speed_ramp: Row,
    depth: Row,
    load_ramp: Row,
    inv_load_ramp: Row,
    depth_rate: Row,
    radius: Row,
    /// A footprint lane's half-angle h, F·Δθ/(2h) and 1/δ (1, 0, 1 elsewhere).
    half_angle: Row,
    peak: Row,
    inv_depth: Row,
    /// The wave of each lane's cosine along its window (π/h of a footprint, 1 of a patch) and its
    /// turn from one element to the next, (cos, sin) of wave·Δθ.
    wave: Row,
    turn_cos: Row,
    turn_sin: Row,
    /// Elements each lane's window reaches below the element under its road angle.
    reach: Row,
    is_footprint: [bool; LANES],
    is_patch: [bool; LANES],
    /// Elements of the ring, and their spacing in angle (and its reciprocal).
    n: usize,
    spacing: f64,
    inv_spacing: f64,
    /// Elements each lane evaluates round its contact: the widest of the lanes' windows, which
    /// holds every element the contact can touch (at full depth).
    width: usize,
}

/// The roads of the lanes at one instant: what the contacts read of [`RoadState`] as rows, and
/// each lane's window: its first element (a whole number, negative below element 0; `start`
/// wrapped into the ring), the reduced road angle and (cos, sin) of wave·ψ at the first element.
#[derive(Default)]
struct Roads {
    angle: Row,
    omega: Row,
    depth: Row,
    depth_rate: Row,
    first: Row,
    phi: Row,
    first_cos: Row,
    first_sin: Row,
    start: [usize; LANES],
}

isa_variants! {
    /// The roads of every lane at t_k = k·dt for k = first, first + 1, … ([`road_at`] lane by
    /// lane, vectorised), one per element of `out`, and their windows.
    fn roads_at(isa: Isa, g: &Loads, first: u64, dt: f64, out: &mut [Roads]) {
        for (k, out) in (first..).zip(out.iter_mut()) {
            let t = k as f64 * dt;
            // a ramp over on every lane: the same values without its sines
            let speed = (0..LANES).any(|l| t < g.speed_ramp[l]);
            let load = (0..LANES).any(|l| t < g.load_ramp[l]);
            match (speed, load, g.is_patch.iter().any(|&p| p)) {
                (true, true, true) => roads_of::<true, true, true>(g, t, out),
                (true, false, true) => roads_of::<true, false, true>(g, t, out),
                (false, true, true) => roads_of::<false, true, true>(g, t, out),
                (false, false, true) => roads_of::<false, false, true>(g, t, out),
                (true, true, false) => roads_of::<true, true, false>(g, t, out),
                (true, false, false) => roads_of::<true, false, false>(g, t, out),
                (false, true, false) => roads_of::<false, true, false>(g, t, out),
                (false, false, false) => roads_of::<false, false, false>(g, t, out),
            }
        }
    }
}

/// The body of [`roads_at`]. Without a patch lane (`PATCH` false) only what a footprint reads is
/// kept (the angle, the depth and the window), and the compiler leaves out the rest of
/// [`road_at`]'s work (the speed ramp's sine).
#[inline(always)]
fn roads_of<const SPEED_RAMPING: bool, const LOAD_RAMPING: bool, const PATCH: bool>(
    g: &Loads,
    t: f64,
    out: &mut Roads,
) {
    for l in 0..LANES {
        let k = RoadConstants {
            start_angle: g.start_angle[l],
            omega_final: g.omega_final[l],
            ramp_angle: g.ramp_angle[l],
            speed_ramp: g.speed_ramp[l],
            inv_speed_ramp: g.inv_speed_ramp[l],
            depth: g.depth[l],
            load_ramp: g.load_ramp[l],
            inv_load_ramp: g.inv_load_ramp[l],
            depth_rate: g.depth_rate[l],
        };
        let road = road_at::<SPEED_RAMPING, LOAD_RAMPING>(&k, t);
        out.angle[l] = road.angle;
        out.depth[l] = road.depth;
        if PATCH {
            out.omega[l] = road.omega;
            out.depth_rate[l] = road.depth_rate;
        }
        // `ContactWindow::start` and the first element's cosine, `FootprintConstants::first`
        // or `PatchConstants::first`
        let window = ContactWindow {
            spacing: g.spacing,
            inv_spacing: g.inv_spacing,
            reach: g.reach[l],
            width: g.width,
        };
        let (first, phi) = window.start(road.angle);
        let (s, c) = sin_cos(g.wave[l] * window.offset(first, phi, 0.0));
        out.first[l] = first;
        out.phi[l] = phi;
        out.first_cos[l] = c;
        out.first_sin[l] = s;
    }
    for (start, &first) in out.start.iter_mut().zip(&out.first) {
        *start = (first as i64).rem_euclid(g.n as i64) as usize;
    }
}

/// What a patch gives its window's elements: per position, each lane's (x, v) and whether it is
/// held. Position j of lane l is element `start[l] + j` (less n past the ring's end), in a
/// footprint's window too.
struct Window {
    x: Vec<Row>,
    v: Vec<Row>,
    /// The patch lanes whose element is inside its patch (held): bit l for lane l.
    held: Vec<u8>,
}

impl Window {
    fn new(width: usize) -> Window {
        Window {
            x: vec![[0.0; LANES]; width],
            v: vec![[0.0; LANES]; width],
            held: vec![0; width],
        }
    }
}

/// Steps whose roads and footprints are computed together: none depends on the ring's state, and
/// in a block the instants' sines and divisions overlap instead of waiting on one another.
const BLOCK: usize = 16;

/// The roads and footprints of the instants t_k, …, t_{k+len−1}.
struct Block {
    first: u64,
    len: usize,
    roads: Vec<Roads>,
    /// Each instant's footprint f/m, per position of the window.
    forces: Vec<Vec<Row>>,
}

impl Block {
    fn new(width: usize) -> Block {
        Block {
            first: 0,
            len: 0,
            roads: (0..BLOCK).map(|_| Roads::default()).collect(),
            forces: vec![vec![[0.0; LANES]; width]; BLOCK],
        }
    }

    /// Where instant k is in the block, after computing the block from k (to instant `last` at
    /// most) when k is not in it.
    fn at(&mut self, isa: Isa, g: &Loads, k: u64, last: u64, dt: f64, mass: &Row) -> usize {
        if !(self.first..self.first + self.len as u64).contains(&k) {
            self.first = k;
            self.len = (last - k + 1).min(BLOCK as u64) as usize;
            let (roads, forces) = (&mut self.roads[..self.len], &mut self.forces[..self.len]);
            roads_at(isa, g, k, dt, roads);
            if g.is_footprint.iter().any(|&f| f) {
                footprints(isa, g, roads, mass, forces);
            }
        }
        (k - self.first) as usize
    }
}

/// Element `start + j` of a ring of n elements (start < n, j < n).
#[inline(always)]
fn element(n: usize, start: usize, j: usize) -> usize {
    let i = start + j;
    if i >= n {
        i - n
    } else {
        i
    }
}

isa_variants! {
    /// The footprint's f/m in every lane's window (`FootprintConstants::force`, vectorised over
    /// lanes, the cosine turned from one element to the next), for each instant's roads.
    fn footprints(isa: Isa, g: &Loads, roads: &[Roads], mass: &Row, forces: &mut [Vec<Row>]) {
        for (roads, force) in roads.iter().zip(forces.iter_mut()) {
            let peak: Row = std::array::from_fn(|l| g.peak[l] * (roads.depth[l] * g.inv_depth[l]));
            let (mut c, mut s) = (roads.first_cos, roads.first_sin);
            for (j, fm) in force.iter_mut().enumerate() {
                for l in 0..LANES {
                    let psi = window_offset(g.spacing, roads.first[l], roads.phi[l], j as f64);
                    let f = footprint_value(g.half_angle[l], peak[l], psi, c[l]);
                    fm[l] = f / mass[l];
                    (c[l], s[l]) = turn((c[l], s[l]), (g.turn_cos[l], g.turn_sin[l]));
                }
            }
        }
    }
}

isa_variants! {
    /// The patch's (x, v) in every lane's window ([`patches_body`]).
    fn patches(isa: Isa, g: &Loads, roads: &Roads, w: &mut Window) {
        patches_body(g, roads, w)
    }
}

/// The patch's (x, v) in every lane's window ([`patch_at`], vectorised over lanes, (cos ψ, sin ψ)
/// turned from one element to the next), and which of its elements are held.
#[inline(always)]
fn patches_body(g: &Loads, roads: &Roads, w: &mut Window) {
    let (mut c, mut s) = (roads.first_cos, roads.first_sin);
    for j in 0..w.x.len() {
        // in rows first, a row at a time after: the lanes' arithmetic stays in vectors
        let (mut x, mut v, mut held) = ([0.0; LANES], [0.0; LANES], [false; LANES]);
        for l in 0..LANES {
            let road = RoadState {
                angle: roads.angle[l],
                omega: roads.omega[l],
                depth: roads.depth[l],
                depth_rate: roads.depth_rate[l],
                sin_angle: 0.0,
                cos_angle: 0.0,
            };
            let inside;
            (x[l], v[l], inside) = patch_at(g.radius[l], &road, (c[l], s[l]));
            held[l] = inside & g.is_patch[l];
            (c[l], s[l]) = turn((c[l], s[l]), (g.turn_cos[l], g.turn_sin[l]));
        }
        w.x[j] = x;
        w.v[j] = v;
        w.held[j] = (0..LANES).fold(0, |mask, l| mask | (u8::from(held[l]) << l));
    }
}

/// Hold each patch lane's elements inside its patch, in the rows `x` and `v` of a wrapped state
/// (ghost rows included, row i + 2 is element i): a held element of the ring's first or last two
/// is written into its ghost row too, which leaves the rows wrapped.
#[inline(always)]
fn hold(x: &mut [Row], v: &mut [Row], roads: &Roads, w: &Window) {
    let n = x.len() - 4;
    for (j, &held) in w.held.iter().enumerate() {
        let mut lanes = held;
        while lanes != 0 {
            let l = lanes.trailing_zeros() as usize;
            lanes &= lanes - 1;
            let i = element(n, roads.start[l], j);
            let (xi, vi) = (w.x[j][l], w.v[j][l]);
            x[i + 2][l] = xi;
            v[i + 2][l] = vi;
            // the ghost rows: row i + n + 2 of elements 0 and 1, row i + 2 − n of n − 2 and n − 1
            // (both for element 1 of a ring of three)
            if i < 2 {
                x[i + n + 2][l] = xi;
                v[i + n + 2][l] = vi;
            }
            if i + 2 >= n {
                x[i + 2 - n][l] = xi;
                v[i + 2 - n][l] = vi;
            }
        }
    }
}

/// The f/m rows of the footprints: f/m where a lane is forced, −0.0 (adds nothing) where it is not.
/// What they hold depends only on the last [`ForceRows::set`], so the loop keeps two and writes
/// the next step's into the one the step does not read.
struct ForceRows {
    rows: Vec<Row>,
    /// Each lane's value away from its footprint: +0.0 when forced (the scalar path adds f_i/m_i = 0
    /// to every element), −0.0 when not.
    zero: Row,
    /// Where each lane's last footprint was written (its window's start).
    last: [usize; LANES],
}

impl ForceRows {
    fn new(n: usize) -> ForceRows {
        ForceRows {
            rows: vec![[-0.0; LANES]; n],
            zero: [-0.0; LANES],
            last: [0; LANES],
        }
    }

    /// Of the two buffers, the one step k reads (the rows of t_k) and the one its step writes the
    /// rows of t_{k+1} into.
    fn of_step(buffers: &mut [ForceRows; 2], k: u64) -> (&ForceRows, &mut ForceRows) {
        let [even, odd] = buffers;
        if k.is_multiple_of(2) {
            (&*even, odd)
        } else {
            (&*odd, even)
        }
    }

    /// Clear the last footprints, write these (a lane is forced when any force is not zero, as
    /// in the scalar path; a force of −0.0 stays −0.0).
    // (a call from the block of steps, the code of before the blocks: inlined into the block,
    // the footprint ran no faster, docs/performance.md)
    #[inline(never)]
    fn set(&mut self, g: &Loads, roads: &Roads, force: &[Row]) {
        let n = self.rows.len();
        for l in (0..LANES).filter(|&l| g.is_footprint[l]) {
            let forced = force.iter().any(|fm| fm[l] != 0.0);
            let zero: f64 = if forced { 0.0 } else { -0.0 };
            if zero.to_bits() != self.zero[l].to_bits() {
                self.zero[l] = zero;
                self.rows.iter_mut().for_each(|r| r[l] = zero);
            } else if forced && self.last[l] != roads.start[l] {
                // (unforced twice, nothing was written; forced at the same start, the new values
                // overwrite the last ones)
                for j in 0..force.len() {
                    self.rows[element(n, self.last[l], j)][l] = zero;
                }
            }
            if forced {
                for (j, fm) in force.iter().enumerate() {
                    self.rows[element(n, roads.start[l], j)][l] = fm[l];
                }
            }
        }
        self.last = roads.start;
    }
}

/// What a block of fused steps reads and writes besides the ring: the group's loads, the block's
/// roads and footprints, the footprints' two buffers of rows and the patch's window.
struct Contact<'a> {
    g: &'a Loads,
    block: &'a Block,
    force_rows: &'a mut [ForceRows; 2],
    held: &'a mut Window,
}

/// A block of fused steps: `steps` steps of `dt` from step `from` (the state at t_from), the rows
/// of `taps` kept after each into `kept` as [`LaneState::advance_steps`] keeps them.
struct StepBlock<'t, 'k> {
    dt: f64,
    from: u64,
    steps: usize,
    taps: Taps<'t>,
    kept: &'k mut [Row],
}

isa_variants! {
    /// A block of fused steps under the contact, back to back in one call of the instruction
    /// set: for each step, the footprints' rows of the next instant written into the buffer the
    /// step does not read, the fused pass (the rows of the instant added), the patches of the
    /// next instant held, the taps kept. The contact's block holds the instants from + 1..=from +
    /// steps.
    fn moving_steps<V, P>(isa: Isa, c: &LaneCoefficients, symplectic: bool, state: &mut LaneState, contact: Contact<'_>, run: StepBlock<'_, '_>) {
        let footprint = contact.g.is_footprint.iter().any(|&f| f);
        let patch = contact.g.is_patch.iter().any(|&p| p);
        match (footprint, patch) {
            (true, true) => moving_steps_of::<P, true, true>(c, symplectic, state, contact, run),
            (true, false) => moving_steps_of::<P, true, false>(c, symplectic, state, contact, run),
            (false, true) => moving_steps_of::<P, false, true>(c, symplectic, state, contact, run),
            (false, false) => moving_steps_of::<P, false, false>(c, symplectic, state, contact, run),
        }
    }
}

/// [`moving_steps`] for one kind of contact: the ring's kind and the integrator picked.
#[inline(always)]
fn moving_steps_of<P: Vector, const FOOTPRINT: bool, const PATCH: bool>(
    c: &LaneCoefficients,
    symplectic: bool,
    state: &mut LaneState,
    contact: Contact<'_>,
    run: StepBlock<'_, '_>,
) {
    match (c.bending, symplectic) {
        (false, true) => {
            moving_steps_body::<P, FOOTPRINT, PATCH, false, true>(c, state, contact, run)
        }
        (true, true) => {
            moving_steps_body::<P, FOOTPRINT, PATCH, true, true>(c, state, contact, run)
        }
        (false, false) => {
            moving_steps_body::<P, FOOTPRINT, PATCH, false, false>(c, state, contact, run)
        }
        (true, false) => {
            moving_steps_body::<P, FOOTPRINT, PATCH, true, false>(c, state, contact, run)
        }
    }
}

/// The body of [`moving_steps`].
#[inline(always)]
fn moving_steps_body<
    P: Vector,
    const FOOTPRINT: bool,
    const PATCH: bool,
    const BENDING: bool,
    const SYMPLECTIC: bool,
>(
    c: &LaneCoefficients,
    state: &mut LaneState,
    contact: Contact<'_>,
    run: StepBlock<'_, '_>,
) {
    let StepBlock {
        dt,
        from: k,
        steps,
        taps,
        kept,
    } = run;
    let Contact {
        g,
        block,
        force_rows,
        held,
    } = contact;
    let (x, v) = state.rows_mut();
    let n = x.len() - 4;
    assert!(
        force_rows.iter().all(|f| f.rows.len() == n),
        "a row per element"
    );
    let width = taps.len();
    for j in 0..steps {
        let step = k + j as u64;
        // the instant t_{step+1} in the block
        let b = (step + 1 - block.first) as usize;
        let roads = &block.roads[b];
        let (rows, next) = ForceRows::of_step(force_rows, step);
        if FOOTPRINT {
            next.set(g, roads, &block.forces[b]);
        }
        fused_step::<P, BENDING, SYMPLECTIC, FOOTPRINT>(c, dt, x, v, &rows.rows);
        if PATCH {
            patches_body(g, roads, held);
            hold(x, v, roads, held);
        }
        if width > 0 {
            keep_taps(taps, x, v, &mut kept[j * width..(j + 1) * width]);
        }
    }
}

impl LaneBatch<'_> {
    /// Step up to [`LANES`] rings under moving loads together, doing for each what [`run_ring`]
    /// does for one (same records, health checks and progress), with the same arithmetic.
    ///
    /// [`run_ring`]: super::scalar::run_ring
    pub(super) fn run_moving_lanes(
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
        let load: [MovingLoad; LANES] = std::array::from_fn(|l| {
            *excitation(l)
                .moving_load()
                .expect("moving-load groups hold moving loads")
        });
        let g = loads(&load, &std::array::from_fn(ring));
        let coefficients = LaneCoefficients::new(&uniform);
        let mut state = LaneState::new(n);
        let mut bound = [0.0; LANES];
        let (x0, v0) = (vec![0.0; n], vec![0.0; n]);
        for (l, bound_l) in bound.iter_mut().enumerate() {
            // a moving load starts from rest
            *bound_l = growth_bound(ring(l), excitation(l), &x0, &v0, plan);
        }
        let symplectic = cfg.integrator == Integrator::SymplecticEuler;
        let footprint = g.is_footprint.iter().any(|&f| f);
        let patch = g.is_patch.iter().any(|&p| p);
        let record = cfg.record;
        let n_sens = plan.sensors.len();
        let mut records = Cadence::new(cfg.record_every);
        let mut snapshots = cfg.snapshot_every.map(Cadence::new);
        let mut block = Block::new(g.width);
        // two buffers: step k reads one while step k + 1's rows are written into the other
        let mut force_rows = [ForceRows::new(n), ForceRows::new(n)];
        let (mut rec, mut snap) = (0usize, 0usize);
        let mut since_control = 0u64;
        let isa = self.isa;
        let last = plan.n_steps;
        let mass = coefficients.mass;

        // the patches one instant at a time, just before they are held (in a block of instants
        // they took twice as long)
        let mut held = Window::new(g.width);
        let hold_at = |state: &mut LaneState, roads: &Roads, held: &mut Window| {
            patches(isa, &g, roads, held);
            let (x, v) = state.rows_mut();
            hold(x, v, roads, held);
        };
        // what a record holds besides the sensors: each lane's load angle (no contact force)
        let record_load = |members: &mut [(usize, RingOut<'_>)], rec: usize, roads: &Roads| {
            for (l, (_, out)) in members.iter_mut().enumerate() {
                if let Some(angle) = out.load_angle.get_mut(rec) {
                    *angle = roads.angle[l];
                }
                if let Some(force) = out.contact_force.get_mut(rec) {
                    *force = f64::NAN;
                }
            }
        };
        let b = block.at(isa, &g, 0, last, dt, &mass);
        if patch {
            hold_at(&mut state, &block.roads[b], &mut held);
        }
        if footprint {
            force_rows[0].set(&g, &block.roads[b], &block.forces[b]);
        }
        // the sensors' rows a block of fused steps keeps, and the kept rows
        let tap_x: &[usize] = if record.displacement {
            &plan.sensors
        } else {
            &[]
        };
        let tap_v: &[usize] = if record.velocity { &plan.sensors } else { &[] };
        let taps = Taps { x: tap_x, v: tap_v };
        let mut kept = vec![[0.0; LANES]; BLOCK * taps.len()];
        let mut k = 0;
        loop {
            let recording = records.due();
            // a step without a recorded acceleration is one fused pass (the footprints' f/m
            // added in it); the accelerations are kept only where they are recorded
            let fused = !(recording && record.acceleration);
            let b = block.at(isa, &g, k, last, dt, &mass);
            let roads = &block.roads[b];
            if !fused {
                state.evaluate(&coefficients, isa);
                if footprint {
                    // the footprint's rows of t_k, written in the step before
                    state.add_accelerations(&ForceRows::of_step(&mut force_rows, k).0.rows, isa);
                }
            }
            if recording {
                // + 0.0 as the scalar path's record
                self.record_sensors(members, rec, &state, |l, e| state.a(e)[l] + 0.0);
                record_load(members, rec, roads);
                rec += 1;
            }
            if snapshots.as_mut().is_some_and(Cadence::due) {
                self.record_snapshot(members, snap, &state, |l| roads.angle[l]);
                snap += 1;
            }
            if self.diverged(k, &state, m, &bound) {
                return Err(GroupStop::Diverged);
            }
            if k == plan.n_steps {
                break;
            }
            let b = block.at(isa, &g, k + 1, last, dt, &mass);
            if !fused {
                // the footprint's rows of t_{k+1} into the buffer the step does not read
                let (_, next) = ForceRows::of_step(&mut force_rows, k);
                if footprint {
                    next.set(&g, &block.roads[b], &block.forces[b]);
                }
                state.step(&coefficients, symplectic, dt, isa, &[None; LANES]);
                if patch {
                    hold_at(&mut state, &block.roads[b], &mut held);
                }
                self.progress(&mut since_control, m)?;
                k += 1;
                continue;
            }
            // fused steps back to back in one call, up to the next health check, snapshot, the
            // end and the block's last instant (one at a time while accelerations are recorded);
            // the states between are not checked and have no snapshot, their records come from
            // the kept rows
            let steps = if record.acceleration {
                1
            } else {
                let in_block = (block.len - b) as u64;
                self.steps_to_next_check(k, snapshots.as_ref())
                    .min(in_block)
            };
            let contact = Contact {
                g: &g,
                block: &block,
                force_rows: &mut force_rows,
                held: &mut held,
            };
            let steps_n = steps as usize;
            let run = StepBlock {
                dt,
                from: k,
                steps: steps_n,
                taps,
                kept: &mut kept,
            };
            moving_steps(isa, &coefficients, symplectic, &mut state, contact, run);
            // the states k + 1..k + steps − 1 (k + steps is the state itself, seen above next)
            if let Some(c) = snapshots.as_mut() {
                c.pass_quiet(steps_n - 1);
            }
            let width = taps.len();
            for j in (1..steps_n).filter(|_| records.due()) {
                let kept = &kept[(j - 1) * width..j * width];
                let (x, v) = kept.split_at(tap_x.len());
                self.record_kept(members, rec, x, v);
                record_load(members, rec, &block.roads[b + j - 1]);
                rec += 1;
            }
            for _ in 0..steps {
                self.progress(&mut since_control, m)?;
            }
            k += steps;
        }
        self.control.add_steps(since_control * m as u64);
        Ok((0..m).map(|_| FrontSummary::none(n_sens)).collect())
    }
}

/// The rows of a group's loads and the window's width.
fn loads(load: &[MovingLoad; LANES], ring: &[&Ring; LANES]) -> Loads {
    let n = ring[0].n();
    let road: [RoadConstants; LANES] =
        std::array::from_fn(|l| load[l].road_constants(ring[l].radius()));
    let footprint = load.map(|load| load.footprint_constants(n));
    let patch: [_; LANES] = std::array::from_fn(|l| load[l].patch_constants(ring[l]));
    let window: [ContactWindow; LANES] = std::array::from_fn(|l| match (footprint[l], patch[l]) {
        (Some(f), _) => f.window,
        (_, Some(p)) => p.window,
        _ => ContactWindow::new(n, 0.0),
    });
    let row = |f: &dyn Fn(usize) -> f64| -> Row { std::array::from_fn(f) };
    let (wave, turn): (Row, [(f64, f64); LANES]) = {
        let pairs: [(f64, (f64, f64)); LANES] =
            std::array::from_fn(|l| match (footprint[l], patch[l]) {
                (Some(f), _) => (f.wave, f.turn),
                (_, Some(p)) => (1.0, p.turn),
                _ => (1.0, (1.0, 0.0)),
            });
        (pairs.map(|p| p.0), pairs.map(|p| p.1))
    };
    Loads {
        start_angle: row(&|l| road[l].start_angle),
        omega_final: row(&|l| road[l].omega_final),
        ramp_angle: row(&|l| road[l].ramp_angle),
        speed_ramp: row(&|l| road[l].speed_ramp),
        inv_speed_ramp: row(&|l| road[l].inv_speed_ramp),
        depth: row(&|l| road[l].depth),
        load_ramp: row(&|l| road[l].load_ramp),
        inv_load_ramp: row(&|l| road[l].inv_load_ramp),
        depth_rate: row(&|l| road[l].depth_rate),
        radius: row(&|l| ring[l].radius()),
        half_angle: row(&|l| footprint[l].map_or(1.0, |f| f.half_angle)),
        peak: row(&|l| footprint[l].map_or(0.0, |f| f.peak)),
        inv_depth: row(&|l| footprint[l].map_or(1.0, |f| f.inv_depth)),
        wave,
        turn_cos: turn.map(|t| t.0),
        turn_sin: turn.map(|t| t.1),
        reach: row(&|l| window[l].reach),
        is_footprint: footprint.map(|f| f.is_some()),
        is_patch: patch.map(|p| p.is_some()),
        n,
        spacing: window[0].spacing,
        inv_spacing: window[0].inv_spacing,
        width: window.iter().map(|w| w.width).max().unwrap_or(0),
    }
}
