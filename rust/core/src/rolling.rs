//! The moving load (docs/physics.md §6): the ring stands still while the road's contact moves round it at
//! the rolling speed. The contact centre is at angle φ(t), the road a straight line at distance R − δ(t)
//! from the centre, perpendicular to the contact direction. Both the depth δ and the speed ramp on
//! smoothly, so a start transient is not mistaken for a standing wave.

use crate::error::{invalid, Result};
use crate::ring::Ring;
use crate::trig::{reduce, sin_cos};
use std::f64::consts::PI;

/// How the road acts on the ring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Contact {
    /// The paper's: elements inside the patch follow the road line exactly; the rest move freely.
    Prescribed,
    /// Unilateral penalty contact: an element beyond the road line is pushed back by
    /// stiffness·penetration + damping·penetration rate (N/m, N·s/m per element), never pulled.
    Penalty { stiffness: f64, damping: f64 },
    /// A moving force, the linear model's own load: `force` N in total, spread over the patch with
    /// a raised-cosine footprint of half-angle `half_angle` rad, pushing inward. Smooth over several
    /// elements, it moves round the lattice without hopping, and its steady state is the frequency
    /// domain's exactly (up to the footprint's aliasing).
    Force { force: f64, half_angle: f64 },
}

/// A load moving round the ring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingLoad {
    /// Rolling speed V, m/s (> 0): the contact moves at V/R rad/s toward increasing θ.
    pub speed: f64,
    /// Road indentation δ at the contact centre once ramped on, m (0 < δ < R).
    pub depth: f64,
    /// Contact angle at t = 0, rad.
    pub start_angle: f64,
    /// Time over which δ ramps from 0 to its value, s (0: at once).
    pub load_ramp: f64,
    /// Time over which the speed ramps from 0 to V, s (0: at once).
    pub speed_ramp: f64,
    pub contact: Contact,
}

/// A C¹ ramp from 0 to 1 on [0, 1]: r(u) = u − sin(2πu)/2π, with r' = 1 − cos 2πu, and its
/// integral ∫₀ᵘ r(s) ds: (r, r', ∫r). Sines and cosines of the moving load come from
/// [`crate::trig`], and the branches only select among computed values, so that the lane kernel
/// evaluates the same formulas to the same bits.
/// `RAMPING` false is for a caller that knows the ramp is over (u ≥ 1) or unused: the values are
/// then those of u ≥ 1, without the sine.
#[inline(always)]
fn ramp<const RAMPING: bool>(u: f64) -> (f64, f64, f64) {
    const INV_TWO_PI: f64 = 1.0 / (2.0 * PI);
    const INV_FOUR_PI_SQUARED: f64 = 1.0 / (4.0 * PI * PI);
    if !RAMPING {
        return (1.0, 0.0, 0.5 + (u - 1.0));
    }
    let (s, c) = sin_cos(2.0 * PI * u);
    // (multiplications by the constants' reciprocals: a lane kernel evaluates this every step)
    let inside = (
        u - s * INV_TWO_PI,
        1.0 - c,
        0.5 * u * u + (c - 1.0) * INV_FOUR_PI_SQUARED,
    );
    if u >= 1.0 {
        (1.0, 0.0, 0.5 + (u - 1.0))
    } else if u <= 0.0 {
        (0.0, 0.0, 0.0)
    } else {
        inside
    }
}

/// A moving load's road reduced to the numbers its state at any time needs, each division done
/// once (the lane kernel holds one per lane and evaluates [`road_at`] every step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct RoadConstants {
    pub start_angle: f64,
    /// The final angular speed V/R, rad/s.
    pub omega_final: f64,
    /// V/R · the speed ramp's duration, rad: the angle the ramp's integral is scaled by.
    pub ramp_angle: f64,
    /// The speed ramp's duration, s, and its reciprocal.
    pub speed_ramp: f64,
    pub inv_speed_ramp: f64,
    /// The final depth δ, m.
    pub depth: f64,
    /// The load ramp's duration, s, and its reciprocal.
    pub load_ramp: f64,
    pub inv_load_ramp: f64,
    /// δ / the load ramp's duration, m/s: the depth's rate is this times r'.
    pub depth_rate: f64,
}

