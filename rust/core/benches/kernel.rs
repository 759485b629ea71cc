//! Throughput of the time-stepping kernel, in element-steps (one element advanced one step).
//!
//! `cargo bench -p tyre-ring-core` runs, each next to its reference in the same process:
//! - `batch/lanes` against `batch/scalar`: a batch of uniform rings (N = 72) stepped by
//!   symplectic Euler with one sensor recorded, by the lane kernel and by the straightforward
//!   ring-by-ring path, one thread;
//! - `batch/lanes-2-threads`: the lane kernel on two threads;
//! - `ring/*`: one ring (a hammer run with the four default sensors), symplectic Euler and exact;
//! - `kernel/<isa>`: the bare lane kernel (evaluate + step) on each instruction set the CPU has,
//!   and `kernel/<isa>-fused` (the one-pass step without force), against `kernel/straight-loop`,
//!   the scalar formula looped ring by ring;
//! - `exact/modal-lanes` against `exact/scalar`: `exact` on a batch, by the batched modal kernel
//!   and ring by ring, at the explicit integrators' step (element-steps);
//! - `hammer/*`: a hammer analysis of a batch (front speed and half delay only), by `exact` at a
//!   coarse step with the continuous-time detector and by symplectic Euler at its default step
//!   (throughput in tyres).
//!
//! Criterion reports time per iteration and element-steps per second (its "elements").

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use tyre_ring_core::lanes::{Isa, LaneCoefficients, LaneState, LANES};
use tyre_ring_core::ring::uniform_acceleration;
use tyre_ring_core::simulate::{Kernel, Record};
use tyre_ring_core::{simulate_batch, Control, Excitation, Integrator, Ring, RunConfig, Uniform};

#[path = "../tests/common/mod.rs"]
mod common;

use common::preset;

const N: usize = 72;

fn rings(batch: usize) -> Vec<Ring> {
    (0..batch)
        .map(|k| {
            let u = Uniform {
                s_n: preset().s_n * (0.9 + 0.2 * k as f64 / batch as f64),
                ..preset()
            };
            Ring::uniform(N, 0.6, u).unwrap()
        })
        .collect()
}

fn hammer() -> Excitation {
    Excitation::Hammer {
        element: 0,
        impulse: 1e-2,
        duration: 0.0,
    }
}

/// `steps` steps of `dt` by `kernel`, recording the displacement of element 0 only.
fn one_sensor(integrator: Integrator, steps: u64, dt: f64, kernel: Kernel) -> RunConfig {
    RunConfig {
        duration: steps as f64 * dt,
        dt: Some(dt),
        integrator,
        sensors: Some(vec![0]),
        record: Record {
            displacement: true,
            velocity: false,
            acceleration: false,
        },
        kernel,
        ..RunConfig::default()
    }
}

fn batch(c: &mut Criterion) {
    let (b, steps) = (64usize, 2000u64);
    let rings = rings(b);
    let cfg = |kernel| one_sensor(Integrator::SymplecticEuler, steps, 2e-5, kernel);
    let mut g = c.benchmark_group("batch");
    g.sample_size(10);
    g.throughput(Throughput::Elements(b as u64 * N as u64 * steps));
    for (name, kernel, threads) in [
        ("lanes", Kernel::Lanes, 1),
        ("lanes-2-threads", Kernel::Lanes, 2),
        ("scalar", Kernel::Scalar, 1),
    ] {
        let cfg = cfg(kernel);
        g.bench_function(name, |bench| {
            bench.iter(|| {
                simulate_batch(&rings, &[hammer()], &cfg, Some(threads), &Control::new()).unwrap()
            })
        });
    }
    g.finish();
}

fn ring(c: &mut Criterion) {
    let steps = 25_000u64;
    let ring = &rings(1)[0];
    let mut g = c.benchmark_group("ring");
    g.sample_size(10);
    g.throughput(Throughput::Elements(N as u64 * steps));
    for integrator in [Integrator::SymplecticEuler, Integrator::Exact] {
        let cfg = RunConfig {
            duration: steps as f64 * 2e-5,
            dt: Some(2e-5),
            integrator,
            ..RunConfig::default()
        };
        g.bench_function(integrator.name(), |bench| {
            bench.iter(|| tyre_ring_core::simulate(ring, &hammer(), &cfg, &Control::new()).unwrap())
        });
    }
    g.finish();
}

