//! The batched modal kernel of `exact` against the single-ring `exact`, the closed-form modes and
//! fine-step runs of the wave-front detector.

mod common;

use common::{preset, rings};

use tyre_ring_core::modal::uniform_order;
use tyre_ring_core::simulate::{BatchOutput, Kernel, Record};
use tyre_ring_core::{
    simulate_batch, Control, Excitation, FrontDetection, Integrator, Ring, RunConfig, Uniform,
};

fn cfg(dt: f64, steps: usize, kernel: Kernel) -> RunConfig {
    RunConfig {
        duration: steps as f64 * dt,
        dt: Some(dt),
        integrator: Integrator::Exact,
        sensors: Some(vec![0, 2, 5]),
        record_every: 2,
        snapshot_every: Some(37),
        kernel,
        ..RunConfig::default()
    }
}

/// The single-ring path (its detector reads the state at each step).
fn scalar(rings: &[Ring], e: &[Excitation], cfg: &RunConfig) -> BatchOutput {
    let cfg = RunConfig {
        kernel: Kernel::Scalar,
        front_detection: FrontDetection::Steps,
        ..cfg.clone()
    };
    simulate_batch(rings, e, &cfg, Some(1), &Control::new()).unwrap()
}

/// The batched modal kernel (`kernel = "lanes"` runs it for any batch size).
fn modal(rings: &[Ring], e: &[Excitation], cfg: &RunConfig, threads: usize) -> BatchOutput {
    let cfg = RunConfig {
        kernel: Kernel::Lanes,
        ..cfg.clone()
    };
    simulate_batch(rings, e, &cfg, Some(threads), &Control::new()).unwrap()
}

fn assert_same(a: &[f64], b: &[f64], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        // equal values; a zero may differ in sign (a skipped column adds ±0)
        assert!(x == y, "{what}[{i}]: {x:e} vs {y:e}");
    }
}

#[test]
fn records_equal_the_single_ring_exact() {
    let excitations = |n: usize| -> Vec<Vec<Excitation>> {
        vec![
            vec![Excitation::Hammer {
                element: 0,
                impulse: 1e-2,
                duration: 0.0,
            }],
            vec![Excitation::Hammer {
                element: 1,
                impulse: 1e-2,
                duration: 1e-4,
            }],
            vec![Excitation::ModeShape {
                order: 2,
                amplitude: 1e-3,
                phase: 0.3,
            }],
            vec![Excitation::InitialState {
                x: (0..n).map(|i| 1e-3 * (i as f64 * 0.7).sin()).collect(),
                v: (0..n).map(|i| 1e-2 * (i as f64 * 1.3).cos()).collect(),
            }],
        ]
    };
    for (batch, n) in [(1, 12), (7, 12), (8, 6), (21, 72), (10, 7)] {
        let rings = rings(batch, n);
        let mut cases = excitations(n);
        // one excitation per tyre: hammers on different elements, ideal and not
        cases.push(
            (0..batch)
                .map(|k| Excitation::Hammer {
                    element: k % n,
                    impulse: 1e-2 * (1.0 + k as f64),
                    duration: if k % 2 == 0 { 0.0 } else { 6e-5 },
                })
                .collect(),
        );
        for e in &cases {
            let cfg = cfg(2e-5, 300, Kernel::Auto);
            let a = scalar(&rings, e, &cfg);
            let b = modal(&rings, e, &cfg, 1);
            let what = format!("batch {batch}, N = {n}, {:?}", e[0]);
            assert_same(b.displacement(), a.displacement(), &format!("{what}: x"));
            assert_same(b.velocity(), a.velocity(), &format!("{what}: v"));
            assert_same(b.acceleration(), a.acceleration(), &format!("{what}: a"));
            assert_same(b.snapshots(), a.snapshots(), &format!("{what}: snapshots"));
            // the detector of the scalar path on the same values: the same fronts, bit for bit
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&a.arrival_time),
                bits(&b.arrival_time),
                "{what}: arrivals"
            );
            assert_eq!(
                bits(&a.front_speed),
                bits(&b.front_speed),
                "{what}: front speed"
            );
            assert_eq!(
                bits(&a.half_delay),
                bits(&b.half_delay),
                "{what}: half delay"
            );
            assert_eq!(a.t(), b.t());
            assert_eq!(a.snapshot_t(), b.snapshot_t());
        }
    }
}

