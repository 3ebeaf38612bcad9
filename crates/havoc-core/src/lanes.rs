//! Structure-of-arrays complex arithmetic over [`LANES`] frequencies at once,
//! for the batched generated solvers.
//!
//! Every operation is a fixed-length loop over the lanes, `#[inline(always)]`,
//! so that inside [`dispatch`] (compiled once per instruction set, chosen at run
//! time) LLVM turns each one into a few vector instructions of the widest unit
//! the CPU has. Lanes never interact: a lane whose pivot fails the test is
//! marked and recomputed by the caller, the others stay exact.

// Lane loops index several arrays by the same lane; that reads best as `l`.
#![allow(clippy::needless_range_loop)]

/// Frequencies per batch: one AVX-512 register of f64, two AVX2 registers.
pub const LANES: usize = 8;

/// One real value per lane.
pub type Real = [f64; LANES];

/// One complex value per lane, as separate real and imaginary arrays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CLanes {
    /// Real parts.
    pub re: Real,
    /// Imaginary parts.
    pub im: Real,
}

/// Runs `kernel` compiled for the widest SIMD instruction set this CPU
/// supports (AVX-512, AVX2+FMA, or the portable baseline), detected at run
/// time. Pass an `#[inline(always)]` closure so its body is compiled inside
/// each variant.
#[inline(always)]
pub fn dispatch<R>(kernel: impl FnOnce() -> R) -> R {
    pulp::Arch::new().dispatch(kernel)
}

