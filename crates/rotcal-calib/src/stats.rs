//! Small statistics helpers for the uncertainty outputs: Student's t for standard deviations
//! estimated from few residuals.

/// Two-sided coverage of ±3σ under a normal distribution, `erf(3 / √2)`.
pub const THREE_SIGMA_COVERAGE: f64 = 0.997_300_203_936_740;

/// `P(|T| ≤ x)` for Student's t with `nu >= 1` degrees of freedom (the finite series for an
/// integer `nu`, Abramowitz & Stegun 26.7.3–4).
pub fn student_t_two_sided(x: f64, nu: usize) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let nu = nu.max(1);
    let theta = (x / (nu as f64).sqrt()).atan();
    let (s, c) = theta.sin_cos();
    let c2 = c * c;
    if nu % 2 == 1 {
        // (2/π) (θ + sin θ cos θ (1 + 2/3 cos² θ + … + 2·4…(ν−3) / (1·3…(ν−2)) cos^(ν−3) θ))
        let mut sum = 0.0;
        if nu > 1 {
            let mut term = 1.0;
            sum = 1.0;
            let mut k = 2;
            while k < nu - 1 {
                term *= k as f64 / (k + 1) as f64 * c2;
                sum += term;
                k += 2;
            }
        }
        (2.0 / std::f64::consts::PI * (theta + s * c * sum)).min(1.0)
    } else {
        // sin θ (1 + 1/2 cos² θ + … + 1·3…(ν−3) / (2·4…(ν−2)) cos^(ν−2) θ)
        let mut term = 1.0;
        let mut sum = 1.0;
        let mut k = 1;
        while k < nu - 1 {
            term *= k as f64 / (k + 1) as f64 * c2;
            sum += term;
            k += 2;
        }
        (s * sum).min(1.0)
    }
}

/// The factor `k` by which a standard deviation estimated with `nu` degrees of freedom is
/// multiplied so that ±3 kσ̂ covers [`THREE_SIGMA_COVERAGE`] of Student's t (as ±3σ does for
/// a known σ): `k = t_ν⁻¹((1 + 0.9973) / 2) / 3`, 1.63 for ν = 6, 1.08 for ν = 30, → 1.
pub fn three_sigma_factor(nu: usize) -> f64 {
    static TABLE: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    let nu = nu.max(1);
    if nu <= SERIES_LIMIT {
        // The exact factors are computed once (about a millisecond for the table).
        let table = TABLE.get_or_init(|| (0..=SERIES_LIMIT).map(exact_factor).collect());
        return table[nu];
    }
    exact_factor(nu)
}

/// Up to this many degrees of freedom the factor comes from the series; above it from the
/// Cornish–Fisher expansion.
const SERIES_LIMIT: usize = 200;

/// [`three_sigma_factor`] computed afresh.
fn exact_factor(nu: usize) -> f64 {
    let nu = nu.max(1);
    if nu > SERIES_LIMIT {
        // Cornish–Fisher expansion of the t quantile about the normal one (error < 1e-6).
        let z: f64 = 3.0;
        let n = nu as f64;
        let t = z
            + (z.powi(3) + z) / (4.0 * n)
            + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * n * n);
        return t / 3.0;
    }
    let (mut lo, mut hi) = (3.0, 3.0);
    while student_t_two_sided(hi, nu) < THREE_SIGMA_COVERAGE {
        hi *= 2.0;
    }
    // The bracket is a few units wide: 48 halvings reach 1e-13.
    for _ in 0..48 {
        let mid = 0.5 * (lo + hi);
        if student_t_two_sided(mid, nu) < THREE_SIGMA_COVERAGE {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi) / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_distribution_matches_tabulated_values() {
        // P(|T| ≤ x) from the tables: t_{0.975} = 12.706 (ν = 1), 2.447 (6), 2.228 (10),
        // 2.042 (30); t_{0.995} = 3.707 (6).
        for (x, nu, p) in [
            (12.706, 1, 0.95),
            (2.447, 6, 0.95),
            (2.228, 10, 0.95),
            (2.042, 30, 0.95),
            (3.707, 6, 0.99),
            (4.303, 2, 0.95),
            (3.182, 3, 0.95),
        ] {
            let got = student_t_two_sided(x, nu);
            assert!((got - p).abs() < 2e-4, "ν = {nu}: {got} vs {p}");
        }
        // Large ν tends to the normal: ±3 covers 99.73 %.
        assert!((student_t_two_sided(3.0, 200) - THREE_SIGMA_COVERAGE).abs() < 5e-4);
    }

    #[test]
    fn three_sigma_factor_is_continuous_and_tends_to_one() {
        let k6 = three_sigma_factor(6);
        assert!((student_t_two_sided(3.0 * k6, 6) - THREE_SIGMA_COVERAGE).abs() < 1e-9);
        assert!(k6 > 1.5 && k6 < 1.8, "{k6}");
        // The expansion used above 200 degrees of freedom against the exact series.
        for nu in [201, 250, 400] {
            let k = three_sigma_factor(nu);
            let p = student_t_two_sided(3.0 * k, nu);
            assert!((p - THREE_SIGMA_COVERAGE).abs() < 1e-7, "ν = {nu}: {p}");
        }
        assert!(three_sigma_factor(100_000) < 1.0001);
        let mut last = f64::INFINITY;
        for nu in 1..60 {
            let k = three_sigma_factor(nu);
            assert!(k < last && k > 1.0, "ν = {nu}: {k}");
            last = k;
        }
    }
}
