//! The lane kernel against the straightforward path: the same bits for every output.

mod common;

use common::rings;
use tyre_ring_core::lanes::Isa;
use tyre_ring_core::simulate::{Kernel, Record};
use tyre_ring_core::{simulate_batch, Control, Excitation, Integrator, RunConfig};

fn cfg(integrator: Integrator, dt: f64, kernel: Kernel) -> RunConfig {
    RunConfig {
        duration: 300.0 * dt,
        dt: Some(dt),
        integrator,
        sensors: Some(vec![0, 2, 5]),
        record_every: 2,
        snapshot_every: Some(37),
        kernel,
        ..RunConfig::default()
    }
}

/// x and v without the acceleration, every third step: once no force acts the lane loop steps in
/// blocks (up to the next health check or snapshot), and a block's records come from the rows the
/// pass keeps; blocks of 64, 37 and less end between two records.
fn in_blocks(c: RunConfig) -> RunConfig {
    RunConfig {
        record: Record {
            acceleration: false,
            ..Record::default()
        },
        record_every: 3,
        ..c
    }
}

#[test]
fn lanes_give_the_bits_of_the_scalar_path() {
    eprintln!("lanes test: instruction set {}", Isa::detect().name());
    let hammer = Excitation::Hammer {
        element: 1,
        impulse: 1e-2,
        duration: 1e-4,
    };
    for (integrator, dt) in [
        (Integrator::SymplecticEuler, 2e-5),
        (Integrator::Euler, 2e-6),
    ] {
        for (batch, n) in [(1, 12), (7, 12), (8, 6), (21, 72), (10, 6)] {
            let rings = rings(batch, n);
            let exc = [hammer.clone()];
            for blocks in [false, true] {
                let cfg = |kernel| {
                    let c = cfg(integrator, dt, kernel);
                    if blocks {
                        in_blocks(c)
                    } else {
                        c
                    }
                };
                let scalar =
                    simulate_batch(&rings, &exc, &cfg(Kernel::Scalar), Some(1), &Control::new())
                        .unwrap();
                for threads in [1, 2] {
                    let lanes = simulate_batch(
                        &rings,
                        &exc,
                        &cfg(Kernel::Lanes),
                        Some(threads),
                        &Control::new(),
                    )
                    .unwrap();
                    // Debug prints every float in its shortest round-trip form: equal text, equal
                    // bits
                    assert_eq!(
                        format!("{scalar:?}"),
                        format!("{lanes:?}"),
                        "{integrator:?} batch {batch} N {n} threads {threads} blocks {blocks}"
                    );
                }
            }
        }
    }
}

#[test]
fn lanes_with_one_excitation_per_ring_and_some_quantities_recorded() {
    let rings = rings(13, 16);
    let x0: Vec<f64> = (0..16).map(|i| 1e-3 * (i as f64 * 0.4).sin()).collect();
    let exc: Vec<Excitation> = (0..13)
        .map(|k| match k % 4 {
            0 => Excitation::Hammer {
                element: k % 16,
                impulse: 1e-2,
                duration: 0.0,
            },
            1 => Excitation::Hammer {
                element: 3,
                impulse: -2e-2,
                duration: 6e-5 * k as f64,
            },
            2 => Excitation::ModeShape {
                order: k % 8,
                amplitude: 1e-3,
                phase: 0.3,
            },
            _ => Excitation::InitialState {
                x: x0.clone(),
                v: vec![0.0; 16],
            },
        })
        .collect();
    for record in [
        Record::default(),
        Record {
            displacement: false,
            velocity: true,
            acceleration: false,
        },
    ] {
        let run = |kernel| {
            let c = RunConfig {
                record,
                ..cfg(Integrator::SymplecticEuler, 2e-5, kernel)
            };
            simulate_batch(&rings, &exc, &c, Some(2), &Control::new()).unwrap()
        };
        let (lanes, scalar) = (run(Kernel::Lanes), run(Kernel::Scalar));
        assert_eq!(format!("{scalar:?}"), format!("{lanes:?}"));
        if !record.displacement {
            assert!(lanes.displacement().is_empty() && lanes.acceleration().is_empty());
            assert_eq!(lanes.velocity().len(), 13 * lanes.plan.n_records * 3);
        }
    }
}

