//! Structure-of-arrays complex arithmetic over one SIMD register of
//! frequencies, for the batched generated solvers.
//!
//! Every operation takes the [`Simd`] token of the instruction set chosen at
//! run time ([`for_each_batch`]) and is written with its vector operations
//! (fused multiply-add where the unit has one), so the kernel's vectorisation
//! does not depend on the auto-vectoriser, which measured up to 5x slower
//! when the code around the kernel changed. A batch holds `S::F64_LANES`
//! frequencies: 8 with AVX-512, 4 with AVX2, 2 with NEON, 1 on the portable
//! path. Lanes never interact: a lane whose pivot fails the test is marked and
//! recomputed by the caller, the others stay exact.

/// The SIMD crate whose tokens select an instruction set (`pulp::Scalar`,
/// `pulp::x86::V3`, …) for [`for_each_batch_on`].
pub use pulp;
pub use pulp::Simd;
use pulp::{bytemuck, WithSimd};

/// The most frequencies a batch holds on any instruction set (AVX-512).
pub const LANES: usize = 8;

/// One complex value per lane, as separate real and imaginary registers.
pub struct CLanes<S: Simd> {
    /// Real parts.
    pub re: S::f64s,
    /// Imaginary parts.
    pub im: S::f64s,
}

impl<S: Simd> Clone for CLanes<S> {
    #[inline(always)]
    fn clone(&self) -> Self {
        *self
    }
}

impl<S: Simd> Copy for CLanes<S> {}

impl<S: Simd> core::fmt::Debug for CLanes<S> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("CLanes")
            .field("re", &self.re)
            .field("im", &self.im)
            .finish()
    }
}

/// Runs `kernel` compiled for the widest SIMD instruction set this CPU
/// supports (AVX-512, AVX2+FMA, or the portable baseline), detected at run
/// time. Pass an `#[inline(always)]` closure so its body is compiled inside
/// each variant.
#[inline(always)]
pub fn dispatch<R>(kernel: impl FnOnce() -> R) -> R {
    pulp::Arch::new().dispatch(kernel)
}

/// One batch of a batched solver: results at the `out.len()` frequencies of
/// `w` (a partial batch repeats its last frequency in the lanes left over).
pub trait BatchKernel {
    /// One result per frequency.
    type Item;
    /// Fills `out` (at most `S::F64_LANES` items) from the frequencies `w`.
    fn batch<S: Simd>(&self, simd: S, w: S::f64s, out: &mut [Self::Item]);
}

/// Runs `kernel` over `omegas` and `out` (as many as both hold) in batches of
/// one register of frequencies, compiled for and run on the widest SIMD unit
/// this CPU has. Implement [`BatchKernel::batch`] `#[inline(always)]`.
#[inline(always)]
pub fn for_each_batch<K: BatchKernel>(omegas: &[f64], out: &mut [K::Item], kernel: &K) {
    pulp::Arch::new().dispatch(batches(omegas, out, kernel))
}

/// [`for_each_batch`] on the instruction set of `simd` instead of the widest
/// one: to compare instruction sets, or to get the same rounding on machines
/// with different SIMD units (e.g. `pulp::Scalar` everywhere).
#[inline(always)]
pub fn for_each_batch_on<S: Simd, K: BatchKernel>(
    simd: S,
    omegas: &[f64],
    out: &mut [K::Item],
    kernel: &K,
) {
    simd.vectorize(batches(omegas, out, kernel))
}

#[inline(always)]
fn batches<'a, K: BatchKernel>(
    omegas: &'a [f64],
    out: &'a mut [K::Item],
    kernel: &'a K,
) -> impl WithSimd<Output = ()> + 'a {
    struct Batches<'a, K: BatchKernel> {
        omegas: &'a [f64],
        out: &'a mut [K::Item],
        kernel: &'a K,
    }
    impl<K: BatchKernel> WithSimd for Batches<'_, K> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) {
            let len = self.omegas.len().min(self.out.len());
            let (omegas, out) = (&self.omegas[..len], &mut self.out[..len]);
            for (w, o) in omegas
                .chunks(S::F64_LANES)
                .zip(out.chunks_mut(S::F64_LANES))
            {
                self.kernel.batch(simd, padded(simd, w), o);
            }
        }
    }
    Batches {
        omegas,
        out,
        kernel,
    }
}