impl RoadConstants {
    /// The constants of a load of `speed` (m/s), `depth` (m), ramps of `speed_ramp` and
    /// `load_ramp` (s) on a ring of `radius` (m).
    pub fn new(
        speed: f64,
        radius: f64,
        start_angle: f64,
        (speed_ramp, load_ramp): (f64, f64),
        depth: f64,
    ) -> RoadConstants {
        let omega_final = speed / radius;
        RoadConstants {
            start_angle,
            omega_final,
            ramp_angle: omega_final * speed_ramp,
            speed_ramp,
            inv_speed_ramp: 1.0 / speed_ramp,
            depth,
            load_ramp,
            inv_load_ramp: 1.0 / load_ramp,
            depth_rate: depth / load_ramp,
        }
    }
}

/// The road at time t of a load with constants `k`: [`MovingLoad::road`] from plain numbers (the
/// lane kernel's lanes call it too). `SPEED_RAMPING` false (the same values with less work) only
/// where t ≥ the speed ramp's duration, `LOAD_RAMPING` false only where t ≥ the load ramp's: each
/// ramp's sine is left out on its own once that ramp is over.
#[inline(always)]
pub(crate) fn road_at<const SPEED_RAMPING: bool, const LOAD_RAMPING: bool>(
    k: &RoadConstants,
    t: f64,
) -> RoadState {
    let (r_speed, _, integral) = ramp::<SPEED_RAMPING>(t * k.inv_speed_ramp);
    let (angle, omega) = if k.speed_ramp > 0.0 {
        (
            k.start_angle + k.ramp_angle * integral,
            k.omega_final * r_speed,
        )
    } else {
        (k.start_angle + k.omega_final * t, k.omega_final)
    };
    let (r_depth, dr_depth, _) = ramp::<LOAD_RAMPING>(t * k.inv_load_ramp);
    let (depth, depth_rate) = if k.load_ramp > 0.0 {
        (k.depth * r_depth, k.depth_rate * dr_depth)
    } else {
        (k.depth, 0.0)
    };
    let (sin_angle, cos_angle) = sin_cos(angle);
    RoadState {
        angle,
        omega,
        depth,
        depth_rate,
        sin_angle,
        cos_angle,
    }
}

/// The elements a contact of half-angle h can touch, round its angle φ: `width` elements from the
/// one `reach` elements below the element under φ, on a ring of elements `spacing` rad apart. The
/// scalar path and the lanes evaluate a contact over the same window, element by element in the
/// same order, so that their recurrences along it give the same bits.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct ContactWindow {
    pub spacing: f64,
    pub inv_spacing: f64,
    pub reach: f64,
    pub width: usize,
}

impl ContactWindow {
    /// The window of a half-angle `half` (rad) on a ring of `n` elements: `reach` and `width`
    /// hold every element within `half` of the contact angle (and a margin far above rounding).
    pub fn new(n: usize, half: f64) -> ContactWindow {
        let spacing = 2.0 * PI / n as f64;
        let reach = (half / spacing + 1e-6).floor();
        ContactWindow {
            spacing,
            inv_spacing: n as f64 / (2.0 * PI),
            reach,
            width: ((2.0 * reach + 2.0) as usize).min(n),
        }
    }

    /// (first element, φ reduced to [−π, π]) of the window at the road angle φ: the first element
    /// as a whole number, negative below element 0 (element j of the window is element
    /// first + j, wrapped into the ring).
    #[inline(always)]
    pub fn start(&self, angle: f64) -> (f64, f64) {
        let phi = reduce(angle);
        ((phi * self.inv_spacing).floor() - self.reach, phi)
    }

    /// ψ = θ − φ of the window's element j from its first element `first` and the reduced φ.
    #[inline(always)]
    pub fn offset(&self, first: f64, phi: f64, j: f64) -> f64 {
        window_offset(self.spacing, first, phi, j)
    }
}

/// Element `first + j` of a ring of n elements, `first` a whole number below n (negative below
/// element 0).
#[inline(always)]
pub(crate) fn window_element(n: usize, first: f64, j: usize) -> usize {
    (first as i64 + j as i64).rem_euclid(n as i64) as usize
}

