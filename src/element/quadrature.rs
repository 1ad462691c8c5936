//! Gauss–Legendre quadrature on the unit interval `[0, 1]`.
//!
//! The element integrates over the parameter square `(ξ, η) ∈ [0,1]²`, so the
//! rules are mapped from `[-1, 1]` once here and tensorised by the caller.

/// Nodes and weights of the `n`-point Gauss–Legendre rule on `[0, 1]`.
///
/// The rule integrates polynomials of degree `≤ 2n − 1` exactly; the weights
/// sum to 1. Nodes are found by Newton iteration on the Legendre polynomial
/// `P_n` (accurate to round-off for any practical `n`), so arbitrary orders can
/// be requested instead of relying on a hard-coded table.
///
/// # Panics
/// If `n == 0`.
pub fn gauss_legendre_01(n: usize) -> (Vec<f64>, Vec<f64>) {
    assert!(n > 0, "quadrature order must be at least 1");
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // Tricomi-type initial guess, converges in a handful of iterations.
        let mut t = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre_and_derivative(n, t);
            dp = d;
            let dt = p / d;
            t -= dt;
            if dt.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre_and_derivative(n, t);
        if d != 0.0 {
            dp = d;
        }
        let w = 2.0 / ((1.0 - t * t) * dp * dp);
        // Symmetric pair on [-1,1] mapped to [0,1]: x = (1 + t)/2, w/2.
        nodes[i] = 0.5 * (1.0 - t);
        nodes[n - 1 - i] = 0.5 * (1.0 + t);
        weights[i] = 0.5 * w;
        weights[n - 1 - i] = 0.5 * w;
    }
    (nodes, weights)
}

/// `(P_n(t), P_n'(t))` by the three-term recurrence.
fn legendre_and_derivative(n: usize, t: f64) -> (f64, f64) {
    let mut p0 = 1.0;
    let mut p1 = t;
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * t * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (t * p1 - p0) / (t * t - 1.0);
    (p1, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_monomials_exactly() {
        for n in 1..=8 {
            let (x, w) = gauss_legendre_01(n);
            for deg in 0..(2 * n) {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
                let exact = 1.0 / (deg as f64 + 1.0);
                assert!((q - exact).abs() < 1e-14, "n={n} deg={deg}: {q} vs {exact}");
            }
            // Degree 2n must not be exact (for small n, where the error is
            // visible): otherwise the rule is not what we think.
            if n > 4 {
                continue;
            }
            let deg = 2 * n;
            let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(deg as i32)).sum();
            assert!((q - 1.0 / (deg as f64 + 1.0)).abs() > 1e-10);
        }
        for n in 1..=8 {
            let (x, _) = gauss_legendre_01(n);
            assert!(x.iter().all(|&v| v > 0.0 && v < 1.0));
        }
    }
}
