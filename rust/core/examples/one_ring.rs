use std::time::Instant;
use tyre_ring_core::{simulate, Control, Excitation, Integrator, Ring, RunConfig, Uniform};
fn main() {
    let u = Uniform {
        mass: 0.05,
        s_f: 11654.1,
        d_f: 0.999496,
        s_n: 207545.0,
        d_n: 3.86701,
        s_b: 0.0,
    };
    let ring = Ring::uniform(72, 0.6, u).unwrap();
    let h = Excitation::Hammer {
        element: 0,
        impulse: 1e-2,
        duration: 0.0,
    };
    let steps = 25_000u64;
    let cfg = RunConfig {
        duration: steps as f64 * 2e-5,
        dt: Some(2e-5),
        integrator: Integrator::SymplecticEuler,
        ..RunConfig::default()
    };
    for _ in 0..20 {
        simulate(&ring, &h, &cfg, &Control::new()).unwrap();
    }
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let t = Instant::now();
        for _ in 0..50 {
            std::hint::black_box(simulate(&ring, &h, &cfg, &Control::new()).unwrap());
        }
        best = best.min(t.elapsed().as_secs_f64() / 50.0);
    }
    println!(
        "ns/step {:.1}  G elem-steps/s {:.3}",
        best * 1e9 / steps as f64,
        72.0 * steps as f64 / best / 1e9
    );
}
