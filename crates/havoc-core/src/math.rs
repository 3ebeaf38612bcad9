//! Scalar functions for generated code, from libm so they work without std.

/// Sine; exact (0 or ±1) at whole multiples of π/2 such as 90 or 180 deg.
/// Not inlined: generated code calls it once per matrix entry that has it,
/// and a copy per call site grew the embedded example's code by half.
pub fn sin(x: f64) -> f64 {
    match quarter_turns(x) {
        Some(q) => [0.0, 1.0, 0.0, -1.0][q],
        None => libm::sin(x),
    }
}

/// Cosine; exact (0 or ±1) at whole multiples of π/2 such as 90 or 180 deg.
/// Not inlined, as [`sin`].
pub fn cos(x: f64) -> f64 {
    match quarter_turns(x) {
        Some(q) => [1.0, 0.0, -1.0, 0.0][q],
        None => libm::cos(x),
    }
}

/// For an angle within a few units in the last place of a nonzero whole
/// multiple k of π/2, k mod 4. The rounding of π leaves sin(180 deg) at
/// 1.2e-16 instead of 0, which gives outputs that vanish by symmetry at such
/// a posture a value of 1e-16 and a meaningless phase; within that rounding
/// the angle is the multiple. Zero is left to libm, which is exact there.
#[inline]
fn quarter_turns(x: f64) -> Option<usize> {
    let q = x / core::f64::consts::FRAC_PI_2;
    let k = libm::round(q);
    if k == 0.0 || libm::fabs(k) > 1e6 || libm::fabs(q - k) > 4.0 * f64::EPSILON * libm::fabs(k) {
        return None;
    }
    Some((k as i64).rem_euclid(4) as usize)
}

/// Tangent.
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// Square root.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Natural exponential.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// Absolute value.
#[inline]
pub fn abs(x: f64) -> f64 {
    libm::fabs(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn whole_quarter_turns_are_exact() {
        for deg in [90.0f64, 180.0, 270.0, 360.0, -90.0, -180.0, 450.0, 720.0] {
            let x = deg.to_radians();
            let (s, c) = (sin(x), cos(x));
            let (ls, lc) = (libm::sin(x), libm::cos(x));
            assert_eq!(s, libm::round(ls), "sin {deg}");
            assert_eq!(c, libm::round(lc), "cos {deg}");
            assert!(libm::fabs(s - ls) < 1e-15 && libm::fabs(c - lc) < 1e-15);
        }
        assert_eq!(sin(PI), 0.0);
        assert_eq!(cos(PI / 2.0), 0.0);
    }

    #[test]
    fn other_angles_are_libms() {
        for x in [1e-300, 1e-9, 0.1, 1.0, 1.4, 2.0, 3.0, 100.0, 1e7] {
            assert_eq!(sin(x), libm::sin(x), "{x}");
            assert_eq!(cos(x), libm::cos(x), "{x}");
        }
        // Near, but not within rounding of, a quarter turn.
        let near = core::f64::consts::FRAC_PI_2 * (1.0 + 1e-12);
        assert_eq!(cos(near), libm::cos(near));
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
        // One hundred ulps off 90 deg is an angle of its own.
        let off = f64::from_bits((PI / 2.0).to_bits() + 100);
        assert_eq!(cos(off), libm::cos(off));
        assert!(cos(off) != 0.0);
    }
}
