//! The wave-front detector on synthetic fronts whose arrival times are known by construction
//! (docs/physics.md §5): a front reaching element i at t_i = d_i / c and rising linearly from there.

use tyre_ring_core::detector::FrontDetector;
use tyre_ring_core::{Ring, Uniform};

fn ring(n: usize) -> Ring {
    let u = Uniform {
        mass: 0.05,
        s_f: 1.0e4,
        d_f: 1.0,
        s_n: 2.0e5,
        d_n: 4.0,
        s_b: 0.0,
    };
    Ring::uniform(n, 0.6, u).unwrap()
}

const DT: f64 = 1e-4;
/// The ramp crosses half the hit's peak (1.0) three steps after the front arrives, so the sample
/// before the crossing is already on the ramp and linear interpolation is exact.
const SLOPE: f64 = 0.5 / (3.0 * DT);

/// A ramp of slope SLOPE starting at `start` (negative displacement where `sign` < 0).
fn ramp(t: f64, start: f64, sign: f64) -> f64 {
    sign * SLOPE * (t - start).max(0.0)
}

/// |got − want| < tol.
fn assert_near(got: f64, want: f64, tol: f64) {
    assert!((got - want).abs() < tol, "{got} vs {want}");
}

/// The field of a hit on `hit`: that element holds 1 (its peak) from the start, the others follow
/// `rest(i, t)`.
fn hit_held_at_one(hit: usize, rest: impl Fn(usize, f64) -> f64) -> impl Fn(usize, f64) -> f64 {
    move |i, t| if i == hit { 1.0 } else { rest(i, t) }
}

/// Feed `steps` steps of the field `x(i, t)` into a detector tracking `sensors` of `ring`.
fn run(
    ring: &Ring,
    hit: usize,
    sensors: &[usize],
    x: impl Fn(usize, f64) -> f64,
) -> tyre_ring_core::detector::FrontSummary {
    let mut det = FrontDetector::new(ring, hit, sensors, 0.5);
    for k in 0..2000 {
        let t = k as f64 * DT;
        det.update(t, DT, |i| x(i, t));
    }
    det.finish(ring)
}

#[test]
fn arrival_times_front_speed_and_half_delay_of_a_known_front() {
    let r = ring(12);
    let speed = 50.0; // m/s
    let hit = 2;
    let sensors = [2, 3, 4, 5, 0];
    // hit element: 1 from the start (its peak); the others: ramps from d/c (downward for element 4)
    let x = hit_held_at_one(hit, |i, t| {
        ramp(
            t,
            r.arc_distance(i, hit) / speed,
            if i == 4 { -1.0 } else { 1.0 },
        )
    });
    let out = run(&r, hit, &sensors, x);
    let expected = |i: usize| r.arc_distance(i, hit) / speed + 3.0 * DT;
    // the hit element itself reaches the threshold at once: arrival 0 (not half a step before 0)
    assert_eq!(out.arrival_time[0], 0.0);
    for (k, &s) in sensors.iter().enumerate().skip(1) {
        let t = out.arrival_time[k];
        assert!(
            (t - expected(s)).abs() < 1e-9 * expected(s),
            "sensor {s}: {t} vs {}",
            expected(s)
        );
    }
    // the slope over the sensors away from the hit (the hit's own arrival at 0 is off the line)
    assert_near(out.front_speed, speed, 1e-6 * speed);
    let opposite = (hit + 6) % 12;
    assert_near(out.half_delay, expected(opposite), 1e-9);
}

#[test]
fn odd_ring_averages_the_two_opposite_elements_and_no_front_gives_nan() {
    let r = ring(11);
    let hit = 0;
    // the two elements opposite the hit (5 and 6) get their fronts at different, known times
    let start = |i: usize| match i {
        5 => Some(0.010),
        6 => Some(0.020),
        1 => Some(0.001),
        _ => None,
    };
    let x = hit_held_at_one(hit, |i, t| start(i).map_or(0.0, |s| ramp(t, s, 1.0)));
    let out = run(&r, hit, &[1, 3], x);
    let mean = 0.5 * (0.010 + 0.020) + 3.0 * DT;
    assert_near(out.half_delay, mean, 1e-9);
    assert_near(out.arrival_time[0], 0.001 + 3.0 * DT, 1e-9);
    assert!(out.arrival_time[1].is_nan(), "no front reached sensor 3");
    // one sensor with a front and the hit excluded: no slope
    assert!(out.front_speed.is_nan());
}

#[test]
fn threshold_follows_the_peak_seen_so_far_at_the_hit() {
    let r = ring(12);
    let hit = 0;
    // the hit element grows to 2.0 over the first 10 steps; a sensor ramps from t = 0.002 s; its
    // threshold is half the hit's peak so far (1.0 by then), crossed 3 steps after the start
    let x = |i: usize, t: f64| {
        if i == hit {
            (t / (10.0 * DT)).min(1.0) * 2.0
        } else if i == 3 {
            ramp(t, 0.002, 1.0)
        } else {
            0.0
        }
    };
    let out = run(&r, hit, &[3], x);
    assert_near(out.arrival_time[0], 0.002 + 6.0 * DT, 1e-9);
}

#[test]
fn a_sensor_at_the_hit_is_used_only_when_the_others_give_one_distance() {
    let r = ring(12);
    let hit = 0;
    let speed = 40.0;
    let x = hit_held_at_one(hit, |i, t| ramp(t, r.arc_distance(i, hit) / speed, 1.0));
    // sensors 0 (the hit) and 2: the hit's arrival (0) and sensor 2's make the only line
    let out = run(&r, hit, &[0, 2], &x);
    let t2 = r.arc_distance(2, hit) / speed + 3.0 * DT;
    let expected = r.arc_distance(2, hit) / t2;
    assert_near(out.front_speed, expected, 1e-9 * expected);
    // sensors 2 and 10 lie at the same distance: only the hit makes a second distance
    let out = run(&r, hit, &[2, 10, 0], &x);
    assert_near(out.front_speed, expected, 1e-9 * expected);
}

#[test]
fn two_sensors_one_and_two_cells_away_give_the_speed() {
    let r = ring(12);
    let speed = 60.0;
    let x = hit_held_at_one(0, |i, t| ramp(t, r.arc_distance(i, 0) / speed, 1.0));
    let out = run(&r, 0, &[1, 2], x);
    assert_near(out.front_speed, speed, 1e-6 * speed);
}