#[test]
fn a_mode_shape_vibrates_as_its_closed_form() {
    let n = 24;
    let rings = rings(9, n);
    let (order, amplitude, phase) = (3usize, 2e-3, 0.4);
    let e = [Excitation::ModeShape {
        order,
        amplitude,
        phase,
    }];
    let dt = 1.3e-4; // coarse: the exact integrator has no step limit
    let cfg = RunConfig {
        sensors: Some((0..n).collect()),
        record_every: 1,
        snapshot_every: None,
        ..cfg(dt, 400, Kernel::Auto)
    };
    let out = modal(&rings, &e, &cfg, 1);
    let nr = out.plan.n_records;
    for (b, ring) in rings.iter().enumerate() {
        let o = uniform_order(&ring.as_uniform().unwrap(), n, order);
        let wd = (o.omega * o.omega - o.sigma * o.sigma).sqrt();
        for r in 0..nr {
            let t = out.t()[r];
            // free response from rest: e^{−σt}(cos ω_d t + σ/ω_d sin ω_d t)
            let free = (-o.sigma * t).exp() * ((wd * t).cos() + o.sigma / wd * (wd * t).sin());
            for i in 0..n {
                let theta = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
                let expect = amplitude * (order as f64 * theta - phase).cos() * free;
                let got = out.displacement()[(b * nr + r) * n + i];
                assert!(
                    (got - expect).abs() <= 1e-11 * amplitude,
                    "tyre {b} t={t} i={i}: {got:e} vs {expect:e}"
                );
            }
        }
    }
}

/// A hammer sweep's tyres: the preset with S_n and S_f varied over the example's range.
fn sweep_rings(n: usize) -> Vec<Ring> {
    let mut out = Vec::new();
    for &sn in &[2.0e6, 3.5e6, 5.0e6, 8.0e6] {
        for &sf in &[1.0e5, 2.3e5, 4.0e5] {
            let u = Uniform {
                s_n: sn * preset().mass,
                s_f: sf * preset().mass,
                ..preset()
            };
            out.push(Ring::uniform(n, 0.6, u).unwrap());
        }
    }
    out
}