fn kernel(c: &mut Criterion) {
    let steps = 1000u64;
    let dt = 2e-5;
    let u: [Uniform; LANES] = std::array::from_fn(|l| Uniform {
        s_n: preset().s_n * (1.0 + 0.01 * l as f64),
        ..preset()
    });
    let coefficients = LaneCoefficients::new(&u);
    let x0: Vec<f64> = (0..N).map(|i| 1e-3 * (i as f64 * 0.3).sin()).collect();
    let v0 = vec![0.0; N];
    let mut g = c.benchmark_group("kernel");
    g.throughput(Throughput::Elements((LANES * N) as u64 * steps));
    let mut isas = vec![Isa::Baseline];
    let best = Isa::detect();
    if best != Isa::Baseline {
        isas.push(Isa::Avx2);
    }
    if best == Isa::Avx512 {
        isas.push(Isa::Avx512);
    }
    let start = || {
        let mut s = LaneState::new(N);
        for l in 0..LANES {
            s.set_lane(l, &x0, &v0);
        }
        s.wrap();
        s
    };
    for isa in isas {
        g.bench_function(isa.name(), |bench| {
            bench.iter(|| {
                let mut s = start();
                for _ in 0..steps {
                    s.evaluate(&coefficients, isa);
                    s.step(&coefficients, true, dt, isa, &[None; LANES]);
                }
                black_box(s.x(0)[0])
            })
        });
        // the step the batch takes when no force acts: evaluation and update in one pass
        g.bench_function(format!("{}-fused", isa.name()), |bench| {
            bench.iter(|| {
                let mut s = start();
                for _ in 0..steps {
                    s.advance(&coefficients, true, dt, isa);
                }
                black_box(s.x(0)[0])
            })
        });
    }
    g.bench_function("straight-loop", |bench| {
        bench.iter(|| {
            let mut out = 0.0;
            for ul in &u {
                let (mut x, mut v, mut a) = (x0.clone(), v0.clone(), vec![0.0; N]);
                for _ in 0..steps {
                    uniform_acceleration(ul, &x, &v, &mut a);
                    for ((xi, vi), ai) in x.iter_mut().zip(v.iter_mut()).zip(&a) {
                        *vi += dt * ai;
                        *xi += dt * *vi;
                    }
                }
                out += x[0];
            }
            black_box(out)
        })
    });
    g.finish();
}

fn exact(c: &mut Criterion) {
    let (b, steps, dt) = (64usize, 2000u64, 2e-5);
    let rings = rings(b);
    let cfg = |kernel| one_sensor(Integrator::Exact, steps, dt, kernel);
    let mut g = c.benchmark_group("exact");
    g.sample_size(10);
    g.throughput(Throughput::Elements(b as u64 * N as u64 * steps));
    let lanes = cfg(Kernel::Auto);
    g.bench_function("modal-lanes", |bench| {
        bench
            .iter(|| simulate_batch(&rings, &[hammer()], &lanes, Some(1), &Control::new()).unwrap())
    });
    let scalar = cfg(Kernel::Scalar);
    g.bench_function("scalar", |bench| {
        bench.iter(|| {
            simulate_batch(&rings, &[hammer()], &scalar, Some(1), &Control::new()).unwrap()
        })
    });
    g.finish();
}

fn hammer_analysis(c: &mut Criterion) {
    let b = 64usize;
    let rings = rings(b);
    let cfg = |integrator, dt| RunConfig {
        duration: 0.04,
        dt: Some(dt),
        integrator,
        sensors: Some(vec![0, 18, 36, 54]),
        record_every: 1 << 30,
        record: Record {
            displacement: false,
            velocity: false,
            acceleration: false,
        },
        ..RunConfig::default()
    };
    let mut g = c.benchmark_group("hammer");
    g.sample_size(10);
    g.throughput(Throughput::Elements(b as u64));
    let coarse = RunConfig {
        front_detection: tyre_ring_core::FrontDetection::Continuous,
        ..cfg(Integrator::Exact, 2e-4)
    };
    g.bench_function("exact-coarse", |bench| {
        bench.iter(|| {
            simulate_batch(&rings, &[hammer()], &coarse, Some(1), &Control::new()).unwrap()
        })
    });
    let fine = cfg(Integrator::SymplecticEuler, 2e-5);
    g.bench_function("symplectic-fine", |bench| {
        bench.iter(|| simulate_batch(&rings, &[hammer()], &fine, Some(1), &Control::new()).unwrap())
    });
    g.finish();
}

criterion_group!(benches, kernel, batch, ring, exact, hammer_analysis);
criterion_main!(benches);
