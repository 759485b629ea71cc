//! The batch kernel of the explicit integrators: [`LANES`] uniform rings stepped together.
//!
//! State is laid out structure-of-arrays over the batch: row i holds element i of every ring of the
//! group (`[f64; LANES]`), so one vector instruction advances the same element of several rings and
//! the neighbours i±1, i±2 are whole rows, never a gather. Two ghost rows at each end carry the
//! wrap-around, so the element loop has no branch. Each lane evaluates
//! `crate::ring::uniform_formula` with its own ring's coefficients, exactly the arithmetic of the
//! scalar path: the results are bit-identical to stepping each ring alone (and so independent of how
//! rings are grouped or how many threads run the groups).
//!
//! The loops are plain Rust that the compiler vectorises for the baseline target (SSE2 on x86-64);
//! on x86-64 the same code is also compiled for AVX2 and AVX-512F and picked at run time
//! ([`Isa::detect`]). Rust never fuses multiply and add on its own, so every variant rounds alike.

use crate::ring::{Coefficients, Uniform};

/// Rings per group: one AVX-512 vector, two AVX2 vectors, four SSE2 vectors of f64.
pub const LANES: usize = 8;

/// One element of every ring of a group.
pub type Row = [f64; LANES];

/// The instruction set the kernel runs with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Isa {
    /// Whatever the crate was compiled for (SSE2 on baseline x86-64).
    Baseline,
    Avx2,
    Avx512,
}

impl Isa {
    /// The best variant this CPU runs (`TYRE_RING_ISA=baseline|avx2|avx512` may ask for a lower one).
    pub fn detect() -> Isa {
        let best = Isa::best();
        match std::env::var("TYRE_RING_ISA").as_deref() {
            Ok("baseline") => Isa::Baseline,
            Ok("avx2") if best != Isa::Baseline => Isa::Avx2,
            _ => best,
        }
    }

    pub(crate) fn best() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Baseline
    }

    pub fn name(&self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512f",
        }
    }
}