/// [`ContactWindow::offset`] from plain numbers (the lane kernel's lanes call it too).
#[inline(always)]
pub(crate) fn window_offset(spacing: f64, first: f64, phi: f64, j: f64) -> f64 {
    (first + j) * spacing - phi
}

/// (cos, sin) of an angle a + b from those of a and of b (a rotation by b).
#[inline(always)]
pub(crate) fn turn((cos_a, sin_a): (f64, f64), (cos_b, sin_b): (f64, f64)) -> (f64, f64) {
    (cos_a * cos_b - sin_a * sin_b, sin_a * cos_b + cos_a * sin_b)
}

/// A force footprint's numbers that do not change in time (docs/physics.md §6): the force on an
/// element at ψ from the contact centre is −F·(1 + cos(πψ/h))·Δθ/(2h) times the depth's share of
/// its full value, for |ψ| < h.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct FootprintConstants {
    pub half_angle: f64,
    /// π/h: the footprint's cosine is cos(wave·ψ).
    pub wave: f64,
    /// F·Δθ/(2h), N.
    pub peak: f64,
    /// 1/δ of the full depth: the depth's share is δ(t) times this.
    pub inv_depth: f64,
    /// (cos, sin) of wave·Δθ: the cosine's turn from one element to the next.
    pub turn: (f64, f64),
    pub window: ContactWindow,
}

impl FootprintConstants {
    pub fn new(n: usize, (force, half_angle): (f64, f64), depth: f64) -> FootprintConstants {
        let window = ContactWindow::new(n, half_angle);
        let wave = PI / half_angle;
        let (sin_turn, cos_turn) = sin_cos(wave * window.spacing);
        FootprintConstants {
            half_angle,
            wave,
            peak: force * window.spacing / (2.0 * half_angle),
            inv_depth: 1.0 / depth,
            turn: (cos_turn, sin_turn),
            window,
        }
    }

    /// (cos, sin) of wave·ψ at the window's first element.
    #[inline(always)]
    pub fn first(&self, first: f64, phi: f64) -> (f64, f64) {
        let (s, c) = sin_cos(self.wave * self.window.offset(first, phi, 0.0));
        (c, s)
    }

    /// The force on the window's element j (N, radial, negative inward; 0 outside the footprint)
    /// from its (cos wave·ψ) and the depth δ(t): each later element's cosine is the last one's
    /// [`turn`]ed by `self.turn`.
    #[inline(always)]
    pub fn force(&self, first: f64, phi: f64, j: f64, cos_wave_psi: f64, depth: f64) -> f64 {
        let psi = self.window.offset(first, phi, j);
        footprint_value(
            self.half_angle,
            self.peak * (depth * self.inv_depth),
            psi,
            cos_wave_psi,
        )
    }

    /// Call `force(i, f)` for every element i of the window at `road`, f its force (N, 0 outside
    /// the footprint), in the window's order, each element once.
    #[inline(always)]
    pub fn each(&self, n: usize, road: &RoadState, mut force: impl FnMut(usize, f64)) {
        let (first, phi) = self.window.start(road.angle);
        let mut wave = self.first(first, phi);
        for j in 0..self.window.width {
            let f = self.force(first, phi, j as f64, wave.0, road.depth);
            force(window_element(n, first, j), f);
            wave = turn(wave, self.turn);
        }
    }
}

/// [`FootprintConstants::force`] from plain numbers (the lane kernel's lanes call it too): `peak`
/// F·Δθ/(2h) times the depth's share of its full value, the element at ψ with cos(πψ/h) given.
#[inline(always)]
pub(crate) fn footprint_value(half_angle: f64, peak: f64, psi: f64, cos_wave_psi: f64) -> f64 {
    let f = -peak * (1.0 + cos_wave_psi);
    if psi.abs() >= half_angle {
        0.0
    } else {
        f
    }
}

