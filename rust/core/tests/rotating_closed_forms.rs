//! The rotating ring against the closed forms of a ring on an elastic foundation
//! (docs/rotating.md, "The centrifugal share" and "The foundation's pre-load").

use tyre_ring_core::rotating::RotatingRing;

/// The preset-like ring of `tr.RotatingTyre()` (rounded), undamped, with a share α.
fn ring(share: f64) -> RotatingRing {
    RotatingRing {
        radius: 0.3,
        mass_per_length: 1.91,
        membrane_stiffness: 5e6,
        bending_stiffness: 0.0,
        pretension: 5.08e3,
        radial_stiffness: 6.45e5,
        tangential_stiffness: 3.23e5,
        radial_damping: 0.0,
        tangential_damping: 0.0,
        belt_damping: 0.0,
        centrifugal_share: share,
        max_order: 36,
        radial_only: false,
    }
}

fn kmh(speed: f64) -> f64 {
    speed * 3.6
}

/// The lowest standing-wave speed over orders `lo..=hi`, m/s (infinite if none).
fn critical(r: &RotatingRing, lo: usize, hi: usize) -> f64 {
    (lo..=hi)
        .filter_map(|n| r.standing_spin(n))
        .map(|spin| spin * r.radius)
        .fold(f64::INFINITY, f64::min)
}

/// The inextensible belt's standing speed of order n (V = iW/n), the foundation's pre-load with
/// its geometric stiffness: k_r + (k_t + (1 − α)μΩ²)/n² + (n² − 1)T₀/R² + EI(n² − 1)²/R⁴
/// = (1 − α)μΩ²(n² − 1)²/n².
fn inextensible_standing_speed(r: &RotatingRing, n: usize) -> f64 {
    let n2 = (n * n) as f64;
    let r2 = r.radius * r.radius;
    let stiffness = r.radial_stiffness
        + r.tangential_stiffness / n2
        + (n2 - 1.0) * r.pretension / r2
        + r.bending_stiffness * (n2 - 1.0).powi(2) / (r2 * r2);
    let inertia = (1.0 - r.centrifugal_share) * r.mass_per_length * ((n2 - 1.0).powi(2) - 1.0) / n2;
    (stiffness / inertia).sqrt() * r.radius
}

#[test]
fn the_paper_picture_alpha_zero_is_critical_at_199_8_kmh_over_orders_1_to_9() {
    let v = kmh(critical(&ring(0.0), 1, 9));
    assert!((v - 199.8).abs() < 0.1, "{v} km/h");
}

#[test]
fn standing_condition_is_the_inextensible_identity_for_every_order_from_2() {
    for share in [0.0, 0.2, 0.5, 0.9] {
        let r = RotatingRing {
            bending_stiffness: 1.0,
            max_order: 60,
            ..ring(share)
        };
        for n in 2..=60 {
            let got = r.standing_spin(n).expect("a standing speed") * r.radius;
            let want = inextensible_standing_speed(&r, n);
            assert!(
                (got / want - 1.0).abs() < 5e-3,
                "α {share}, order {n}: {got} against the identity's {want} m/s"
            );
        }
    }
}

#[test]
fn critical_speed_scales_as_one_over_root_of_one_minus_alpha() {
    let still = critical(&ring(0.0), 1, 36);
    for share in [0.1, 0.36, 0.5, 0.67, 0.9] {
        let ratio = critical(&ring(share), 1, 36) / still;
        let want = 1.0 / (1.0 - share).sqrt();
        assert!(
            (ratio / want - 1.0).abs() < 0.01,
            "α {share}: ratio {ratio} against {want}"
        );
    }
}

#[test]
fn the_full_centrifugal_tension_leaves_no_standing_wave_below_the_membrane_speed() {
    let r = ring(1.0);
    let membrane = (r.membrane_stiffness / r.mass_per_length).sqrt();
    let v = critical(&r, 1, 36);
    assert!(v >= 0.99 * membrane, "{v} m/s against √(EA/μ) = {membrane}");
}

#[test]
fn without_bending_the_infimum_over_all_orders_is_the_string_speed() {
    let r = RotatingRing {
        max_order: 2000,
        ..ring(0.0)
    };
    let string = (r.pretension / r.mass_per_length).sqrt();
    let v = critical(&r, 1, r.max_order);
    assert!(
        v > string && v / string - 1.0 < 2e-3,
        "{v} m/s against √(T₀/μ) = {string} (185.7 km/h)"
    );
}

#[test]
fn undamped_ring_with_the_foundation_carrying_it_all_is_stable_to_500_kmh() {
    let r = ring(0.0);
    for v_kmh in [100.0, 300.0, 444.0, 450.0, 500.0] {
        let spin = v_kmh / 3.6 / r.radius;
        for n in 0..=r.max_order {
            assert!(
                r.order_waves(n, spin).stable,
                "order {n} grows at {v_kmh} km/h"
            );
        }
    }
}

#[test]
fn a_rigid_turn_of_the_belt_costs_only_the_tangential_foundation() {
    // order 0, tangential: the centripetal softening −μΩ² is met by the hoop tension's αμΩ² and the
    // foundation pre-load's (1 − α)μΩ², whatever α
    for share in [0.0, 0.3, 1.0] {
        let r = ring(share);
        let k = r.order_matrices(0, 400.0).stiffness;
        let got = k[(1, 1)].re;
        assert!(
            (got - r.tangential_stiffness).abs() < 1e-9 * r.tangential_stiffness,
            "α {share}: {got}"
        );
    }
}