/// Runs `kernel` over `omegas` and `out` (as many as both hold) in batches
/// of [`LANES`], each batch's frequencies [`padded`] to full width, inside
/// [`dispatch`]. Pass an `#[inline(always)]` closure.
#[inline(always)]
pub fn for_each_batch<T>(omegas: &[f64], out: &mut [T], mut kernel: impl FnMut(&Real, &mut [T])) {
    let len = omegas.len().min(out.len());
    let (omegas, out) = (&omegas[..len], &mut out[..len]);
    dispatch(
        #[inline(always)]
        || {
            for (w, o) in omegas.chunks(LANES).zip(out.chunks_mut(LANES)) {
                kernel(&padded(w), o);
            }
        },
    )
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
pub fn splat(v: f64) -> Real {
    [v; LANES]
}

/// Up to [`LANES`] values, the last repeated into the lanes left over (a
/// partial batch computes those lanes and the caller discards them).
#[inline(always)]
pub fn padded(values: &[f64]) -> Real {
    let last = values.last().copied().unwrap_or(0.0);
    core::array::from_fn(|l| values.get(l).copied().unwrap_or(last))
}

/// `a * b` per lane.
#[inline(always)]
pub fn mul(a: &Real, b: &Real) -> Real {
    core::array::from_fn(|l| a[l] * b[l])
}

/// `a * c` per lane, `c` shared.
#[inline(always)]
pub fn scale(a: &Real, c: f64) -> Real {
    core::array::from_fn(|l| a[l] * c)
}

/// `k - x * m` per lane: a stiffness-minus-inertia entry at x = ω².
#[inline(always)]
pub fn k_minus_xm(k: f64, m: f64, x: &Real) -> Real {
    core::array::from_fn(|l| k - x[l] * m)
}

/// `a + x (b + x c)` per lane.
#[inline(always)]
pub fn quadratic(a: f64, b: f64, c: f64, x: &Real) -> Real {
    core::array::from_fn(|l| a + x[l] * (b + x[l] * c))
}

/// `-x * m` per lane.
#[inline(always)]
pub fn neg_scale(x: &Real, m: f64) -> Real {
    core::array::from_fn(|l| -(x[l] * m))
}

impl CLanes {
    /// Zero in every lane.
    pub const ZERO: CLanes = CLanes {
        re: [0.0; LANES],
        im: [0.0; LANES],
    };

    /// From real and imaginary parts.
    #[inline(always)]
    pub fn new(re: Real, im: Real) -> CLanes {
        CLanes { re, im }
    }

    /// A real value per lane.
    #[inline(always)]
    pub fn real(re: Real) -> CLanes {
        CLanes {
            re,
            im: [0.0; LANES],
        }
    }

    /// An imaginary value per lane.
    #[inline(always)]
    pub fn imag(im: Real) -> CLanes {
        CLanes {
            re: [0.0; LANES],
            im,
        }
    }

    /// |z|² per lane.
    #[inline(always)]
    pub fn norm_sqr(&self) -> Real {
        core::array::from_fn(|l| self.re[l] * self.re[l] + self.im[l] * self.im[l])
    }

    /// Adds |self|² to `acc` per lane.
    #[inline(always)]
    pub fn add_norm_sqr_to(&self, acc: &mut Real) {
        for l in 0..LANES {
            acc[l] += self.re[l] * self.re[l] + self.im[l] * self.im[l];
        }
    }

    /// `self * other` per lane.
    #[inline(always)]
    pub fn mul(&self, other: &CLanes) -> CLanes {
        CLanes {
            re: core::array::from_fn(|l| self.re[l] * other.re[l] - self.im[l] * other.im[l]),
            im: core::array::from_fn(|l| self.re[l] * other.im[l] + self.im[l] * other.re[l]),
        }
    }

    /// `self *= other` per lane.
    #[inline(always)]
    pub fn mul_assign(&mut self, other: &CLanes) {
        *self = self.mul(other);
    }

    /// `self -= a * b` per lane: the update of the factorisation and substitutions.
    #[inline(always)]
    pub fn sub_mul(&mut self, a: &CLanes, b: &CLanes) {
        for l in 0..LANES {
            let re = a.re[l] * b.re[l] - a.im[l] * b.im[l];
            let im = a.re[l] * b.im[l] + a.im[l] * b.re[l];
            self.re[l] -= re;
            self.im[l] -= im;
        }
    }

    /// `self += a * c` per lane with a real coefficient `c` shared by the lanes.
    #[inline(always)]
    pub fn add_scaled(&mut self, a: &CLanes, c: f64) {
        for l in 0..LANES {
            self.re[l] += a.re[l] * c;
            self.im[l] += a.im[l] * c;
        }
    }

    /// `a * c` per lane, `c` real and shared.
    #[inline(always)]
    pub fn scaled(a: &CLanes, c: f64) -> CLanes {
        CLanes {
            re: scale(&a.re, c),
            im: scale(&a.im, c),
        }
    }

    /// 1 / self per lane, clearing `ok` in every lane where the pivot is not
    /// safe by [`crate::pivot_ok`]'s rule against `scale_sq`, the column's
    /// squared scale or an upper bound of it.
    #[inline(always)]
    pub fn recip_checked(&self, scale_sq: &Real, ok: &mut [bool; LANES]) -> CLanes {
        let mut out = CLanes::ZERO;
        for l in 0..LANES {
            let p = self.re[l] * self.re[l] + self.im[l] * self.im[l];
            ok[l] &= crate::pivot_norm_ok(p, scale_sq[l]);
            let r = 1.0 / p;
            out.re[l] = self.re[l] * r;
            out.im[l] = -(self.im[l] * r);
        }
        out
    }

    /// Lane `l` as a scalar.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> crate::Complex64 {
        crate::Complex64::new(self.re[l], self.im[l])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Complex64;

    fn lanes(f: impl Fn(usize) -> Complex64) -> CLanes {
        CLanes {
            re: core::array::from_fn(|l| f(l).re),
            im: core::array::from_fn(|l| f(l).im),
        }
    }

    #[test]
    fn operations_match_scalar_complex_arithmetic() {
        let a = lanes(|l| Complex64::new(1.5 + l as f64, -0.25 * l as f64));
        let b = lanes(|l| Complex64::new(-2.0 + 0.5 * l as f64, 3.0 - l as f64));
        let mut c = lanes(|l| Complex64::new(0.1 * l as f64, 7.0));
        let prod = a.mul(&b);
        let before = c;
        c.sub_mul(&a, &b);
        let mut ok = [true; LANES];
        let inv = b.recip_checked(&b.norm_sqr(), &mut ok);
        for l in 0..LANES {
            let (x, y) = (a.lane(l), b.lane(l));
            assert!((prod.lane(l) - x * y).norm() <= 1e-15 * (x * y).norm());
            assert!((c.lane(l) - (before.lane(l) - x * y)).norm() <= 1e-14);
            assert!((inv.lane(l) - y.inv()).norm() <= 1e-15 * y.inv().norm());
            assert!(ok[l]);
        }
    }

    #[test]
    fn unsafe_pivots_are_marked_per_lane() {
        let mut d = lanes(|l| Complex64::new(1.0 + l as f64, 0.5));
        d.re[2] = 1e-12;
        d.im[2] = 0.0;
        d.re[5] = f64::NAN;
        d.re[6] = f64::INFINITY;
        let mut ok = [true; LANES];
        d.recip_checked(&splat(1.0), &mut ok);
        for (l, &lane_ok) in ok.iter().enumerate() {
            let scalar = crate::pivot_ok(d.lane(l), 1.0);
            assert_eq!(lane_ok, scalar, "lane {l}");
            assert_eq!(lane_ok, ![2, 5, 6].contains(&l), "lane {l}");
        }
    }
}