/// One kernel compiled per instruction set and picked at run time by an [`Isa`] argument.
///
/// `isa_variants! { fn name<V, P>(isa: Isa, a: A, ...) { body } }` defines `fn name(isa: Isa, a: A,
/// ...)` that runs `body` compiled for the baseline target or, on x86-64, in a
/// `#[target_feature(enable = "avx2")]` or `#[target_feature(enable = "avx512f")]` copy. Inside
/// `body`, `V` (optional) names the [`Vector`] of a whole row in that instruction set and `P`
/// (optional) the one of a single register (a part of a row: two lanes in SSE2, four in AVX2,
/// the whole row in AVX-512). The copies are the same operations in the same order (Rust never
/// fuses multiply and add on its own), so every variant gives the same bits.
macro_rules! isa_variants {
    (
        $(#[$attr:meta])*
        $vis:vis fn $name:ident $(<$v:ident $(, $p:ident)?>)? ($isa:ident: Isa $(, $arg:ident: $ty:ty)* $(,)?) $body:block
    ) => {
        $(#[$attr])*
        $vis fn $name($isa: $crate::lanes::Isa $(, $arg: $ty)*) {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f")]
            #[allow(clippy::too_many_arguments)]
            fn avx512($($arg: $ty),*) {
                $(#[allow(dead_code)] type $v = $crate::lanes::x86::Avx512; $(type $p = $crate::lanes::x86::Avx512;)?)?
                $body
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2")]
            #[allow(clippy::too_many_arguments)]
            fn avx2($($arg: $ty),*) {
                $(#[allow(dead_code)] type $v = $crate::lanes::x86::Avx2; $(type $p = $crate::lanes::x86::Avx2Part;)?)?
                $body
            }
            #[allow(clippy::too_many_arguments)]
            fn baseline($($arg: $ty),*) {
                $(#[allow(dead_code)] type $v = $crate::lanes::Baseline; $(type $p = $crate::lanes::BaselinePart;)?)?
                $body
            }
            match $isa {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: Isa::Avx512 is only chosen (Isa::detect) when the CPU has AVX-512F
                $crate::lanes::Isa::Avx512 => unsafe { avx512($($arg),*) },
                #[cfg(target_arch = "x86_64")]
                // SAFETY: Isa::Avx2 is only chosen when the CPU has AVX2
                $crate::lanes::Isa::Avx2 => unsafe { avx2($($arg),*) },
                _ => baseline($($arg),*),
            }
        }
    };
}
pub(crate) use isa_variants;

/// The coefficients of each lane.
#[derive(Debug, Clone)]
pub struct LaneCoefficients {
    /// −s_f (negation is exact: (−s_f)·x is the scalar path's −s_f * x to the bit).
    neg_s_f: Row,
    d_f: Row,
    s_n: Row,
    d_n: Row,
    s_b: Row,
    inv_m: Row,
    /// Mass of each lane's elements, kg (forces are added as f/m, as the scalar path does).
    pub mass: Row,
    pub(crate) bending: bool,
}

impl LaneCoefficients {
    /// From one uniform ring per lane (pad a short group by repeating a ring). Either every ring has
    /// bending stiffness or none has: the bending term of a ring with s_b = 0 would still change the
    /// sign of a zero, so such rings go in groups of their own.
    pub fn new(rings: &[Uniform; LANES]) -> LaneCoefficients {
        let bending = rings[0].s_b != 0.0;
        assert!(
            rings.iter().all(|u| (u.s_b != 0.0) == bending),
            "a lane group mixes rings with and without bending stiffness"
        );
        let pick = |f: fn(&Coefficients) -> f64| -> Row {
            std::array::from_fn(|l| f(&Coefficients::of(&rings[l])))
        };
        LaneCoefficients {
            neg_s_f: pick(|c| -c.s_f),
            d_f: pick(|c| c.d_f),
            s_n: pick(|c| c.s_n),
            d_n: pick(|c| c.d_n),
            s_b: pick(|c| c.s_b),
            inv_m: pick(|c| c.inv_m),
            mass: std::array::from_fn(|l| rings[l].mass),
            bending,
        }
    }
}

/// The rows [`LaneState::advance_steps`] keeps after each step: x of the elements `x`, then v of
/// the elements `v`.
#[derive(Debug, Clone, Copy)]
pub struct Taps<'e> {
    pub x: &'e [usize],
    pub v: &'e [usize],
}

impl Taps<'_> {
    /// No rows kept.
    pub const NONE: Taps<'static> = Taps { x: &[], v: &[] };

    /// Rows kept per step.
    pub fn len(&self) -> usize {
        self.x.len() + self.v.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The state of a group of rings: x and v with two ghost rows at each end (row j + 2 is element j),
/// and the accelerations of the last evaluation (row j is element j).
#[derive(Debug, Clone)]
pub struct LaneState {
    n: usize,
    x: Vec<Row>,
    v: Vec<Row>,
    /// Springs and dampers only: the external force is added by [`LaneState::step`].
    a: Vec<Row>,
}

impl LaneState {
    pub fn new(n: usize) -> LaneState {
        assert!(n >= 3);
        LaneState {
            n,
            x: vec![[0.0; LANES]; n + 4],
            v: vec![[0.0; LANES]; n + 4],
            a: vec![[0.0; LANES]; n],
        }
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// Set lane l's state; call [`LaneState::wrap`] after the last lane.
    pub fn set_lane(&mut self, l: usize, x0: &[f64], v0: &[f64]) {
        for (j, (&xj, &vj)) in x0.iter().zip(v0).enumerate() {
            self.x[j + 2][l] = xj;
            self.v[j + 2][l] = vj;
        }
    }

    /// Refresh the ghost rows from the ring's ends.
    pub fn wrap(&mut self) {
        wrap(self.n, &mut self.x);
        wrap(self.n, &mut self.v);
    }

    /// Displacement of element i of every lane.
    #[inline]
    pub fn x(&self, i: usize) -> &Row {
        &self.x[i + 2]
    }

    /// Velocity of element i of every lane.
    #[inline]
    pub fn v(&self, i: usize) -> &Row {
        &self.v[i + 2]
    }

    /// Acceleration (springs and dampers) of element i of every lane at the last evaluation.
    #[inline]
    pub fn a(&self, i: usize) -> &Row {
        &self.a[i]
    }

    /// Evaluate the accelerations of the current state (springs and dampers only).
    pub fn evaluate(&mut self, c: &LaneCoefficients, isa: Isa) {
        accelerations(isa, c, &self.x, &self.v, &mut self.a);
    }

    /// Advance one step from the accelerations of the last [`LaneState::evaluate`] plus f/m of the
    /// lanes that are forced: `force(l)` is None for a lane without external force, else the
    /// force on every element of that lane (added to every element, as the scalar path does).
    pub fn step(
        &mut self,
        c: &LaneCoefficients,
        symplectic: bool,
        dt: f64,
        isa: Isa,
        force: &[Option<&[f64]>; LANES],
    ) {
        for (l, f) in force.iter().enumerate() {
            if let Some(f) = f {
                for (ai, fi) in self.a.iter_mut().zip(f.iter()) {
                    ai[l] += fi / c.mass[l];
                }
            }
        }
        update(isa, symplectic, dt, &mut self.x, &mut self.v, &self.a);
        self.wrap();
    }

    /// Advance one step without external force in one pass over the rows (evaluation and update
    /// fused): the same bits as [`LaneState::evaluate`] then [`LaneState::step`] with no force, but
    /// the accelerations are not kept ([`LaneState::a`] is stale afterwards).
    pub fn advance(&mut self, c: &LaneCoefficients, symplectic: bool, dt: f64, isa: Isa) {
        self.advance_steps(c, symplectic, dt, isa, 1, Taps::NONE, &mut []);
    }

    /// [`LaneState::advance`] `steps` times in one call, keeping after each step the rows `taps`
    /// names: after step j (from 0), `kept[j * taps.len()..]` holds the x of `taps.x`, then the v
    /// of `taps.v`. What a loop reads between steps (its sensors, its front detector) comes from
    /// `kept`, so the steps run back to back, each with the same operations as a single one.
    #[allow(clippy::too_many_arguments)] // the step's own arguments, then the block's
    pub fn advance_steps(
        &mut self,
        c: &LaneCoefficients,
        symplectic: bool,
        dt: f64,
        isa: Isa,
        steps: usize,
        taps: Taps<'_>,
        kept: &mut [Row],
    ) {
        assert!(
            kept.len() >= steps * taps.len(),
            "room for every step's rows"
        );
        assert!(taps.x.iter().chain(taps.v).all(|&e| e < self.n));
        // (the ghost rows are wrapped after each step, compiled with it)
        advance(
            isa,
            c,
            symplectic,
            dt,
            &mut self.x,
            &mut self.v,
            steps,
            taps,
            kept,
        );
    }

    /// [`LaneState::advance`] with `rows[i]` added to the acceleration of element i (a moving
    /// load's f/m, −0.0 where a lane is not forced): the same bits as [`LaneState::evaluate`],
    /// [`LaneState::add_accelerations`] then [`LaneState::step`] with no force, in one pass.
    pub fn advance_adding(
        &mut self,
        c: &LaneCoefficients,
        symplectic: bool,
        dt: f64,
        isa: Isa,
        rows: &[Row],
    ) {
        assert_eq!(rows.len(), self.n);
        advance_adding(isa, c, symplectic, dt, &mut self.x, &mut self.v, rows);
    }

    /// Add `rows[i]` to the accelerations of element i (the contact forces' f/m of a moving load;
    /// −0.0 where a lane is not forced, which leaves it exactly as it was).
    pub fn add_accelerations(&mut self, rows: &[Row], isa: Isa) {
        add_rows(isa, &mut self.a, rows);
    }

    /// The rows of x and v, ghost rows included (row j + 2 is element j), for a kernel that steps
    /// the state itself with [`fused_step`].
    pub(crate) fn rows_mut(&mut self) -> (&mut [Row], &mut [Row]) {
        (&mut self.x, &mut self.v)
    }

    /// Acceleration of element i of lane l under force f_i, recomputed with the scalar arithmetic
    /// of [`crate::ring::ForceLaw::acceleration`] (bit-equal to it).
    pub fn recorded_acceleration(&self, c: &LaneCoefficients, l: usize, i: usize, f_i: f64) -> f64 {
        self.a[i][l] + f_i / c.mass[l]
    }

    /// Per lane: (largest |x|, whether every x and v is finite).
    pub fn health(&self, isa: Isa) -> ([f64; LANES], [bool; LANES]) {
        let mut big = [0.0f64; LANES];
        let mut spoilt = [0.0f64; LANES];
        let rows = 2..self.n + 2;
        scan_health(
            isa,
            &self.x[rows.clone()],
            &self.v[rows],
            &mut big,
            &mut spoilt,
        );
        (big, spoilt.map(|s| s == 0.0))
    }
}

isa_variants! {
    /// The health scan's rows, in the registers of the instruction set: the largest |x| of each
    /// lane into `big`, and into `spoilt` the sum of every 0·x and 0·v, which is ±0 while each is
    /// finite and NaN from the first that is not (0·∞ and 0·NaN are NaN). Plain comparisons
    /// and adds vectorise where `f64::max` and `is_finite` into booleans did not (a tenth of the
    /// work around the fused loop); a NaN x is not taken into `big`, but `spoilt` reports it.
    fn scan_health(isa: Isa, x: &[Row], v: &[Row], big: &mut Row, spoilt: &mut Row) {
        for (xr, vr) in x.iter().zip(v) {
            for l in 0..LANES {
                let a = xr[l].abs();
                big[l] = if a > big[l] { a } else { big[l] };
                spoilt[l] += xr[l] * 0.0 + vr[l] * 0.0;
            }
        }
    }
}

#[inline(always)]
fn wrap(n: usize, s: &mut [Row]) {
    s[0] = s[n];
    s[1] = s[n + 1];
    s[n + 2] = s[2];
    s[n + 3] = s[3];
}

/// [`Vector::WIDTH`] f64 lanes (a whole row of eight, or the part of a row one register holds) in
/// the registers of one instruction set; only the operations the ring needs. Each operation rounds
/// like its scalar counterpart (IEEE add, sub, mul; no fused multiply-add).
pub(crate) trait Vector: Copy {
    /// Lanes held: [`LANES`] for a whole row, fewer for a part of one.
    const WIDTH: usize;
    /// Lanes `first..first + WIDTH` of a row (panics past its end).
    fn load_part(r: &Row, first: usize) -> Self;
    /// Store into lanes `first..first + WIDTH` of a row (panics past its end).
    fn store_part(self, r: &mut Row, first: usize);
    /// The first `WIDTH` lanes of a row: the whole row for a whole-row type.
    #[inline(always)]
    fn load(r: &Row) -> Self {
        Self::load_part(r, 0)
    }
    #[inline(always)]
    fn store(self, r: &mut Row) {
        self.store_part(r, 0)
    }
    fn splat(x: f64) -> Self;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
}

/// Any target: plain arrays (what the compiler makes of them).
#[derive(Clone, Copy)]
pub(crate) struct Portable(Row);

impl Vector for Portable {
    const WIDTH: usize = LANES;
    #[inline(always)]
    fn load_part(r: &Row, first: usize) -> Self {
        Portable(std::array::from_fn(|l| r[first + l]))
    }
    #[inline(always)]
    fn store_part(self, r: &mut Row, first: usize) {
        r[first..first + LANES].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Portable([x; LANES])
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Portable(std::array::from_fn(|l| self.0[l] + o.0[l]))
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Portable(std::array::from_fn(|l| self.0[l] - o.0[l]))
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Portable(std::array::from_fn(|l| self.0[l] * o.0[l]))
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) mod x86 {
    use super::{Row, Vector, LANES};
    use std::arch::x86_64::*;

    /// A [`Vector`] type that holds a row, or a part of one, in an array of registers, each
    /// operation the given intrinsic register by register. Where it is used, a SAFETY comment says
    /// why the intrinsics may run.
    macro_rules! vector_type {
        (
            $(#[$attr:meta])*
            $name:ident([$reg:ty; $count:literal]) {
                load: $load:ident, store: $store:ident, splat: $splat:ident,
                add: $add:ident, sub: $sub:ident, mul: $mul:ident $(,)?
            }
        ) => {
            $(#[$attr])*
            #[derive(Clone, Copy)]
            pub struct $name([$reg; $count]);

            impl $name {
                /// Lanes of one register.
                const PER: usize = std::mem::size_of::<$reg>() / std::mem::size_of::<f64>();
            }

            // the registers hold a whole number of parts of a row
            const _: () = assert!(LANES % ($count * $name::PER) == 0);

            impl Vector for $name {
                const WIDTH: usize = $count * $name::PER;
                #[inline(always)]
                fn load_part(r: &Row, first: usize) -> Self {
                    let p = r[first..first + Self::WIDTH].as_ptr();
                    // SAFETY: said where the macro is used; register k reads PER lanes of the
                    // slice of WIDTH lanes just bounds-checked, unaligned
                    $name(std::array::from_fn(|k| unsafe { $load(p.add(k * Self::PER)) }))
                }
                #[inline(always)]
                fn store_part(self, r: &mut Row, first: usize) {
                    let p = r[first..first + Self::WIDTH].as_mut_ptr();
                    for (k, v) in self.0.iter().enumerate() {
                        // SAFETY: as in load_part
                        unsafe { $store(p.add(k * Self::PER), *v) }
                    }
                }
                #[inline(always)]
                fn splat(x: f64) -> Self {
                    // SAFETY: said where the macro is used
                    $name([unsafe { $splat(x) }; $count])
                }
                #[inline(always)]
                fn add(self, o: Self) -> Self {
                    // SAFETY: said where the macro is used
                    $name(std::array::from_fn(|k| unsafe { $add(self.0[k], o.0[k]) }))
                }
                #[inline(always)]
                fn sub(self, o: Self) -> Self {
                    // SAFETY: said where the macro is used
                    $name(std::array::from_fn(|k| unsafe { $sub(self.0[k], o.0[k]) }))
                }
                #[inline(always)]
                fn mul(self, o: Self) -> Self {
                    // SAFETY: said where the macro is used
                    $name(std::array::from_fn(|k| unsafe { $mul(self.0[k], o.0[k]) }))
                }
            }
        };
    }

    // SAFETY (of the intrinsics): SSE2 is part of x86-64
    vector_type! {
        /// SSE2 (every x86-64): four registers of two lanes.
        Sse2([__m128d; 4]) {
            load: _mm_loadu_pd, store: _mm_storeu_pd, splat: _mm_set1_pd,
            add: _mm_add_pd, sub: _mm_sub_pd, mul: _mm_mul_pd,
        }
    }

    // SAFETY (of the intrinsics): SSE2 is part of x86-64
    vector_type! {
        /// SSE2, one register: two lanes of a row.
        Sse2Part([__m128d; 1]) {
            load: _mm_loadu_pd, store: _mm_storeu_pd, splat: _mm_set1_pd,
            add: _mm_add_pd, sub: _mm_sub_pd, mul: _mm_mul_pd,
        }
    }

    // SAFETY (of the intrinsics): AVX2 was detected (see the type)
    vector_type! {
        /// AVX2: two registers of four lanes. Only inlined into `#[target_feature(enable = "avx2")]`
        /// functions, which run after the CPU was seen to have AVX2.
        Avx2([__m256d; 2]) {
            load: _mm256_loadu_pd, store: _mm256_storeu_pd, splat: _mm256_set1_pd,
            add: _mm256_add_pd, sub: _mm256_sub_pd, mul: _mm256_mul_pd,
        }
    }

    // SAFETY (of the intrinsics): AVX2 was detected (see the type)
    vector_type! {
        /// AVX2, one register: four lanes of a row; inlined only where AVX2 was detected.
        Avx2Part([__m256d; 1]) {
            load: _mm256_loadu_pd, store: _mm256_storeu_pd, splat: _mm256_set1_pd,
            add: _mm256_add_pd, sub: _mm256_sub_pd, mul: _mm256_mul_pd,
        }
    }

    // SAFETY (of the intrinsics): AVX-512F was detected (see the type)
    vector_type! {
        /// AVX-512F: one register of eight lanes; inlined only where AVX-512F was detected.
        Avx512([__m512d; 1]) {
            load: _mm512_loadu_pd, store: _mm512_storeu_pd, splat: _mm512_set1_pd,
            add: _mm512_add_pd, sub: _mm512_sub_pd, mul: _mm512_mul_pd,
        }
    }
}

/// The coefficients of a lane group in registers, and the constants of the formula.
#[derive(Clone, Copy)]
struct Terms<V> {
    neg_s_f: V,
    d_f: V,
    s_n: V,
    d_n: V,
    s_b: V,
    inv_m: V,
    two: V,
    four: V,
    six: V,
}

impl<V: Vector> Terms<V> {
    /// Of lanes `first..first + V::WIDTH`.
    #[inline(always)]
    fn load(c: &LaneCoefficients, first: usize) -> Terms<V> {
        Terms {
            neg_s_f: V::load_part(&c.neg_s_f, first),
            d_f: V::load_part(&c.d_f, first),
            s_n: V::load_part(&c.s_n, first),
            d_n: V::load_part(&c.d_n, first),
            s_b: V::load_part(&c.s_b, first),
            inv_m: V::load_part(&c.inv_m, first),
            // hidden from the optimiser, which would turn 2·x into x + x: the same bits, but on
            // the adders, the busier units (a fused row is then nine adds and nine multiplies,
            // not eleven and seven)
            two: std::hint::black_box(V::splat(2.0)),
            four: V::splat(4.0),
            six: V::splat(6.0),
        }
    }

    /// [`crate::ring::uniform_formula`] on eight lanes, operation by operation in the same order:
    /// the acceleration of element i from x at i−2..i+2 (`x[0..5]`, the outer two read only with
    /// bending) and v at i−1..i+1 (`v[0..3]`).
    #[inline(always)]
    fn acceleration<const BENDING: bool>(&self, x: [V; 5], v: [V; 3]) -> V {
        let [far_m, xm, xi, xp, far_p] = x;
        let [vm, vi, vp] = v;
        // f = −s_f x − d_f v − s_n (2x − (x₋ + x₊)) − d_n (2v − (v₋ + v₊))
        let f = self
            .neg_s_f
            .mul(xi)
            .sub(self.d_f.mul(vi))
            .sub(self.s_n.mul(self.two.mul(xi).sub(xm.add(xp))))
            .sub(self.d_n.mul(self.two.mul(vi).sub(vm.add(vp))));
        let acc = f.mul(self.inv_m);
        if !BENDING {
            return acc;
        }
        // a − s_b (x₋₋ + x₊₊ − 4 (x₋ + x₊) + 6x) / m
        let near = xm.add(xp);
        let far = far_m.add(far_p);
        acc.sub(
            self.s_b
                .mul(far.sub(self.four.mul(near)).add(self.six.mul(xi)))
                .mul(self.inv_m),
        )
    }
}

/// One step of an explicit integrator on one row from its acceleration: (x, v) after the step.
#[inline(always)]
fn integrate<V: Vector, const SYMPLECTIC: bool>(dt: V, x: V, v: V, a: V) -> (V, V) {
    if SYMPLECTIC {
        let vn = v.add(dt.mul(a));
        (x.add(dt.mul(vn)), vn)
    } else {
        (x.add(dt.mul(v)), v.add(dt.mul(a)))
    }
}

/// The accelerations of every row (springs and dampers only).
#[inline(always)]
fn accelerations_body<V: Vector, const BENDING: bool>(
    c: &LaneCoefficients,
    x: &[Row],
    v: &[Row],
    a: &mut [Row],
) {
    let n = a.len();
    assert!(x.len() == n + 4 && v.len() == n + 4);
    let terms = Terms::<V>::load(c, 0);
    for i in 0..n {
        // (without bending the outer two rows are not read, and the loads go)
        let xs = std::array::from_fn(|k| V::load(&x[i + k]));
        let vs = std::array::from_fn(|k| V::load(&v[i + 1 + k]));
        terms.acceleration::<BENDING>(xs, vs).store(&mut a[i]);
    }
}

/// One step of every row without external force in one pass: evaluation and update fused, the old
/// state of the neighbours carried in registers (row i is overwritten while rows i+1, i+2 still
/// need its old value). `V` is one register: the sweep runs once per part of the rows. The same
/// operations as [`accelerations_body`] then `update`, so the same bits; the ghost rows are stale
/// afterwards (the caller wraps).
#[inline(always)]
fn advance_body<V: Vector, const BENDING: bool, const SYMPLECTIC: bool, const ADDING: bool>(
    c: &LaneCoefficients,
    dt: f64,
    x: &mut [Row],
    v: &mut [Row],
    added: &[Row],
) {
    // (checked, not wrapped: then i < n proves every row index below in range, and the sweep
    // has no bounds check left)
    let n = x.len().checked_sub(4).expect("two ghost rows at each end");
    assert!(v.len() == n + 4);
    let dt = V::splat(dt);
    for first in (0..LANES).step_by(V::WIDTH) {
        let terms = Terms::<V>::load(c, first);
        let at = |r: &Row| V::load_part(r, first);
        // the old x of rows i..i+4 and v of rows i+1..i+3 (element i is row i + 2)
        // (written out: as `[0, 1, 2, 3, 3].map(..)` it was left a call to `try_map` once this
        // body was inlined into more kernels, and the hammer's pass slowed by a third)
        let mut xs: [V; 5] = [at(&x[0]), at(&x[1]), at(&x[2]), at(&x[3]), at(&x[3])];
        let mut vs: [V; 3] = [at(&v[1]), at(&v[2]), at(&v[3])];
        for i in 0..n {
            // row i + 4 is still old: only rows up to i + 1 were written
            xs[4] = at(&x[i + 4]);
            let next_v = at(&v[i + 4]);
            let mut a = terms.acceleration::<BENDING>(xs, vs);
            if ADDING {
                // (`added` holds n rows: checked by the caller)
                a = a.add(at(&added[i]));
            }
            let (xn, vn) = integrate::<V, SYMPLECTIC>(dt, xs[2], vs[1], a);
            xn.store_part(&mut x[i + 2], first);
            vn.store_part(&mut v[i + 2], first);
            xs = [xs[1], xs[2], xs[3], xs[4], xs[4]];
            vs = [vs[1], vs[2], next_v];
        }
    }
}

#[inline(always)]
fn accelerations_inline<V: Vector>(c: &LaneCoefficients, x: &[Row], v: &[Row], a: &mut [Row]) {
    if c.bending {
        accelerations_body::<V, true>(c, x, v, a)
    } else {
        accelerations_body::<V, false>(c, x, v, a)
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) type Baseline = x86::Sse2;
#[cfg(not(target_arch = "x86_64"))]
pub(crate) type Baseline = Portable;
#[cfg(target_arch = "x86_64")]
pub(crate) type BaselinePart = x86::Sse2Part;
#[cfg(not(target_arch = "x86_64"))]
pub(crate) type BaselinePart = Portable;

isa_variants! {
    fn accelerations<V>(isa: Isa, c: &LaneCoefficients, x: &[Row], v: &[Row], a: &mut [Row]) {
        accelerations_inline::<V>(c, x, v, a)
    }
}

isa_variants! {
    fn update<V>(isa: Isa, symplectic: bool, dt: f64, x: &mut [Row], v: &mut [Row], a: &[Row]) {
        let n = a.len();
        let (x, v) = (&mut x[2..n + 2], &mut v[2..n + 2]);
        let dt = V::splat(dt);
        for ((xr, vr), ar) in x.iter_mut().zip(v.iter_mut()).zip(a) {
            let (xo, vo, ao) = (V::load(xr), V::load(vr), V::load(ar));
            let (xn, vn) = if symplectic {
                integrate::<V, true>(dt, xo, vo, ao)
            } else {
                integrate::<V, false>(dt, xo, vo, ao)
            };
            xn.store(xr);
            vn.store(vr);
        }
    }
}

/// `steps` fused steps back to back, the ghost rows wrapped after each and the rows of `taps` kept
/// (see [`LaneState::advance_steps`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn advance_steps_body<V: Vector, const BENDING: bool, const SYMPLECTIC: bool>(
    c: &LaneCoefficients,
    dt: f64,
    x: &mut [Row],
    v: &mut [Row],
    steps: usize,
    taps: Taps<'_>,
    kept: &mut [Row],
) {
    let width = taps.len();
    for step in 0..steps {
        fused_step::<V, BENDING, SYMPLECTIC, false>(c, dt, x, v, &[]);
        if width > 0 {
            keep_taps(taps, x, v, &mut kept[step * width..(step + 1) * width]);
        }
    }
}

/// One fused step of the rows `x` and `v` (ghost rows included; `added` as in
/// [`LaneState::advance_adding`] when `ADDING`), then the ghost rows wrapped: the step of
/// [`LaneState::advance_steps`], for a kernel of the caller's instruction set (`P` one register)
/// that does more between its steps.
#[inline(always)]
pub(crate) fn fused_step<
    P: Vector,
    const BENDING: bool,
    const SYMPLECTIC: bool,
    const ADDING: bool,
>(
    c: &LaneCoefficients,
    dt: f64,
    x: &mut [Row],
    v: &mut [Row],
    added: &[Row],
) {
    advance_body::<P, BENDING, SYMPLECTIC, ADDING>(c, dt, x, v, added);
    let n = x.len() - 4;
    wrap(n, x);
    wrap(n, v);
}

/// Copy the rows `taps` names from the rows `x` and `v` (ghost rows included) into `kept`.
#[inline(always)]
pub(crate) fn keep_taps(taps: Taps<'_>, x: &[Row], v: &[Row], kept: &mut [Row]) {
    let (kept_x, kept_v) = kept.split_at_mut(taps.x.len());
    for (k, &e) in kept_x.iter_mut().zip(taps.x) {
        *k = x[e + 2];
    }
    for (k, &e) in kept_v.iter_mut().zip(taps.v) {
        *k = v[e + 2];
    }
}

isa_variants! {
    #[allow(clippy::too_many_arguments)]
    fn advance<V, P>(isa: Isa, c: &LaneCoefficients, symplectic: bool, dt: f64, x: &mut [Row], v: &mut [Row], steps: usize, taps: Taps<'_>, kept: &mut [Row]) {
        // one register per value: the window and the coefficients stay in registers (two AVX2
        // registers per row would not fit in sixteen)
        match (c.bending, symplectic) {
            (false, true) => advance_steps_body::<P, false, true>(c, dt, x, v, steps, taps, kept),
            (true, true) => advance_steps_body::<P, true, true>(c, dt, x, v, steps, taps, kept),
            (false, false) => advance_steps_body::<P, false, false>(c, dt, x, v, steps, taps, kept),
            (true, false) => advance_steps_body::<P, true, false>(c, dt, x, v, steps, taps, kept),
        }
    }
}

isa_variants! {
    fn advance_adding<V, P>(isa: Isa, c: &LaneCoefficients, symplectic: bool, dt: f64, x: &mut [Row], v: &mut [Row], added: &[Row]) {
        advance_rows::<P, true>(c, symplectic, dt, x, v, added);
    }
}

/// The body of [`advance_adding`]: the fused pass, then the ghost rows wrapped.
#[inline(always)]
fn advance_rows<P: Vector, const ADDING: bool>(
    c: &LaneCoefficients,
    symplectic: bool,
    dt: f64,
    x: &mut [Row],
    v: &mut [Row],
    added: &[Row],
) {
    match (c.bending, symplectic) {
        (false, true) => fused_step::<P, false, true, ADDING>(c, dt, x, v, added),
        (true, true) => fused_step::<P, true, true, ADDING>(c, dt, x, v, added),
        (false, false) => fused_step::<P, false, false, ADDING>(c, dt, x, v, added),
        (true, false) => fused_step::<P, true, false, ADDING>(c, dt, x, v, added),
    }
}

isa_variants! {
    fn add_rows<V>(isa: Isa, a: &mut [Row], rows: &[Row]) {
        for (ar, fr) in a.iter_mut().zip(rows) {
            V::load(ar).add(V::load(fr)).store(ar);
        }
    }
}

/// The portable variant (arrays only), kept to test the others against.
#[cfg_attr(not(test), allow(dead_code))]
fn accelerations_portable(c: &LaneCoefficients, x: &[Row], v: &[Row], a: &mut [Row]) {
    accelerations_inline::<Portable>(c, x, v, a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ring::uniform_acceleration;

    fn rings(bending: bool) -> [Uniform; LANES] {
        std::array::from_fn(|l| Uniform {
            mass: 0.05 + 0.001 * l as f64,
            s_f: 1.2e4 * (1.0 + 0.03 * l as f64),
            d_f: 0.3 * l as f64,
            s_n: 2.0e5 / (1.0 + 0.1 * l as f64),
            d_n: 0.7,
            s_b: if bending { 40.0 * (l + 1) as f64 } else { 0.0 },
        })
    }

    fn isas() -> Vec<Isa> {
        let mut isas = vec![Isa::Baseline];
        if Isa::best() != Isa::Baseline {
            isas.push(Isa::Avx2);
        }
        if Isa::best() == Isa::Avx512 {
            isas.push(Isa::Avx512);
        }
        isas
    }

    fn start(n: usize, s: &mut LaneState) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let mut xs = Vec::new();
        let mut vs = Vec::new();
        for l in 0..LANES {
            let x: Vec<f64> = (0..n).map(|i| ((i * 7 + l) as f64 * 0.37).sin()).collect();
            let v: Vec<f64> = (0..n).map(|i| ((i * 3 + l) as f64 * 0.91).cos()).collect();
            s.set_lane(l, &x, &v);
            xs.push(x);
            vs.push(v);
        }
        s.wrap();
        (xs, vs)
    }

    #[test]
    fn the_health_scan_finds_each_lanes_largest_x_and_anything_not_finite() {
        // on each instruction set: the largest |x| of each lane, and a NaN or an infinity in x or
        // in v (in the first row, the last, or between) spoils exactly its own lane
        let n = 13;
        for isa in isas() {
            let mut s = LaneState::new(n);
            let (xs, _) = start(n, &mut s);
            let (big, finite) = s.health(isa);
            for l in 0..LANES {
                let want = xs[l].iter().fold(0.0f64, |a, b| a.max(b.abs()));
                assert_eq!(big[l].to_bits(), want.to_bits(), "{isa:?} lane {l}");
            }
            assert_eq!(finite, [true; LANES], "{isa:?}");
            let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
            for (l, (i, x_not_v)) in [(0, true), (n - 1, false), (5, true), (7, false)]
                .into_iter()
                .enumerate()
            {
                let value = bad[l % bad.len()];
                let (mut x, mut v) = (xs[l].clone(), vec![0.0; n]);
                if x_not_v {
                    x[i] = value;
                } else {
                    v[i] = value;
                }
                s.set_lane(l, &x, &v);
            }
            let (_, finite) = s.health(isa);
            let want: [bool; LANES] = std::array::from_fn(|l| l >= 4);
            assert_eq!(finite, want, "{isa:?}");
        }
    }

    #[test]
    fn every_isa_steps_each_lane_like_the_scalar_ring() {
        for (n, bending, symplectic) in [
            (11, false, true),
            (11, true, true),
            (3, true, true),
            (72, false, false),
            (5, true, false),
        ] {
            let u = rings(bending);
            let c = LaneCoefficients::new(&u);
            let dt = 2e-5;
            for isa in isas() {
                let mut s = LaneState::new(n);
                let (mut xs, mut vs) = start(n, &mut s);
                let force: Vec<f64> = (0..n).map(|i| if i == 2 { 3.0 } else { 0.0 }).collect();
                for step in 0..40 {
                    // forced, unforced in two passes, then twice the fused pass
                    let forced = step % 4 == 0;
                    if step % 4 < 2 {
                        s.evaluate(&c, isa);
                        let mut f: [Option<&[f64]>; LANES] = [None; LANES];
                        f[1] = forced.then_some(force.as_slice());
                        s.step(&c, symplectic, dt, isa, &f);
                    } else {
                        s.advance(&c, symplectic, dt, isa);
                    }
                    for l in 0..LANES {
                        let mut a = vec![0.0; n];
                        uniform_acceleration(&u[l], &xs[l], &vs[l], &mut a);
                        if l == 1 && forced {
                            for (ai, fi) in a.iter_mut().zip(&force) {
                                *ai += fi / u[l].mass;
                            }
                        }
                        for i in 0..n {
                            if symplectic {
                                vs[l][i] += dt * a[i];
                                xs[l][i] += dt * vs[l][i];
                            } else {
                                xs[l][i] += dt * vs[l][i];
                                vs[l][i] += dt * a[i];
                            }
                        }
                        for i in 0..n {
                            let what = format!("{isa:?} n={n} bending={bending} l={l} i={i}");
                            assert_eq!(s.x(i)[l].to_bits(), xs[l][i].to_bits(), "{what}");
                            assert_eq!(s.v(i)[l].to_bits(), vs[l][i].to_bits(), "{what}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn steps_in_one_call_are_the_single_steps_and_keep_each_steps_rows() {
        // advance_steps over blocks of 1, 2, 5 and 13 steps against that many advance calls, on
        // each instruction set, with and without bending, both integrators: the same state, and
        // after each step the x rows of elements 0, n - 1, 3 (twice) and the v rows of 1, n - 2
        let n = 14;
        let (tap_x, tap_v) = ([0, n - 1, 3, 3], [1, n - 2]);
        let taps = Taps {
            x: &tap_x,
            v: &tap_v,
        };
        for (bending, symplectic) in [(false, true), (true, true), (false, false), (true, false)] {
            let c = LaneCoefficients::new(&rings(bending));
            for isa in isas() {
                let (mut blocked, mut single) = (LaneState::new(n), LaneState::new(n));
                start(n, &mut blocked);
                start(n, &mut single);
                for steps in [1, 2, 5, 13] {
                    let mut kept = vec![[f64::NAN; LANES]; steps * taps.len()];
                    blocked.advance_steps(&c, symplectic, 2e-5, isa, steps, taps, &mut kept);
                    for rows in kept.chunks_exact(taps.len()) {
                        single.advance(&c, symplectic, 2e-5, isa);
                        let want = tap_x.iter().map(|&e| single.x(e));
                        let want = want.chain(tap_v.iter().map(|&e| single.v(e)));
                        for (got, want) in rows.iter().zip(want) {
                            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{isa:?}");
                        }
                    }
                    for i in 0..n {
                        assert_eq!(
                            blocked.x(i).map(f64::to_bits),
                            single.x(i).map(f64::to_bits)
                        );
                        assert_eq!(
                            blocked.v(i).map(f64::to_bits),
                            single.v(i).map(f64::to_bits)
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn the_fused_pass_adding_rows_equals_evaluate_add_step() {
        // rows of f/m with −0.0 (adds nothing) and +0.0 (turns a −0.0 into +0.0) among them
        for (n, bending, symplectic) in [(11, false, true), (7, true, true), (9, true, false)] {
            let c = LaneCoefficients::new(&rings(bending));
            let rows: Vec<Row> = (0..n)
                .map(|i| {
                    std::array::from_fn(|l| match (i + l) % 3 {
                        0 => -0.0,
                        1 => 0.0,
                        _ => ((i * 5 + l) as f64 * 0.3).sin() * 40.0,
                    })
                })
                .collect();
            for isa in isas() {
                let mut fused = LaneState::new(n);
                start(n, &mut fused);
                let mut apart = fused.clone();
                for _ in 0..12 {
                    fused.advance_adding(&c, symplectic, 2e-5, isa, &rows);
                    apart.evaluate(&c, isa);
                    apart.add_accelerations(&rows, isa);
                    apart.step(&c, symplectic, 2e-5, isa, &[None; LANES]);
                }
                for i in 0..n + 4 {
                    let what = format!("{isa:?} n={n} bending={bending} row {i}");
                    assert_eq!(
                        fused.x[i].map(f64::to_bits),
                        apart.x[i].map(f64::to_bits),
                        "{what}"
                    );
                    assert_eq!(
                        fused.v[i].map(f64::to_bits),
                        apart.v[i].map(f64::to_bits),
                        "{what}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_portable_variant_equals_the_baseline() {
        for bending in [false, true] {
            let n = 9;
            let c = LaneCoefficients::new(&rings(bending));
            let mut s = LaneState::new(n);
            start(n, &mut s);
            let mut a = vec![[0.0; LANES]; n];
            accelerations_portable(&c, &s.x, &s.v, &mut a);
            s.evaluate(&c, Isa::Baseline);
            for (i, row) in a.iter().enumerate() {
                for (l, ail) in row.iter().enumerate() {
                    assert_eq!(ail.to_bits(), s.a(i)[l].to_bits());
                }
            }
        }
    }

    #[test]
    #[should_panic(expected = "mixes rings")]
    fn a_group_does_not_mix_bending_and_not() {
        let mut u = rings(false);
        u[3].s_b = 1.0;
        LaneCoefficients::new(&u);
    }
}
