//! The ISO 5349-1 hand-arm frequency weighting Wh (the same filter as ISO 8041),
//! from its analogue definition: band limiting Hb(s) times weighting Hw(s).

use num_complex::Complex64;

/// Lower band-limit corner, 10^0.8 Hz.
pub const F1: f64 = 6.309_573_444_801_933;
/// Upper band-limit corner, 10^3.1 Hz.
pub const F2: f64 = 1_258.925_411_794_167_2;
/// Band-limiting quality factor.
pub const Q1: f64 = 0.71;
/// Weighting corner f3 = f4 = 100/2π Hz.
pub const F3: f64 = 15.915_494_309_189_533;
/// Weighting quality factor.
pub const Q4: f64 = 0.64;

/// Nominal one-third-octave band centres 6.3 Hz to 1250 Hz (ISO 5349-1 bands).
pub const BAND_CENTRES: [f64; 24] = [
    6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0,
    200.0, 250.0, 315.0, 400.0, 500.0, 630.0, 800.0, 1000.0, 1250.0,
];

/// The exact centre frequency of a nominal one-third-octave band, 10^(n/10) Hz.
pub fn exact_centre(nominal: f64) -> f64 {
    let n = libm::round(10.0 * libm::log10(nominal));
    libm::pow(10.0, n / 10.0)
}

/// The complex weighting Hb(s)·Hw(s) at frequency f (Hz), s = j2πf.
pub fn response(f: f64) -> Complex64 {
    let tau = 2.0 * core::f64::consts::PI;
    let s = Complex64::new(0.0, tau * f);
    let (w1, w2, w3, w4) = (tau * F1, tau * F2, tau * F3, tau * F3);
    let hb =
        s * s * (w2 * w2) / ((s * s + s * (w1 / Q1) + w1 * w1) * (s * s + s * (w2 / Q1) + w2 * w2));
    let hw = (s + w3) * (w4 * w4) / ((s * s + s * (w4 / Q4) + w4 * w4) * w3);
    hb * hw
}

/// The weighting factor |Wh(f)|.
pub fn factor(f: f64) -> f64 {
    response(f).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// STANDARDS.md's published factors, matched by the filter to about 1 %.
    const PUBLISHED: [f64; 24] = [
        0.727, 0.873, 0.951, 0.958, 0.896, 0.782, 0.647, 0.519, 0.411, 0.324, 0.256, 0.202, 0.160,
        0.127, 0.101, 0.0799, 0.0634, 0.0503, 0.0398, 0.0314, 0.0245, 0.0186, 0.0135, 0.00894,
    ];

    #[test]
    fn matches_the_published_band_factors_within_two_percent() {
        for (fc, want) in BAND_CENTRES.iter().zip(PUBLISHED) {
            let got = factor(exact_centre(*fc));
            assert!((got - want).abs() / want < 0.02, "{fc} Hz: {got} vs {want}");
        }
    }
}