/// The patch at an element of offset (cos ψ, sin ψ): its (x, v) and whether it is inside (the
/// road line (R − δ)/cos ψ − R negative there); the values are meaningless outside.
#[inline(always)]
pub(crate) fn patch_at(radius: f64, road: &RoadState, (c, s): (f64, f64)) -> (f64, f64, bool) {
    let r = radius;
    // one division: the lane kernel evaluates this for every element near the contact
    let inv_c = 1.0 / c;
    let x = (r - road.depth) * inv_c - r;
    // d/dt of (R − δ)/cos ψ with dψ/dt = −Ω
    let v = -road.depth_rate * inv_c - (r - road.depth) * s * inv_c * inv_c * road.omega;
    // (no short circuit: the lanes evaluate it as masks)
    let outside = (road.depth <= 0.0) | (c <= 0.0) | (x >= 0.0);
    (x, v, !outside)
}

/// A prescribed patch's numbers that do not change in time: its window at full depth (the ramp
/// never exceeds it) and the turn of (cos ψ, sin ψ) from one element to the next.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct PatchConstants {
    pub window: ContactWindow,
    /// (cos Δθ, sin Δθ).
    pub turn: (f64, f64),
}

impl PatchConstants {
    pub fn new(n: usize, radius: f64, depth: f64) -> PatchConstants {
        let half = ((radius - depth) / radius).clamp(-1.0, 1.0).acos();
        let window = ContactWindow::new(n, half);
        let (sin_turn, cos_turn) = sin_cos(window.spacing);
        PatchConstants {
            window,
            turn: (cos_turn, sin_turn),
        }
    }

    /// (cos ψ, sin ψ) of the window's first element; each later element's is the last one's
    /// [`turn`]ed by `self.turn`, and [`patch_at`] gives its (x, v).
    #[inline(always)]
    pub fn first(&self, first: f64, phi: f64) -> (f64, f64) {
        let (s, c) = sin_cos(self.window.offset(first, phi, 0.0));
        (c, s)
    }

    /// Call `held(i, x, v)` for every element i inside the patch at `road` (on a ring of n
    /// elements of `radius` m), with the road's (x, v) there, in the window's order; none before
    /// the load comes on.
    #[inline(always)]
    pub fn each_held(
        &self,
        n: usize,
        radius: f64,
        road: &RoadState,
        mut held: impl FnMut(usize, f64, f64),
    ) {
        // (no depth, or not a number: nothing held)
        let width = if road.depth > 0.0 {
            self.window.width
        } else {
            0
        };
        let (first, phi) = self.window.start(road.angle);
        let mut offset = self.first(first, phi);
        for j in 0..width {
            let (x, v, inside) = patch_at(radius, road, offset);
            if inside {
                held(window_element(n, first, j), x, v);
            }
            offset = turn(offset, self.turn);
        }
    }
}

/// Where the road is at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RoadState {
    /// Contact angle φ, rad.
    pub angle: f64,
    /// Angular speed dφ/dt, rad/s.
    pub omega: f64,
    /// Depth δ, m, and its rate, m/s.
    pub depth: f64,
    pub depth_rate: f64,
    /// sin φ and cos φ (from [`crate::trig::sin_cos`]).
    pub sin_angle: f64,
    pub cos_angle: f64,
}

