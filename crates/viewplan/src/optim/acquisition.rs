//! Expected improvement, the acquisition function of the BO of design §6 (maximisation).

/// Standard normal CDF.
fn norm_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// Standard normal PDF.
fn norm_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Expected improvement over `best` of a Gaussian prediction (maximisation).
pub fn expected_improvement(mu: f64, sigma: f64, best: f64, xi: f64) -> f64 {
    if sigma <= 1e-12 {
        return (mu - best - xi).max(0.0);
    }
    let z = (mu - best - xi) / sigma;
    (mu - best - xi) * norm_cdf(z) + sigma * norm_pdf(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expected_improvement_by_hand() {
        // No uncertainty: the plain improvement.
        assert_eq!(expected_improvement(1.0, 0.0, 0.5, 0.0), 0.5);
        assert_eq!(expected_improvement(0.2, 0.0, 0.5, 0.0), 0.0);
        // μ = best, σ = 1: EI = φ(0) = 1/√(2π).
        let e = expected_improvement(0.0, 1.0, 0.0, 0.0);
        assert!((e - 1.0 / (2.0 * std::f64::consts::PI).sqrt()).abs() < 1e-12);
        // More uncertainty at the same mean is worth more.
        assert!(expected_improvement(0.0, 2.0, 0.0, 0.0) > e);
    }
}