#[test]
fn a_blow_up_in_a_lane_is_reported_like_the_scalar_path() {
    let rings = rings(9, 12);
    let exc = [Excitation::Hammer {
        element: 0,
        impulse: 1e-2,
        duration: 0.0,
    }];
    // with the acceleration recorded every step is stepped alone; without it the steps run in
    // blocks between the group's health checks, and the state stops being finite inside one
    // (Euler at 15 times its limit: at step 1608, which the group sees at its check of 1664 and
    // the ring rerun alone names)
    for record in [
        Record::default(),
        Record {
            acceleration: false,
            ..Record::default()
        },
    ] {
        let errors: Vec<String> = [Kernel::Lanes, Kernel::Scalar]
            .into_iter()
            .map(|kernel| {
                let c = RunConfig {
                    duration: 1.0,
                    dt: Some(3e-4),
                    integrator: Integrator::Euler,
                    allow_unstable: true,
                    record,
                    kernel,
                    ..RunConfig::default()
                };
                simulate_batch(&rings, &exc, &c, Some(2), &Control::new())
                    .unwrap_err()
                    .to_string()
            })
            .collect();
        assert_eq!(errors[0], errors[1], "{record:?}");
        // the step the scalar path names lies inside a block (between two of the group's checks)
        let step: u64 = errors[0]
            .split("at step ")
            .nth(1)
            .and_then(|rest| rest.split(' ').next())
            .and_then(|k| k.parse().ok())
            .expect("the error names the step");
        assert_ne!(step % 64, 0, "{}", errors[0]);
        assert!(errors[0].contains("tyre 0 of the batch"), "{}", errors[0]);
    }
}

#[test]
fn blocks_start_once_the_last_pulse_is_over_and_keep_the_bits() {
    // per-ring hammers whose pulses end at different steps (one mid-way through the first block
    // of 64, one after it, one an ideal impulse), so the force of some lanes still acts while
    // others would already be free; the displacement every fifth step, 211 steps (the last block
    // short), snapshots every 50
    let dt = 2e-5;
    let rings = rings(11, 24);
    let exc: Vec<Excitation> = (0..11)
        .map(|k| Excitation::Hammer {
            element: k % 5,
            impulse: 1e-2,
            duration: [0.0, 3.3 * dt, 40.5 * dt, 70.5 * dt][k % 4],
        })
        .collect();
    let run = |kernel, threads| {
        let c = RunConfig {
            duration: 211.0 * dt,
            dt: Some(dt),
            integrator: Integrator::SymplecticEuler,
            sensors: Some(vec![3, 0, 17]),
            record: Record {
                displacement: true,
                velocity: false,
                acceleration: false,
            },
            record_every: 5,
            snapshot_every: Some(50),
            kernel,
            ..RunConfig::default()
        };
        format!(
            "{:?}",
            simulate_batch(&rings, &exc, &c, Some(threads), &Control::new()).unwrap()
        )
    };
    let scalar = run(Kernel::Scalar, 1);
    for threads in [1, 2] {
        assert_eq!(scalar, run(Kernel::Lanes, threads), "threads {threads}");
    }
}

/// The lane kernel picks one instruction set per process (the best, or `TYRE_RING_ISA`): run the
/// bit-equality test again in a child process for each lower one this CPU runs, and say which ran.
#[test]
fn every_instruction_set_this_cpu_runs_gives_the_scalar_bits() {
    let covered = common::rerun_on_lower_isas("lanes_give_the_bits_of_the_scalar_path");
    if covered.is_empty() {
        return; // a child of this test
    }
    let best = Isa::detect();
    // shown with --nocapture, and in the failure report
    eprintln!(
        "lane kernel checked against the scalar path on: {}",
        covered.join(", ")
    );
    assert!(covered.contains(&"baseline") || best == Isa::Baseline);
}