impl MovingLoad {
    pub fn validate(&self, ring: &Ring) -> Result<()> {
        let r = ring.radius();
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return invalid(format!(
                "rolling speed = {} m/s must be positive",
                self.speed
            ));
        }
        if !(self.depth.is_finite() && self.depth > 0.0 && self.depth < r) {
            return invalid(format!(
                "load depth = {} m must be positive and less than the radius {r} m",
                self.depth
            ));
        }
        for (name, v) in [
            ("load ramp", self.load_ramp),
            ("speed ramp", self.speed_ramp),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return invalid(format!("{name} = {v} s must be finite and not negative"));
            }
        }
        if !self.start_angle.is_finite() {
            return invalid("start angle must be finite");
        }
        if let Contact::Force { force, half_angle } = self.contact {
            if !(force.is_finite() && force > 0.0) {
                return invalid(format!("load force = {force} N must be positive"));
            }
            let min = ring.spacing() / ring.radius();
            if !(half_angle.is_finite() && half_angle >= min && half_angle < 0.5 * PI) {
                return invalid(format!(
                    "footprint half-angle = {half_angle} rad must span at least one element ({min:.4} rad) \
                     and less than a quarter turn"
                ));
            }
        }
        if let Contact::Penalty { stiffness, damping } = self.contact {
            if !(stiffness.is_finite() && stiffness > 0.0) {
                return invalid(format!(
                    "contact stiffness = {stiffness} N/m must be positive"
                ));
            }
            if !(damping.is_finite() && damping >= 0.0) {
                return invalid(format!(
                    "contact damping = {damping} N·s/m must not be negative"
                ));
            }
        }
        Ok(())
    }

    /// The road at time t.
    pub fn road(&self, ring: &Ring, t: f64) -> RoadState {
        // once a ramp is over the same values without its sine
        let road = match (t < self.speed_ramp, t < self.load_ramp) {
            (true, true) => road_at::<true, true>,
            (true, false) => road_at::<true, false>,
            (false, true) => road_at::<false, true>,
            (false, false) => road_at::<false, false>,
        };
        road(&self.road_constants(ring.radius()), t)
    }

    /// The numbers of [`road_at`] on a ring of `radius` m.
    pub(crate) fn road_constants(&self, radius: f64) -> RoadConstants {
        RoadConstants::new(
            self.speed,
            radius,
            self.start_angle,
            (self.speed_ramp, self.load_ramp),
            self.depth,
        )
    }

    /// The footprint's constants on a ring of `n` elements (a force contact), else None.
    pub(crate) fn footprint_constants(&self, n: usize) -> Option<FootprintConstants> {
        match self.contact {
            Contact::Force { force, half_angle } => {
                Some(FootprintConstants::new(n, (force, half_angle), self.depth))
            }
            _ => None,
        }
    }

    /// The patch's constants on `ring` (a prescribed contact), else None.
    pub(crate) fn patch_constants(&self, ring: &Ring) -> Option<PatchConstants> {
        (self.contact == Contact::Prescribed)
            .then(|| PatchConstants::new(ring.n(), ring.radius(), self.depth))
    }

    /// The road's displacement and velocity for element i where it lies inside the patch (the road
    /// line (R − δ)/cos ψ − R is negative there), else None: the values the time loop holds it at
    /// ([`PatchConstants::each_held`]).
    pub fn prescribed(&self, ring: &Ring, i: usize, road: &RoadState) -> Option<(f64, f64)> {
        let mut found = None;
        PatchConstants::new(ring.n(), ring.radius(), self.depth).each_held(
            ring.n(),
            ring.radius(),
            road,
            |e, x, v| {
                if e == i {
                    found = Some((x, v));
                }
            },
        );
        found
    }

    /// The penalty contact force on element i in state (x, v): (radial force on the element, N;
    /// normal force of the road, N). Zero outside contact.
    pub fn penalty_force(
        &self,
        ring: &Ring,
        i: usize,
        (x, v): (f64, f64),
        road: &RoadState,
        (stiffness, damping): (f64, f64),
    ) -> (f64, f64) {
        let theta = element_sin_cos(ring, i);
        self.penalty_force_at(ring, theta, (x, v), road, (stiffness, damping))
    }

    /// [`MovingLoad::penalty_force`] of the element with (sin θ_i, cos θ_i) = `theta`.
    pub(crate) fn penalty_force_at(
        &self,
        ring: &Ring,
        theta: (f64, f64),
        (x, v): (f64, f64),
        road: &RoadState,
        (stiffness, damping): (f64, f64),
    ) -> (f64, f64) {
        let (c, s) = offset_of(theta, road);
        if c <= 0.0 {
            return (0.0, 0.0);
        }
        let r = ring.radius();
        let penetration = (r + x) * c - (r - road.depth);
        if penetration <= 0.0 {
            return (0.0, 0.0);
        }
        let rate = v * c + (r + x) * s * road.omega + road.depth_rate;
        let normal = (stiffness * penetration + damping * rate).max(0.0);
        (-normal * c, normal)
    }

    /// The footprint force on element i, N (radial, negative inward): F·w(ψ)·Δθ/h with
    /// w(ψ) = (1 + cos(πψ/h))/2 for |ψ| < h, so that the forces add up to F as the load moves
    /// (zero for a contact other than a footprint). The time loop evaluates the same values over
    /// the footprint's window ([`FootprintConstants`]).
    pub fn footprint_force(&self, ring: &Ring, i: usize, road: &RoadState) -> f64 {
        let mut force = 0.0;
        if let Some(fp) = self.footprint_constants(ring.n()) {
            fp.each(ring.n(), road, |e, f| {
                if e == i {
                    force = f;
                }
            });
        }
        force
    }
}