/// A batched kernel whose results go out as rows of complex values, stored from its
/// registers: the generated solvers'
/// [`FrequencyResponse::outputs_batched`](crate::FrequencyResponse::outputs_batched).
pub trait RowKernel {
    /// Values a row holds.
    const ROW: usize;
    /// The rows of the first `count` frequencies of `w` (at most `S::F64_LANES`) into `rows`
    /// (`count` rows of [`RowKernel::ROW`] values); the first of them whose values are not all
    /// finite, if one is. Implement `#[inline(always)]`.
    fn rows<S: Simd>(
        &self,
        simd: S,
        w: S::f64s,
        rows: &mut [crate::Complex64],
        count: usize,
    ) -> Option<usize>;
}

/// Runs `kernel` over `omegas` into `out`, one row of [`RowKernel::ROW`] values per
/// frequency (as many rows as both hold), compiled for the widest SIMD unit this CPU has,
/// stores and finiteness tests included; the index of the first frequency whose values are
/// not all finite, if one is (the rows after it are then unspecified).
#[inline(always)]
pub fn for_each_row<K: RowKernel>(
    omegas: &[f64],
    out: &mut [crate::Complex64],
    kernel: &K,
) -> Option<usize> {
    struct Rows<'a, K: RowKernel> {
        omegas: &'a [f64],
        out: &'a mut [crate::Complex64],
        kernel: &'a K,
    }
    impl<K: RowKernel> WithSimd for Rows<'_, K> {
        type Output = Option<usize>;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Option<usize> {
            if K::ROW == 0 {
                return None;
            }
            let batches = self
                .omegas
                .chunks(S::F64_LANES)
                .zip(self.out.chunks_mut(S::F64_LANES * K::ROW));
            for (b, (w, rows)) in batches.enumerate() {
                let count = w.len().min(rows.len() / K::ROW);
                if let Some(l) = self.kernel.rows(simd, padded(simd, w), rows, count) {
                    return Some(b * S::F64_LANES + l);
                }
            }
            None
        }
    }
    pulp::Arch::new().dispatch(Rows {
        omegas,
        out,
        kernel,
    })
}

/// The instruction set [`dispatch`] selects on this CPU, for reports.
pub fn instruction_set() -> &'static str {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        match pulp::Arch::new() {
            pulp::Arch::V4(_) => "x86-64-v4 (AVX-512)",
            pulp::Arch::V3(_) => "x86-64-v3 (AVX2, FMA)",
            _ => "portable scalar",
        }
    }
    #[cfg(target_arch = "aarch64")]
    {
        "aarch64 NEON"
    }
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64", target_arch = "aarch64")))]
    {
        "portable scalar"
    }
}

/// The same value in every lane.
#[inline(always)]
pub fn splat<S: Simd>(simd: S, v: f64) -> S::f64s {
    simd.splat_f64s(v)
}

/// Up to `S::F64_LANES` values, the last repeated into the lanes left over
/// (a partial batch computes those lanes and the caller discards them).
#[inline(always)]
pub fn padded<S: Simd>(simd: S, values: &[f64]) -> S::f64s {
    if values.len() >= S::F64_LANES {
        return simd.partial_load_f64s(&values[..S::F64_LANES]);
    }
    let mut full = [values.last().copied().unwrap_or(0.0); LANES];
    full[..values.len()].copy_from_slice(values);
    simd.partial_load_f64s(&full[..S::F64_LANES.min(LANES)])
}

/// Lane `l` of `v`.
#[inline(always)]
pub fn lane<S: Simd>(v: &S::f64s, l: usize) -> f64 {
    bytemuck::cast_slice::<S::f64s, f64>(core::slice::from_ref(v))[l]
}

