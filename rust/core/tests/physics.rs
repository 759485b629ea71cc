//! Physics oracles for the kernel: closed forms, the exact integrator, symmetry, batches.

use tyre_ring_core::{
    simulate, simulate_batch, BatchOutput, Control, Error, Excitation, Integrator, Ring, RunConfig,
    Uniform,
};

fn preset() -> Uniform {
    Uniform {
        mass: 0.05,
        s_f: 0.05 * 234_483.18,
        d_f: 0.05 * 15.7,
        s_n: 0.05 * 4_136_620.9,
        d_n: 0.05 * 4_136_620.9 * 1.86e-5,
        s_b: 0.0,
    }
}

/// Order n of the uniform ring without bending, written out here from the equation of motion (not
/// the crate's `uniform_order`): x_i = cos(nθ_i) q(t) gives m q̈ + d q̇ + k q = 0 with
/// k = S_f + 2 S_n (1 − cos 2πn/N) and d = D_f + 2 D_n (1 − cos 2πn/N); returns (ω, σ = d/2m).
fn order_by_hand(u: &Uniform, n_elements: usize, order: usize) -> (f64, f64) {
    assert_eq!(u.s_b, 0.0, "the formula has no bending");
    let c = 1.0 - (2.0 * std::f64::consts::PI * order as f64 / n_elements as f64).cos();
    let k = u.s_f + 2.0 * u.s_n * c;
    let d = u.d_f + 2.0 * u.d_n * c;
    ((k / u.mass).sqrt(), d / (2.0 * u.mass))
}

fn undamped() -> Uniform {
    Uniform {
        d_f: 0.0,
        d_n: 0.0,
        ..preset()
    }
}

/// A hit of 10 mN·s on `element`, spread over `duration` s.
fn hammer(element: usize, duration: f64) -> Excitation {
    Excitation::Hammer {
        element,
        impulse: 1e-2,
        duration,
    }
}

/// One run that nothing cancels.
fn run(ring: &Ring, exc: &Excitation, c: &RunConfig) -> tyre_ring_core::Result<BatchOutput> {
    simulate(ring, exc, c, &Control::new())
}

fn cfg(integrator: Integrator, duration: f64, dt: f64) -> RunConfig {
    RunConfig {
        duration,
        dt: Some(dt),
        integrator,
        snapshot_every: None,
        ..RunConfig::default()
    }
}

#[test]
fn exact_follows_the_closed_form_mode_even_at_a_large_step() {
    for (u, dt) in [(undamped(), 1e-5), (undamped(), 3.7e-3), (preset(), 2e-3)] {
        let ring = Ring::uniform(72, 0.6, u).unwrap();
        for order in [0usize, 1, 4, 17, 36] {
            let amp = 1e-3;
            let exc = Excitation::ModeShape {
                order,
                amplitude: amp,
                phase: 0.0,
            };
            let mut c = cfg(Integrator::Exact, 200.0 * dt, dt);
            c.sensors = Some((0..72).collect());
            let out = run(&ring, &exc, &c).unwrap();
            let (omega, sigma) = order_by_hand(&u, 72, order);
            let wd = (omega * omega - sigma * sigma).sqrt();
            let mut worst: f64 = 0.0;
            for (r, &t) in out.t().iter().enumerate() {
                // x(t) = A cos(nθ) e^{-σt} (cos ω_d t + σ/ω_d sin ω_d t)
                let time = (-sigma * t).exp() * ((wd * t).cos() + sigma / wd * (wd * t).sin());
                for i in 0..72 {
                    let theta = 2.0 * std::f64::consts::PI * ((i * order) % 72) as f64 / 72.0;
                    let expect = amp * theta.cos() * time;
                    worst = worst.max((out.displacement()[r * 72 + i] - expect).abs());
                }
            }
            assert!(
                worst < 1e-15 * 200.0,
                "order {order} dt {dt}: error {worst:e}"
            );
        }
    }
}

