//! The SIMD kernels of a modal group: a step, element values from the modes, accelerations.

use super::group::ModalGroup;
use crate::lanes::{isa_variants, Row, Vector};

#[inline(always)]
fn step_body<V: Vector, const FORCED: bool>(
    coef: &[[Row; 6]],
    q0: &[Row],
    p0: &[Row],
    g: &[Row],
    q: &mut [Row],
    p: &mut [Row],
) {
    let na = coef.len();
    assert!(q0.len() == na && p0.len() == na && q.len() == na && p.len() == na && g.len() == na);
    for j in 0..na {
        let k = &coef[j];
        let (qo, po) = (V::load(&q0[j]), V::load(&p0[j]));
        // q' = Φ₀₀ q + Φ₀₁ p + γ₀ g, p' = Φ₁₀ q + Φ₁₁ p + γ₁ g, in the scalar path's order
        let mut qn = V::load(&k[0]).mul(qo).add(V::load(&k[1]).mul(po));
        let mut pn = V::load(&k[2]).mul(qo).add(V::load(&k[3]).mul(po));
        if FORCED {
            let gj = V::load(&g[j]);
            qn = qn.add(V::load(&k[4]).mul(gj));
            pn = pn.add(V::load(&k[5]).mul(gj));
        }
        qn.store(&mut q[j]);
        pn.store(&mut p[j]);
    }
}

/// x (and v) of up to four elements at once: independent sums in flight, each over the columns in
/// order.
#[inline(always)]
fn synth_block<V: Vector, const B: usize, const VEL: bool>(
    rows: &[&[f64]; B],
    q: &[Row],
    p: &[Row],
    x: &mut [Row],
    v: &mut [Row],
) {
    let na = q.len();
    assert!(p.len() == na && rows.iter().all(|r| r.len() == na) && x.len() >= B && v.len() >= B);
    let mut ax = [V::splat(-0.0); B];
    let mut av = [V::splat(-0.0); B];
    for j in 0..na {
        let qj = V::load(&q[j]);
        let pj = if VEL { V::load(&p[j]) } else { qj };
        for b in 0..B {
            let w = V::splat(rows[b][j]);
            ax[b] = ax[b].add(w.mul(qj));
            if VEL {
                av[b] = av[b].add(w.mul(pj));
            }
        }
    }
    for b in 0..B {
        ax[b].store(&mut x[b]);
        if VEL {
            av[b].store(&mut v[b]);
        }
    }
}

#[inline(always)]
fn synth_body<V: Vector, const VEL: bool>(
    compact: &[f64],
    na: usize,
    elements: &[usize],
    q: &[Row],
    p: &[Row],
    x: &mut [Row],
    v: &mut [Row],
) {
    for (block, (xb, vb)) in elements.chunks(4).zip(x.chunks_mut(4).zip(v.chunks_mut(4))) {
        let row = |b: usize| &compact[block[b] * na..(block[b] + 1) * na];
        match block.len() {
            4 => synth_block::<V, 4, VEL>(&[row(0), row(1), row(2), row(3)], q, p, xb, vb),
            3 => synth_block::<V, 3, VEL>(&[row(0), row(1), row(2)], q, p, xb, vb),
            2 => synth_block::<V, 2, VEL>(&[row(0), row(1)], q, p, xb, vb),
            _ => synth_block::<V, 1, VEL>(&[row(0)], q, p, xb, vb),
        }
    }
}

/// The state the accelerations are read from: q, p, (−ω², −2σ) and the held modal force per column.
type AccelState<'s> = (&'s [Row], &'s [Row], &'s [[Row; 2]], &'s [Row]);

#[inline(always)]
fn accel_block<V: Vector, const B: usize>(rows: &[&[f64]; B], s: AccelState<'_>, a: &mut [Row]) {
    let (q, p, rates, g) = s;
    let na = q.len();
    assert!(p.len() == na && rates.len() == na && g.len() == na);
    assert!(rows.iter().all(|r| r.len() == na) && a.len() >= B);
    let mut acc = [V::splat(-0.0); B];
    for j in 0..na {
        // (−ω² q − 2σ p) + g, as the single-ring path
        let r = V::load(&rates[j][0])
            .mul(V::load(&q[j]))
            .add(V::load(&rates[j][1]).mul(V::load(&p[j])))
            .add(V::load(&g[j]));
        for b in 0..B {
            acc[b] = acc[b].add(V::splat(rows[b][j]).mul(r));
        }
    }
    for b in 0..B {
        acc[b].store(&mut a[b]);
    }
}

#[inline(always)]
fn accel_body<V: Vector>(
    compact: &[f64],
    na: usize,
    elements: &[usize],
    s: AccelState<'_>,
    a: &mut [Row],
) {
    for (block, ab) in elements.chunks(4).zip(a.chunks_mut(4)) {
        let row = |b: usize| &compact[block[b] * na..(block[b] + 1) * na];
        match block.len() {
            4 => accel_block::<V, 4>(&[row(0), row(1), row(2), row(3)], s, ab),
            3 => accel_block::<V, 3>(&[row(0), row(1), row(2)], s, ab),
            2 => accel_block::<V, 2>(&[row(0), row(1)], s, ab),
            _ => accel_block::<V, 1>(&[row(0)], s, ab),
        }
    }
}

isa_variants! {
    /// Advance one full step (or one detector sub-step) of the group under the held force.
    pub(super) fn step<V>(isa: Isa, group: &mut ModalGroup, sub: bool) {
        std::mem::swap(&mut group.q, &mut group.q0);
        std::mem::swap(&mut group.p, &mut group.p0);
        let coef = if sub { &group.sub } else { &group.full };
        let (q0, p0, g) = (&group.q0, &group.p0, &group.g);
        let (q, p) = (&mut group.q, &mut group.p);
        if group.forced {
            step_body::<V, true>(coef, q0, p0, g, q, p)
        } else {
            step_body::<V, false>(coef, q0, p0, g, q, p)
        }
    }
}

isa_variants! {
    /// x (and v, if `velocity`) of `elements` (every lane) from the group's current state, summed
    /// over the columns in order.
    pub(super) fn synthesize<V>(
        isa: Isa,
        group: &ModalGroup,
        elements: &[usize],
        velocity: bool,
        x: &mut [Row],
        v: &mut [Row],
    ) {
        let (c, na, q, p) = (&group.compact, group.na(), &group.q, &group.p);
        if velocity {
            synth_body::<V, true>(c, na, elements, q, p, x, v)
        } else {
            synth_body::<V, false>(c, na, elements, q, p, x, v)
        }
    }
}

isa_variants! {
    /// Acceleration of `elements` (every lane) in the group's current state under the held force,
    /// with the arithmetic of [`crate::exact::ModalPropagator::acceleration`].
    pub(super) fn accelerations<V>(isa: Isa, group: &ModalGroup, elements: &[usize], a: &mut [Row]) {
        let (c, na) = (&group.compact, group.na());
        let s = (&group.q[..], &group.p[..], &group.rates[..], &group.g[..]);
        accel_body::<V>(c, na, elements, s, a)
    }
}