/// Lane `l` of values [`CLanes::interleaved`].
#[inline(always)]
pub fn complex_lane<S: Simd>(pair: &[S::f64s; 2], l: usize) -> crate::Complex64 {
    let values = bytemuck::cast_slice::<S::f64s, f64>(pair);
    let c = interleaved_position::<S>(l);
    crate::Complex64::new(values[2 * c], values[2 * c + 1])
}

/// The first `count` lanes of values [`CLanes::interleaved`] into every `stride`-th value
/// of `out`, lane l at `out[l * stride]`: a full register in a loop the compiler unrolls,
/// each lane's place in the pair folded.
///
/// # Panics
/// If `out` is too short for the lanes.
#[inline(always)]
pub fn store_strided<S: Simd>(
    pair: &[S::f64s; 2],
    out: &mut [crate::Complex64],
    stride: usize,
    count: usize,
) {
    if count == S::F64_LANES {
        for l in 0..S::F64_LANES {
            out[l * stride] = complex_lane::<S>(pair, l);
        }
    } else {
        for l in 0..count {
            out[l * stride] = complex_lane::<S>(pair, l);
        }
    }
}

/// The lanes of two outputs' values `a` and `b` into `out`, lane l's pair at
/// `out[l * stride]` and `out[l * stride + 1]`: for a full register one interleave of the
/// four registers, each lane's two values then one group of four; else each output's
/// lanes as [`store_strided`] for the first `count` lanes.
///
/// # Panics
/// If `out` is too short for the lanes.
#[inline(always)]
pub fn store_strided_pairs<S: Simd>(
    simd: S,
    a: &CLanes<S>,
    b: &CLanes<S>,
    out: &mut [crate::Complex64],
    stride: usize,
    count: usize,
) {
    if count == S::F64_LANES {
        let groups = simd.interleave_shfl_f64s([a.re, a.im, b.re, b.im]);
        let values = bytemuck::cast_slice::<S::f64s, f64>(&groups);
        for l in 0..S::F64_LANES {
            let g = 4 * interleaved4_position::<S>(l);
            let pair = &mut out[l * stride..l * stride + 2];
            pair[0] = crate::Complex64::new(values[g], values[g + 1]);
            pair[1] = crate::Complex64::new(values[g + 2], values[g + 3]);
        }
    } else {
        store_strided::<S>(&a.interleaved(simd), out, stride, count);
        store_strided::<S>(&b.interleaved(simd), &mut out[1..], stride, count);
    }
}

/// Where lane `l`'s group of four values sits in pulp's interleave of four registers: on
/// x86-64-v4 each half of the lanes in the order 0, 2, 1, 3, sequentially elsewhere. Read
/// off the token's type, which the compiler folds; the unit test checks it against pulp's
/// interleave on every instruction set of the CPU.
#[inline(always)]
pub fn interleaved4_position<S: Simd>(l: usize) -> usize {
    if S::F64_LANES == 8 && v4_order::<S>() {
        (l & 4) | ((l & 1) << 1) | ((l >> 1) & 1)
    } else {
        l
    }
}

#[inline(always)]
#[cfg_attr(
    not(any(target_arch = "x86", target_arch = "x86_64")),
    allow(clippy::extra_unused_type_parameters)
)]
fn v4_order<S: Simd>() -> bool {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        core::any::TypeId::of::<S>() == core::any::TypeId::of::<pulp::x86::V4>()
    }
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
    {
        false
    }
}

/// Where lane `l` sits among the complex values of [`CLanes::interleaved`]:
/// pulp interleaves two registers in unpack order on x86-64-v3/v4 (lanes 0,
/// 2, 4, … then 1, 3, 5, …), sequentially elsewhere (the two agree up to two
/// lanes). Read off the token's type, which the compiler folds; the unit test
/// checks it against pulp's interleave on every instruction set of the CPU.
#[inline(always)]
pub fn interleaved_position<S: Simd>(l: usize) -> usize {
    let n = S::F64_LANES;
    if n > 2 && unpack_order::<S>() {
        (l % 2) * (n / 2) + l / 2
    } else {
        l
    }
}