fn hammer_error(integrator: Integrator, dt: f64) -> f64 {
    let ring = Ring::uniform(72, 0.6, preset()).unwrap();
    let exc = hammer(0, 0.0);
    let c = cfg(integrator, 0.01, dt);
    let reference = run(&ring, &exc, &cfg(Integrator::Exact, 0.01, dt)).unwrap();
    let out = run(&ring, &exc, &c).unwrap();
    let scale = reference
        .displacement()
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    out.displacement()
        .iter()
        .zip(reference.displacement())
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

#[test]
fn euler_and_symplectic_converge_at_first_order() {
    for integrator in [Integrator::Euler, Integrator::SymplecticEuler] {
        let e1 = hammer_error(integrator, 4e-6);
        let e2 = hammer_error(integrator, 2e-6);
        let ratio = e1 / e2;
        assert!(
            (1.8..2.2).contains(&ratio),
            "{integrator:?}: {e1:e} / {e2:e} = {ratio}"
        );
    }
}

#[test]
fn hammer_fronts_meet_at_the_opposite_point_together() {
    let ring = Ring::uniform(72, 0.6, preset()).unwrap();
    let exc = hammer(5, 0.0);
    let mut c = cfg(Integrator::SymplecticEuler, 0.03, 2e-6);
    c.sensors = Some(vec![5, 23, 41, 64, 59, 18]); // 23|59 and 18|64 mirror about the hit point
    let out = run(&ring, &exc, &c).unwrap();
    let a = &out.arrival_time;
    assert_eq!(a[1], a[4], "mirror sensors agree");
    assert_eq!(a[3], a[5], "mirror sensors agree");
    assert!(a[5] < a[1] && a[1] < a[2], "fronts move outward: {a:?}");
    for r in 0..out.plan.n_records {
        assert_eq!(out.displacement()[r * 6 + 1], out.displacement()[r * 6 + 4]);
    }
    let half = out.half_delay[0];
    assert_eq!(half, a[2]);
    let speed_kmh = std::f64::consts::PI * 0.6 / (2.0 * half) * 3.6;
    assert!((0.013..0.020).contains(&half), "half delay {half}");
    assert!((170.0..220.0).contains(&speed_kmh), "{speed_kmh}");
    assert!(
        (170.0..230.0).contains(&(out.front_speed[0] * 3.6)),
        "{}",
        out.front_speed[0] * 3.6
    );
}

#[test]
fn batch_equals_single_runs_and_threads_do_not_change_bits() {
    let rings: Vec<Ring> = (0..7)
        .map(|k| {
            Ring::uniform(
                24,
                0.6,
                Uniform {
                    s_n: preset().s_n * (1.0 + 0.1 * k as f64),
                    ..preset()
                },
            )
            .unwrap()
        })
        .collect();
    let exc = hammer(3, 2e-4);
    let mut c = cfg(Integrator::SymplecticEuler, 0.01, 5e-6);
    c.snapshot_every = Some(100);
    let on_threads = |threads| {
        simulate_batch(
            &rings,
            std::slice::from_ref(&exc),
            &c,
            Some(threads),
            &Control::new(),
        )
        .unwrap()
    };
    let (one, two) = (on_threads(1), on_threads(2));
    // Debug prints every float in its shortest round-trip form (NaN too): equal text, equal bits
    assert!(
        format!("{one:?}") == format!("{two:?}"),
        "1 and 2 threads differ"
    );
    let per = one.plan.n_records * 4;
    for (k, r) in rings.iter().enumerate() {
        let s = run(r, &exc, &c).unwrap();
        assert_eq!(
            s.displacement()[..],
            one.displacement()[k * per..(k + 1) * per]
        );
        assert_eq!(s.front_speed[0].to_bits(), one.front_speed[k].to_bits());
    }
}

#[test]
fn unstable_steps_are_refused_and_blow_ups_reported() {
    let ring = Ring::uniform(72, 0.6, undamped()).unwrap();
    let exc = hammer(0, 0.0);
    let e = run(&ring, &exc, &cfg(Integrator::Euler, 0.01, 1e-7)).unwrap_err();
    assert!(
        matches!(e, Error::UnstableStep { limit, .. } if limit == 0.0),
        "{e}"
    );
    let e = run(&ring, &exc, &cfg(Integrator::SymplecticEuler, 0.01, 1e-3)).unwrap_err();
    assert!(
        matches!(e, Error::UnstableStep { limit, .. } if limit > 4e-4 && limit < 5e-4),
        "{e}"
    );
    let mut c = cfg(Integrator::SymplecticEuler, 1.0, 1e-3);
    c.allow_unstable = true;
    let e = run(&ring, &exc, &c).unwrap_err();
    assert!(matches!(e, Error::Divergence { .. }), "{e}");
    assert!(e.to_string().contains("step"), "{e}");
    // the paper's explicit Euler, allowed: grows, but a short run finishes and shows it
    let mut c = cfg(Integrator::Euler, 0.01, 2e-6);
    c.allow_unstable = true;
    assert!(run(&ring, &exc, &c).is_ok());
}

#[test]
fn cancelled_runs_stop() {
    let ring = Ring::uniform(72, 0.6, preset()).unwrap();
    let exc = hammer(0, 0.0);
    let control = Control::new();
    control.cancel();
    let e = simulate(
        &ring,
        &exc,
        &cfg(Integrator::SymplecticEuler, 0.1, 2e-6),
        &control,
    )
    .unwrap_err();
    assert_eq!(e, Error::Cancelled);
}

mod moving_load {
    use super::*;
    use tyre_ring_core::rolling::{Contact, MovingLoad};

    fn penalty(speed: f64, stiffness: f64, damping: f64) -> Excitation {
        load(speed, Contact::Penalty { stiffness, damping })
    }

    fn load(speed: f64, contact: Contact) -> Excitation {
        Excitation::MovingLoad(MovingLoad {
            speed,
            depth: 0.006,
            start_angle: 0.0,
            load_ramp: 0.02,
            speed_ramp: 0.05,
            contact,
        })
    }

    #[test]
    fn prescribed_patch_follows_the_road_and_the_angle_is_recorded() {
        let ring = Ring::uniform(72, 0.6, preset()).unwrap();
        let exc = load(30.0, Contact::Prescribed);
        let mut c = cfg(Integrator::SymplecticEuler, 0.2, 1e-5);
        c.snapshot_every = Some(1000);
        let out = run(&ring, &exc, &c).unwrap();
        let Excitation::MovingLoad(l) = exc else {
            unreachable!()
        };
        for (s, &t) in out.snapshot_t().iter().enumerate() {
            let road = l.road(&ring, t);
            assert_eq!(out.snapshot_load_angle()[s], road.angle);
            for i in 0..72 {
                if let Some((x, _)) = l.prescribed(&ring, i, &road) {
                    assert_eq!(out.snapshots()[s * 72 + i], x, "snapshot {s} element {i}");
                }
            }
        }
        assert!(out.contact_force().iter().all(|f| f.is_nan()));
    }

    #[test]
    fn penalty_contact_carries_a_load_and_never_pulls() {
        let ring = Ring::uniform(72, 0.6, preset()).unwrap();
        let exc = penalty(20.0, 2e5, 5.0);
        let out = run(&ring, &exc, &cfg(Integrator::SymplecticEuler, 0.3, 1e-5)).unwrap();
        assert!(out.contact_force().iter().all(|&f| f >= 0.0));
        let last = *out.contact_force().last().unwrap();
        assert!(last > 10.0, "the road carries the deflected ring: {last} N");
    }

    #[test]
    fn a_stiff_contact_lowers_the_stability_limit() {
        let ring = Ring::uniform(72, 0.6, preset()).unwrap();
        let soft = penalty(20.0, 1e3, 0.0);
        let stiff = penalty(20.0, 1e9, 0.0);
        let c = cfg(Integrator::SymplecticEuler, 0.01, 2e-5);
        assert!(run(&ring, &soft, &c).is_ok());
        let e = run(&ring, &stiff, &c).unwrap_err();
        assert!(
            matches!(e, Error::UnstableStep { limit, .. } if limit < 2e-5),
            "{e}"
        );
        let e = run(&ring, &stiff, &cfg(Integrator::Exact, 0.01, 2e-5)).unwrap_err();
        assert!(matches!(e, Error::UnstableStep { .. }), "{e}");
    }

    #[test]
    fn each_tyre_of_a_batch_may_have_its_own_excitation() {
        let ring = Ring::uniform(72, 0.6, preset()).unwrap();
        let rings = vec![ring.clone(), ring.clone()];
        let excs = vec![
            load(20.0, Contact::Prescribed),
            load(40.0, Contact::Prescribed),
        ];
        let c = cfg(Integrator::SymplecticEuler, 0.1, 1e-5);
        let both = simulate_batch(&rings, &excs, &c, Some(2), &Control::new()).unwrap();
        for (k, e) in excs.iter().enumerate() {
            let one = run(&ring, e, &c).unwrap();
            let per = one.displacement().len();
            assert_eq!(
                one.displacement()[..],
                both.displacement()[k * per..(k + 1) * per]
            );
        }
        let three = vec![excs[0].clone(), excs[0].clone(), excs[1].clone()];
        let bad = simulate_batch(&rings, &three, &c, None, &Control::new());
        assert!(bad.is_err());
    }
}
