//! The moving load (docs/physics.md §6): the ring stands still while the road's contact moves round it at
//! the rolling speed. The contact centre is at angle φ(t), the road a straight line at distance R − δ(t)
//! from the centre, perpendicular to the contact direction. Both the depth δ and the speed ramp on
//! smoothly, so a start transient is not mistaken for a standing wave.

use crate::error::{invalid, Result};
use crate::ring::Ring;
use crate::trig::{cos, reduce, sin_cos};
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
    if !RAMPING {
        return (1.0, 0.0, 0.5 + (u - 1.0));
    }
    let (s, c) = sin_cos(2.0 * PI * u);
    let inside = (
        u - s / (2.0 * PI),
        1.0 - c,
        0.5 * u * u + (c - 1.0) / (4.0 * PI * PI),
    );
    if u >= 1.0 {
        (1.0, 0.0, 0.5 + (u - 1.0))
    } else if u <= 0.0 {
        (0.0, 0.0, 0.0)
    } else {
        inside
    }
}

/// The road at time t of a load of `speed` (m/s) on a ring of `radius` (m): [`MovingLoad::road`]
/// from plain numbers (the lane kernel's lanes call it too). `SPEED_RAMPING` false (the same values
/// with less work) only where t ≥ the speed ramp's duration, `LOAD_RAMPING` false only where t ≥ the
/// load ramp's: each ramp's sine is left out on its own once that ramp is over.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn road_at<const SPEED_RAMPING: bool, const LOAD_RAMPING: bool>(
    speed: f64,
    radius: f64,
    start_angle: f64,
    speed_ramp: f64,
    depth: f64,
    load_ramp: f64,
    t: f64,
) -> RoadState {
    let omega_final = speed / radius;
    let (r_speed, _, integral) = ramp::<SPEED_RAMPING>(t / speed_ramp);
    let (angle, omega) = if speed_ramp > 0.0 {
        (
            start_angle + omega_final * speed_ramp * integral,
            omega_final * r_speed,
        )
    } else {
        (start_angle + omega_final * t, omega_final)
    };
    let (r_depth, dr_depth, _) = ramp::<LOAD_RAMPING>(t / load_ramp);
    let (depth, depth_rate) = if load_ramp > 0.0 {
        (depth * r_depth, depth * dr_depth / load_ramp)
    } else {
        (depth, 0.0)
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

/// The footprint force at an element of angle θ (N, radial, negative inward), `scale` the depth's
/// share of its full value, `dtheta` the element spacing in angle.
#[inline(always)]
pub(crate) fn footprint_at(
    theta: f64,
    road_angle: f64,
    (force, half_angle): (f64, f64),
    scale: f64,
    dtheta: f64,
) -> f64 {
    let psi = reduce(theta - road_angle);
    let f = -force * scale * 0.5 * (1.0 + cos(PI * psi / half_angle)) * dtheta / half_angle;
    if psi.abs() >= half_angle {
        0.0
    } else {
        f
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
        road(
            self.speed,
            ring.radius(),
            self.start_angle,
            self.speed_ramp,
            self.depth,
            self.load_ramp,
            t,
        )
    }

    /// The depth's share of its full value at this road state (scales the footprint force).
    #[inline(always)]
    pub(crate) fn depth_scale(&self, road: &RoadState) -> f64 {
        if self.depth > 0.0 {
            road.depth / self.depth
        } else {
            1.0
        }
    }

    /// The road's displacement and velocity for element i where it lies inside the patch (the road
    /// line (R − δ)/cos ψ − R is negative there), else None.
    pub fn prescribed(&self, ring: &Ring, i: usize, road: &RoadState) -> Option<(f64, f64)> {
        self.prescribed_at(ring, element_sin_cos(ring, i), road)
    }

    /// [`MovingLoad::prescribed`] of the element with (sin θ_i, cos θ_i) = `theta`.
    pub(crate) fn prescribed_at(
        &self,
        ring: &Ring,
        theta: (f64, f64),
        road: &RoadState,
    ) -> Option<(f64, f64)> {
        let (x, v, inside) = patch_at(ring.radius(), road, offset_of(theta, road));
        inside.then_some((x, v))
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
    /// w(ψ) = (1 + cos(πψ/h))/2 for |ψ| < h, so that the forces add up to F as the load moves.
    pub fn footprint_force(
        &self,
        ring: &Ring,
        i: usize,
        road: &RoadState,
        force: f64,
        half_angle: f64,
    ) -> f64 {
        footprint_at(
            ring.angle(i),
            road.angle,
            (force, half_angle),
            self.depth_scale(road),
            2.0 * PI / ring.n() as f64,
        )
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