#[inline(always)]
// Elsewhere the order does not depend on the token.
#[cfg_attr(
    not(any(target_arch = "x86", target_arch = "x86_64")),
    allow(clippy::extra_unused_type_parameters)
)]
fn unpack_order<S: Simd>() -> bool {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        use core::any::TypeId;
        let token = TypeId::of::<S>();
        token == TypeId::of::<pulp::x86::V3>() || token == TypeId::of::<pulp::x86::V4>()
    }
    #[cfg(not(any(target_arch = "x86", target_arch = "x86_64")))]
    {
        false
    }
}

/// Every lane set: the pivot tests' starting value.
#[inline(always)]
pub fn all_ok<S: Simd>(simd: S) -> S::m64s {
    let one = simd.splat_f64s(1.0);
    simd.less_than_or_equal_f64s(one, one)
}

/// Whether every lane of the mask is set.
#[inline(always)]
pub fn all_lanes<S: Simd>(simd: S, ok: S::m64s) -> bool {
    simd.first_true_m64s(simd.xor_m64s(ok, all_ok(simd))) >= S::F64_LANES
}

/// Whether lane `l` of the mask is set.
#[inline(always)]
pub fn lane_ok<S: Simd>(simd: S, ok: S::m64s, l: usize) -> bool {
    let flags = simd.select_f64s(ok, simd.splat_f64s(1.0), simd.splat_f64s(0.0));
    lane::<S>(&flags, l) != 0.0
}

/// `a * b` per lane.
#[inline(always)]
pub fn mul<S: Simd>(simd: S, a: S::f64s, b: S::f64s) -> S::f64s {
    simd.mul_f64s(a, b)
}

/// `a * c` per lane, `c` shared.
#[inline(always)]
pub fn scale<S: Simd>(simd: S, a: S::f64s, c: f64) -> S::f64s {
    simd.mul_f64s(a, simd.splat_f64s(c))
}

/// `k - x * m` per lane: a stiffness-minus-inertia entry at x = ω².
#[inline(always)]
pub fn k_minus_xm<S: Simd>(simd: S, k: f64, m: f64, x: S::f64s) -> S::f64s {
    simd.negate_mul_add_e_f64s(x, simd.splat_f64s(m), simd.splat_f64s(k))
}

/// `a + x (b + x c)` per lane.
#[inline(always)]
pub fn quadratic<S: Simd>(simd: S, a: f64, b: f64, c: f64, x: S::f64s) -> S::f64s {
    let inner = simd.mul_add_e_f64s(x, simd.splat_f64s(c), simd.splat_f64s(b));
    simd.mul_add_e_f64s(x, inner, simd.splat_f64s(a))
}

/// `-x * m` per lane.
#[inline(always)]
pub fn neg_scale<S: Simd>(simd: S, x: S::f64s, m: f64) -> S::f64s {
    simd.mul_f64s(x, simd.splat_f64s(-m))
}

impl<S: Simd> CLanes<S> {
    /// Zero in every lane.
    #[inline(always)]
    pub fn zero(simd: S) -> CLanes<S> {
        let zero = simd.splat_f64s(0.0);
        CLanes { re: zero, im: zero }
    }

    /// From real and imaginary parts.
    #[inline(always)]
    pub fn new(re: S::f64s, im: S::f64s) -> CLanes<S> {
        CLanes { re, im }
    }

    /// |z|² per lane.
    #[inline(always)]
    pub fn norm_sqr(&self, simd: S) -> S::f64s {
        simd.mul_add_e_f64s(self.re, self.re, simd.mul_f64s(self.im, self.im))
    }

    /// `self * other` per lane.
    #[inline(always)]
    pub fn mul(&self, simd: S, other: &CLanes<S>) -> CLanes<S> {
        CLanes {
            re: simd.negate_mul_add_e_f64s(self.im, other.im, simd.mul_f64s(self.re, other.re)),
            im: simd.mul_add_e_f64s(self.re, other.im, simd.mul_f64s(self.im, other.re)),
        }
    }

    /// `self *= other` per lane.
    #[inline(always)]
    pub fn mul_assign(&mut self, simd: S, other: &CLanes<S>) {
        *self = self.mul(simd, other);
    }

