//! The moving-load lane loop against the straightforward path: the same bits for every output,
//! every contact the lanes run (footprint, prescribed patch, both in one batch), ramps of depth and
//! speed, any grouping and thread count, with and without recorded accelerations (steps in two
//! passes or fused, in blocks cut by records, snapshots and health checks), patches across the
//! ring's first element.

mod common;

use common::rings;
use tyre_ring_core::lanes::Isa;
use tyre_ring_core::rolling::{Contact, MovingLoad};
use tyre_ring_core::simulate::{Kernel, Series};
use tyre_ring_core::{simulate_batch, Control, Excitation, Integrator, RunConfig};

fn cfg(integrator: Integrator, dt: f64, kernel: Kernel) -> RunConfig {
    RunConfig {
        duration: 400.0 * dt,
        dt: Some(dt),
        integrator,
        sensors: Some(vec![0, 3, 11]),
        record_every: 3,
        snapshot_every: Some(41),
        kernel,
        ..RunConfig::default()
    }
}

fn load(speed: f64, contact: Contact, ramps: (f64, f64)) -> Excitation {
    load_from(0.4, speed, contact, ramps)
}

fn load_from(start_angle: f64, speed: f64, contact: Contact, ramps: (f64, f64)) -> Excitation {
    Excitation::MovingLoad(MovingLoad {
        speed,
        depth: 0.005,
        start_angle,
        load_ramp: ramps.0,
        speed_ramp: ramps.1,
        contact,
    })
}

const FOOTPRINT: Contact = Contact::Force {
    force: 800.0,
    half_angle: 0.35,
};

/// The batches of the test: one load for all, one per tyre (speeds, contacts and ramps differing).
fn batches(batch: usize, dt: f64) -> Vec<(&'static str, Vec<Excitation>)> {
    let ramps = (60.0 * dt, 150.0 * dt);
    let each = |contact: &dyn Fn(usize) -> Contact| -> Vec<Excitation> {
        (0..batch)
            .map(|k| {
                let ramps = if k % 2 == 0 { ramps } else { (0.0, 0.0) };
                load(40.0 + 7.0 * k as f64, contact(k), ramps)
            })
            .collect()
    };
    vec![
        ("one footprint", vec![load(60.0, FOOTPRINT, ramps)]),
        ("one patch", vec![load(60.0, Contact::Prescribed, ramps)]),
        ("footprints", each(&|_| FOOTPRINT)),
        ("patches", each(&|_| Contact::Prescribed)),
        // across element 0: the held elements of the ring's ends and their ghost rows
        (
            "patches across element 0",
            (0..batch)
                .map(|k| load_from(6.0, 60.0 + 5.0 * k as f64, Contact::Prescribed, ramps))
                .collect(),
        ),
        (
            "both",
            each(&|k| {
                if k % 3 == 0 {
                    Contact::Prescribed
                } else {
                    FOOTPRINT
                }
            }),
        ),
    ]
}

#[test]
fn moving_lanes_give_the_bits_of_the_scalar_path() {
    eprintln!(
        "moving lanes test: instruction set {}",
        Isa::detect().name()
    );
    for (integrator, dt) in [
        (Integrator::SymplecticEuler, 2e-5),
        (Integrator::Euler, 2e-6),
    ] {
        for (batch, n) in [(1, 24), (9, 24), (8, 72), (19, 72)] {
            let rings = rings(batch, n);
            for (what, exc) in batches(batch, dt) {
                let run = |kernel, threads| {
                    simulate_batch(
                        &rings,
                        &exc,
                        &cfg(integrator, dt, kernel),
                        Some(threads),
                        &Control::new(),
                    )
                    .unwrap()
                };
                let scalar = run(Kernel::Scalar, 1);
                // without accelerations every step is the fused pass (the bench's records)
                let fused = |kernel| {
                    let mut cfg = cfg(integrator, dt, kernel);
                    cfg.record.acceleration = false;
                    cfg.record_every = 1;
                    let out = simulate_batch(&rings, &exc, &cfg, Some(2), &Control::new());
                    format!("{:?}", out.unwrap())
                };
                assert_eq!(fused(Kernel::Scalar), fused(Kernel::Lanes), "{what} fused");
                // blocks of fused steps as long as they go (cut by the health checks and the
                // blocks of instants only), records of every fifth step
                let long = |kernel| {
                    let mut cfg = cfg(integrator, dt, kernel);
                    cfg.record.acceleration = false;
                    cfg.record_every = 5;
                    cfg.snapshot_every = None;
                    let out = simulate_batch(&rings, &exc, &cfg, Some(1), &Control::new());
                    format!("{:?}", out.unwrap())
                };
                assert_eq!(
                    long(Kernel::Scalar),
                    long(Kernel::Lanes),
                    "{what} long blocks"
                );
                // the load reached the ring: the run is not trivially at rest
                let x = scalar.series(Series::Displacement);
                assert!(x.iter().any(|&v| v != 0.0), "{what}");
                for threads in [1, 2] {
                    let lanes = run(Kernel::Lanes, threads);
                    // Debug prints every float in its shortest round-trip form: equal text, equal bits
                    assert_eq!(
                        format!("{scalar:?}"),
                        format!("{lanes:?}"),
                        "{integrator:?} {what} batch {batch} N {n} threads {threads}"
                    );
                }
            }
        }
    }
}

/// As the hammer's lane test: again in a child process for each lower instruction set.
#[test]
fn every_instruction_set_this_cpu_runs_gives_the_scalar_bits() {
    common::rerun_on_lower_isas("moving_lanes_give_the_bits_of_the_scalar_path");
}