fn hammer_cfg(dt: f64, kernel: Kernel) -> RunConfig {
    RunConfig {
        front_detection: if kernel == Kernel::Scalar {
            FrontDetection::Steps
        } else {
            FrontDetection::Continuous
        },
        duration: 0.04,
        dt: Some(dt),
        integrator: Integrator::Exact,
        sensors: Some(vec![0, 18, 36, 54]),
        record_every: 1 << 30,
        snapshot_every: None,
        record: Record {
            displacement: false,
            velocity: false,
            acceleration: false,
        },
        kernel,
        ..RunConfig::default()
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn coarse_steps_find_the_fronts_of_fine_steps() {
    let rings = sweep_rings(72);
    let hammer = [Excitation::Hammer {
        element: 0,
        impulse: 1e-2,
        duration: 0.0,
    }];
    // the fine reference: the single-ring exact integrator and its sampled detector at 5 µs
    let fine = scalar(&rings, &hammer, &hammer_cfg(5e-6, Kernel::Scalar));
    // 200 µs is about 1/ω_max; 600 µs needs the detector's sub-steps
    for dt in [2e-4, 6e-4] {
        let coarse = modal(&rings, &hammer, &hammer_cfg(dt, Kernel::Auto), 1);
        let worst = (0..rings.len())
            .map(|b| rel(coarse.half_delay[b], fine.half_delay[b]))
            .fold(0.0, f64::max);
        eprintln!("dt = {dt}: largest relative difference of the half delay {worst:.1e}");
        for b in 0..rings.len() {
            assert!(fine.half_delay[b].is_finite() && fine.front_speed[b].is_finite());
            let (hd, fs) = (
                rel(coarse.half_delay[b], fine.half_delay[b]),
                rel(coarse.front_speed[b], fine.front_speed[b]),
            );
            assert!(
                hd < 1e-3 && fs < 1e-3,
                "dt = {dt}, tyre {b}: half delay {} vs {} s, front speed {} vs {} m/s",
                coarse.half_delay[b],
                fine.half_delay[b],
                coarse.front_speed[b],
                fine.front_speed[b]
            );
            for s in 1..4 {
                let (c, f) = (coarse.arrival_time[b * 4 + s], fine.arrival_time[b * 4 + s]);
                assert!(
                    (c - f).abs() < 2e-5,
                    "dt = {dt}, tyre {b}, sensor {s}: {c} vs {f}"
                );
            }
        }
    }
}

#[test]
fn fine_steps_agree_with_the_sampled_detector() {
    // at the same fine step the continuous detector and the sampled one differ by less than a step
    let rings = sweep_rings(72);
    let hammer = [Excitation::Hammer {
        element: 3,
        impulse: -1e-2,
        duration: 0.0,
    }];
    let cfg = hammer_cfg(2e-5, Kernel::Auto);
    let a = scalar(&rings, &hammer, &cfg);
    let b = modal(&rings, &hammer, &cfg, 1);
    for k in 0..rings.len() {
        for s in 0..4 {
            let (x, y) = (a.arrival_time[k * 4 + s], b.arrival_time[k * 4 + s]);
            assert!((x - y).abs() < 2e-5, "tyre {k}, sensor {s}: {x} vs {y}");
        }
        assert!(rel(b.half_delay[k], a.half_delay[k]) < 1e-3);
    }
}

#[test]
fn bit_identical_for_one_and_two_threads() {
    let rings = rings(29, 72);
    let e: Vec<Excitation> = (0..29)
        .map(|k| Excitation::Hammer {
            element: (5 * k) % 72,
            impulse: 1e-2,
            duration: if k % 3 == 0 { 5e-5 } else { 0.0 },
        })
        .collect();
    for front_detection in [FrontDetection::Steps, FrontDetection::Continuous] {
        let cfg = RunConfig {
            sensors: Some(vec![0, 18, 36, 54]),
            front_detection,
            ..cfg(1e-4, 400, Kernel::Auto)
        };
        same_for_one_and_two_threads(&rings, &e, &cfg);
    }
}

fn same_for_one_and_two_threads(rings: &[Ring], e: &[Excitation], cfg: &RunConfig) {
    let one = modal(rings, e, cfg, 1);
    assert_same_bits(&one, &modal(rings, e, cfg, 2));
    assert!(one.half_delay.iter().any(|t| t.is_finite()));
}

/// Every record and every front of two runs, bit for bit.
fn assert_same_bits(a: &BatchOutput, b: &BatchOutput) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (x, y) in [
        (a.displacement(), b.displacement()),
        (a.velocity(), b.velocity()),
        (a.acceleration(), b.acceleration()),
        (a.snapshots(), b.snapshots()),
        (&a.arrival_time[..], &b.arrival_time[..]),
        (&a.front_speed[..], &b.front_speed[..]),
        (&a.half_delay[..], &b.half_delay[..]),
    ] {
        assert_eq!(bits(x), bits(y));
    }
}

/// The preset ring of n elements with one neighbour spring half as stiff again: not uniform.
fn not_uniform(n: usize) -> Ring {
    let u = preset();
    let mut s_n = vec![u.s_n; n];
    s_n[4] *= 1.5;
    Ring::new(
        0.6,
        vec![u.mass; n],
        vec![u.s_f; n],
        vec![u.d_f; n],
        s_n,
        vec![u.d_n; n],
        0.0,
    )
    .unwrap()
}

#[test]
fn continuous_detection_needs_the_modal_kernel() {
    let hammer = [Excitation::Hammer {
        element: 0,
        impulse: 1e-2,
        duration: 0.0,
    }];
    let mut rings = rings(5, 12);
    let cfg = |integrator, kernel| RunConfig {
        integrator,
        front_detection: FrontDetection::Continuous,
        ..cfg(2e-5, 50, kernel)
    };
    let run =
        |rings: &[Ring], c: &RunConfig| simulate_batch(rings, &hammer, c, Some(1), &Control::new());
    assert!(run(&rings, &cfg(Integrator::Exact, Kernel::Auto)).is_ok());
    for (integrator, kernel) in [
        (Integrator::SymplecticEuler, Kernel::Auto),
        (Integrator::Exact, Kernel::Scalar),
    ] {
        let err = run(&rings, &cfg(integrator, kernel))
            .unwrap_err()
            .to_string();
        assert!(err.contains("continuous"), "{err}");
    }
    rings[3] = not_uniform(12);
    assert!(run(&rings, &cfg(Integrator::Exact, Kernel::Auto)).is_err());
}

#[test]
fn a_ring_that_is_not_uniform_runs_alone() {
    // the modal kernel needs uniform rings: with one that is not, the batch takes the scalar path
    let mut rings = rings(9, 12);
    rings[3] = not_uniform(12);
    let hammer = [Excitation::Hammer {
        element: 2,
        impulse: 1e-2,
        duration: 0.0,
    }];
    let cfg = cfg(2e-5, 200, Kernel::Auto);
    assert_same_bits(
        &scalar(&rings, &hammer, &cfg),
        &modal(&rings, &hammer, &cfg, 2),
    );
}