    /// `self -= a * b` per lane: the update of the factorisation and substitutions.
    #[inline(always)]
    pub fn sub_mul(&mut self, simd: S, a: &CLanes<S>, b: &CLanes<S>) {
        let re = simd.negate_mul_add_e_f64s(a.re, b.re, self.re);
        let im = simd.negate_mul_add_e_f64s(a.re, b.im, self.im);
        self.re = simd.mul_add_e_f64s(a.im, b.im, re);
        self.im = simd.negate_mul_add_e_f64s(a.im, b.re, im);
    }

    /// `self += a * b` per lane: a term of the driving-point force.
    #[inline(always)]
    pub fn add_mul(&mut self, simd: S, a: &CLanes<S>, b: &CLanes<S>) {
        let re = simd.mul_add_e_f64s(a.re, b.re, self.re);
        let im = simd.mul_add_e_f64s(a.re, b.im, self.im);
        self.re = simd.negate_mul_add_e_f64s(a.im, b.im, re);
        self.im = simd.mul_add_e_f64s(a.im, b.re, im);
    }

    /// `self -= a * x` per lane, `x` real per lane (the −ω² of an inertia sum).
    #[inline(always)]
    pub fn sub_real_lanes(&mut self, simd: S, a: &CLanes<S>, x: S::f64s) {
        self.re = simd.negate_mul_add_e_f64s(a.re, x, self.re);
        self.im = simd.negate_mul_add_e_f64s(a.im, x, self.im);
    }

    /// `self += a * c` per lane with a real coefficient `c` shared by the lanes.
    #[inline(always)]
    pub fn add_scaled(&mut self, simd: S, a: &CLanes<S>, c: f64) {
        let c = simd.splat_f64s(c);
        self.re = simd.mul_add_e_f64s(a.re, c, self.re);
        self.im = simd.mul_add_e_f64s(a.im, c, self.im);
    }

    /// `self += c` per lane, `c` real and shared (the offset of a motion relative to the
    /// input).
    #[inline(always)]
    pub fn add_real(&mut self, simd: S, c: f64) {
        self.re = simd.add_f64s(self.re, simd.splat_f64s(c));
    }

    /// `self += a · (iω)^power` per lane, for a power in −2..=2 (a term of an output over
    /// the input's velocity or acceleration, or of a damper's or a mass's force).
    #[inline(always)]
    pub fn add_jw_power(&mut self, simd: S, a: &CLanes<S>, w: S::f64s, power: i8) {
        match power {
            1 => {
                self.re = simd.negate_mul_add_e_f64s(a.im, w, self.re);
                self.im = simd.mul_add_e_f64s(a.re, w, self.im);
            }
            2 => {
                let w2 = simd.mul_f64s(w, w);
                self.re = simd.negate_mul_add_e_f64s(a.re, w2, self.re);
                self.im = simd.negate_mul_add_e_f64s(a.im, w2, self.im);
            }
            -1 => {
                self.re = simd.add_f64s(self.re, simd.div_f64s(a.im, w));
                self.im = simd.sub_f64s(self.im, simd.div_f64s(a.re, w));
            }
            -2 => {
                let w2 = simd.mul_f64s(w, w);
                self.re = simd.sub_f64s(self.re, simd.div_f64s(a.re, w2));
                self.im = simd.sub_f64s(self.im, simd.div_f64s(a.im, w2));
            }
            _ => {
                self.re = simd.add_f64s(self.re, a.re);
                self.im = simd.add_f64s(self.im, a.im);
            }
        }
    }

    /// 1 / self per lane, unchecked (a force input's driving-point force from its point's
    /// motion; a zero motion gives inf, which sends the lane to the scalar solve).
    #[inline(always)]
    pub fn recip(&self, simd: S) -> CLanes<S> {
        let d = self.norm_sqr(simd);
        CLanes {
            re: simd.div_f64s(self.re, d),
            im: simd.div_f64s(simd.neg_f64s(self.im), d),
        }
    }

    /// `a * c` per lane, `c` real and shared.
    #[inline(always)]
    pub fn scaled(simd: S, a: &CLanes<S>, c: f64) -> CLanes<S> {
        CLanes {
            re: scale(simd, a.re, c),
            im: scale(simd, a.im, c),
        }
    }