/// (sin θ_i, cos θ_i) of element i (the C library's: a per-ring table in the lane kernel).
#[inline(always)]
pub(crate) fn element_sin_cos(ring: &Ring, i: usize) -> (f64, f64) {
    ring.angle(i).sin_cos()
}

/// (cos ψ, sin ψ) of an element's angle ψ = θ − φ from the contact centre, by the angle difference
/// formulas from (sin θ, cos θ) and the road's sin φ, cos φ.
#[inline(always)]
pub(crate) fn offset_of((sin_theta, cos_theta): (f64, f64), road: &RoadState) -> (f64, f64) {
    (
        cos_theta * road.cos_angle + sin_theta * road.sin_angle,
        sin_theta * road.cos_angle - cos_theta * road.sin_angle,
    )
}

#[cfg(test)]
impl MovingLoad {
    /// A load on at once at full speed from angle 0 (no ramps), for the tests.
    pub(crate) fn at_once(speed: f64, depth: f64, contact: Contact) -> MovingLoad {
        MovingLoad {
            speed,
            depth,
            start_angle: 0.0,
            load_ramp: 0.0,
            speed_ramp: 0.0,
            contact,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ring::Uniform;

    fn ring() -> Ring {
        Ring::uniform(
            72,
            0.6,
            Uniform {
                mass: 0.05,
                s_f: 1e4,
                d_f: 0.0,
                s_n: 2e5,
                d_n: 0.0,
                s_b: 0.0,
            },
        )
        .unwrap()
    }

    #[test]
    fn ramps_are_smooth_and_reach_their_values() {
        let load = MovingLoad {
            speed: 50.0,
            depth: 0.01,
            start_angle: 0.3,
            load_ramp: 0.02,
            speed_ramp: 0.05,
            contact: Contact::Prescribed,
        };
        let r = ring();
        let a = load.road(&r, 0.0);
        assert_eq!((a.angle, a.omega, a.depth), (0.3, 0.0, 0.0));
        let b = load.road(&r, 0.2);
        assert!((b.omega - 50.0 / 0.3).abs() < 1e-12);
        assert!((b.depth - 0.01).abs() < 1e-15);
        // the angle is the integral of the angular speed: compare with a fine trapezoid sum
        let n = 20000;
        let mut phi = 0.3;
        for k in 0..n {
            let t0 = 0.2 * k as f64 / n as f64;
            let t1 = 0.2 * (k + 1) as f64 / n as f64;
            phi += 0.5 * (load.road(&r, t0).omega + load.road(&r, t1).omega) * (t1 - t0);
        }
        assert!((phi - b.angle).abs() < 1e-8);
    }

    #[test]
    fn the_patch_follows_the_flat_road() {
        let r = ring();
        let load = MovingLoad::at_once(10.0, 0.006, Contact::Prescribed);
        let road = load.road(&r, 0.0);
        let (x0, _) = load.prescribed(&r, 0, &road).unwrap();
        assert!((x0 + 0.006).abs() < 1e-15);
        // elements outside the half-angle acos((R − δ)/R) are free
        let half = ((0.3 - 0.006) / 0.3f64).acos();
        for i in 0..72 {
            let psi = r.angle(i).min(2.0 * PI - r.angle(i));
            assert_eq!(
                load.prescribed(&r, i, &road).is_some(),
                psi < half,
                "element {i}"
            );
        }
        // on a flat road the patch length L and the depth fix each other: L = 2√(2Rδ − δ²)
        let half_patch = 0.3 * half.sin();
        let depth = 0.3 - (0.3f64 * 0.3 - half_patch * half_patch).sqrt();
        assert!((depth - 0.006).abs() < 1e-15);
    }
}