    /// 1 / self per lane, clearing `ok` in every lane where the pivot is not
    /// safe by [`crate::pivot_norm_above`]'s rule against `floor`: the
    /// column's squared scale (or an upper bound of it) times
    /// [`crate::PIVOT_TOLERANCE_SQ`].
    #[inline(always)]
    pub fn recip_checked(&self, simd: S, floor: S::f64s, ok: &mut S::m64s) -> CLanes<S> {
        let p = self.norm_sqr(simd);
        // The rule of crate::pivot_norm_above, lane by lane.
        let finite = simd.less_than_f64s(p, simd.splat_f64s(f64::INFINITY));
        let large = simd.greater_than_f64s(p, floor);
        *ok = simd.and_m64s(*ok, simd.and_m64s(finite, large));
        let r = simd.div_f64s(simd.splat_f64s(1.0), p);
        CLanes {
            re: simd.mul_f64s(self.re, r),
            im: simd.mul_f64s(simd.neg_f64s(self.im), r),
        }
    }

    /// The lanes as consecutive complex numbers (re, im, re, im, …), for
    /// [`complex_lane`]: one shuffle per register instead of two scalar
    /// reads per lane.
    #[inline(always)]
    pub fn interleaved(&self, simd: S) -> [S::f64s; 2] {
        simd.interleave_shfl_f64s([self.re, self.im])
    }

    /// Lane `l` as a scalar.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> crate::Complex64 {
        crate::Complex64::new(lane::<S>(&self.re, l), lane::<S>(&self.im, l))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Complex64;

    fn lanes<S: Simd>(simd: S, f: impl Fn(usize) -> Complex64) -> CLanes<S> {
        let mut re = [0.0; LANES];
        let mut im = [0.0; LANES];
        for l in 0..S::F64_LANES {
            re[l] = f(l).re;
            im[l] = f(l).im;
        }
        CLanes::new(
            simd.partial_load_f64s(&re[..S::F64_LANES]),
            simd.partial_load_f64s(&im[..S::F64_LANES]),
        )
    }

    fn check_operations<S: Simd>(simd: S) {
        let a = lanes(simd, |l| Complex64::new(1.5 + l as f64, -0.25 * l as f64));
        let b = lanes(simd, |l| {
            Complex64::new(-2.0 + 0.5 * l as f64, 3.0 - l as f64)
        });
        let mut c = lanes(simd, |l| Complex64::new(0.1 * l as f64, 7.0));
        let prod = a.mul(simd, &b);
        let before = c;
        c.sub_mul(simd, &a, &b);
        let mut ok = all_ok(simd);
        let floor = scale(simd, b.norm_sqr(simd), crate::PIVOT_TOLERANCE_SQ);
        let inv = b.recip_checked(simd, floor, &mut ok);
        let mut scaled = before;
        scaled.add_scaled(simd, &a, -0.5);
        for l in 0..S::F64_LANES {
            let (x, y, z) = (a.lane(l), b.lane(l), before.lane(l));
            assert!((prod.lane(l) - x * y).norm() <= 1e-15 * (x * y).norm());
            assert!((c.lane(l) - (z - x * y)).norm() <= 1e-14);
            assert!((inv.lane(l) - y.inv()).norm() <= 1e-15 * y.inv().norm());
            assert!((scaled.lane(l) - (z - 0.5 * x)).norm() <= 1e-15 * 8.0);
            assert!(lane_ok(simd, ok, l));
        }
    }

    fn check_pivot_marks<S: Simd>(simd: S) {
        let bad = |l: usize| match l % 4 {
            1 => Complex64::new(1e-12, 0.0),
            2 => Complex64::new(f64::NAN, 0.5),
            3 => Complex64::new(f64::INFINITY, 0.5),
            _ => Complex64::new(1.0 + l as f64, 0.5),
        };
        let d = lanes(simd, bad);
        let mut ok = all_ok(simd);
        d.recip_checked(simd, splat(simd, crate::PIVOT_TOLERANCE_SQ), &mut ok);
        for l in 0..S::F64_LANES {
            assert_eq!(
                lane_ok(simd, ok, l),
                crate::pivot_ok(bad(l), 1.0),
                "lane {l}"
            );
            assert_eq!(lane_ok(simd, ok, l), l % 4 == 0, "lane {l}");
        }
    }

    fn check_batches<S: Simd>(simd: S) {
        struct Double;
        impl BatchKernel for Double {
            type Item = f64;
            fn batch<T: Simd>(&self, simd: T, w: T::f64s, out: &mut [f64]) {
                let twice = simd.add_f64s(w, w);
                for (l, o) in out.iter_mut().enumerate() {
                    *o = lane::<T>(&twice, l);
                }
            }
        }
        let _ = simd;
        for n in [0, 1, 3, 8, 9, 17] {
            let omegas: [f64; 17] = core::array::from_fn(|i| i as f64 + 0.5);
            let mut out = [-1.0; 19];
            for_each_batch(&omegas[..n], &mut out[..n + 2], &Double);
            for (i, o) in out[..n + 2].iter().enumerate() {
                let expected = if i < n { 2.0 * omegas[i] } else { -1.0 };
                assert_eq!(*o, expected, "n = {n}, i = {i}");
            }
        }
        let p = padded(simd, &[1.0, 2.0]);
        for l in 0..S::F64_LANES {
            assert_eq!(lane::<S>(&p, l), if l == 0 { 1.0 } else { 2.0 });
        }
    }

    fn check_interleave<S: Simd>(simd: S) {
        let x = lanes(simd, |l| Complex64::new(l as f64 + 0.25, -(l as f64) - 0.5));
        let y = lanes(simd, |l| Complex64::new(-(l as f64) * 3.0, l as f64 + 7.0));
        let pair = x.interleaved(simd);
        let n = S::F64_LANES;
        for l in 0..n {
            assert_eq!(complex_lane::<S>(&pair, l), x.lane(l), "lane {l} of {n}");
        }
        // Full and partial registers, a pair and a single output, into rows of 3 values.
        for count in [n, n.saturating_sub(1).max(1)] {
            let mut out = [Complex64::new(f64::NAN, 0.0); 3 * LANES];
            store_strided_pairs(simd, &x, &y, &mut out, 3, count);
            store_strided::<S>(&pair, &mut out[2..], 3, count);
            for l in 0..n {
                let row = &out[3 * l..3 * l + 3];
                if l < count {
                    assert_eq!(row, [x.lane(l), y.lane(l), x.lane(l)], "lane {l} of {n}");
                } else {
                    assert!(
                        row.iter().all(|v| v.re.is_nan()),
                        "lane {l} of {n} untouched"
                    );
                }
            }
        }
    }

    /// Runs a generic check with the portable tokens of 1, 4 and 8 lanes, the
    /// instruction set dispatch chooses, and every x86 level this CPU has.
    macro_rules! on_every_width {
        ($check:ident) => {{
            struct Check;
            impl WithSimd for Check {
                type Output = ();
                fn with_simd<S: Simd>(self, simd: S) {
                    $check(simd)
                }
            }
            Check.with_simd(pulp::Scalar::new());
            // Portable tokens of 4 and 8 lanes (pulp's sequential interleave).
            Check.with_simd(pulp::Scalar256b);
            Check.with_simd(pulp::Scalar512b);
            pulp::Arch::new().dispatch(Check);
            #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
            {
                if let Some(v3) = pulp::x86::V3::try_new() {
                    Simd::vectorize(v3, Check);
                }
                if let Some(v4) = pulp::x86::V4::try_new() {
                    Simd::vectorize(v4, Check);
                }
            }
        }};
    }

    #[test]
    fn operations_match_scalar_complex_arithmetic() {
        on_every_width!(check_operations);
    }

    #[test]
    fn unsafe_pivots_are_marked_per_lane() {
        on_every_width!(check_pivot_marks);
    }

    #[test]
    fn interleaved_lanes_are_found_on_every_instruction_set() {
        on_every_width!(check_interleave);
    }

    #[test]
    fn batches_cover_every_frequency_once() {
        on_every_width!(check_batches);
    }
}
