//! The crease law M(φ): anti-deployment moment per unit crease length (N·m/m) as a function of the
//! unilateral deployment angle φ = θ/2 (rad) (paper §2.1, Eq. 2).
//!
//! Laws are tables (CSV: φ in degrees, M in N·m/m) interpolated with the monotone piecewise-cubic
//! Hermite scheme of Fritsch & Carlson (1980): C¹, no overshoot between samples of a monotone curve,
//! and an exact derivative dM/dφ for Newton tangents. Outside the table the law is extended linearly
//! with the end slopes. The zero-moment angle φ0 (stress-free fold) is a property of the law, found
//! as the root of the interpolant.

use std::fmt;
use std::path::Path;

use super::contact::Contact;

/// Errors of loading or checking a crease law.
#[derive(Debug, Clone, PartialEq)]
pub enum LawError {
    Parse { line: usize, message: String },
    TooFewPoints(usize),
    NotIncreasing { line: usize },
    NoZeroMoment,
    Io(String),
}

impl fmt::Display for LawError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LawError::Parse { line, message } => write!(f, "crease law line {line}: {message}"),
            LawError::TooFewPoints(n) => {
                write!(f, "crease law needs at least 2 points, has {n}")
            }
            LawError::NotIncreasing { line } => {
                write!(f, "crease law line {line}: φ must be strictly increasing")
            }
            LawError::NoZeroMoment => write!(
                f,
                "crease law has no zero-moment angle (M must change sign from negative to positive)"
            ),
            LawError::Io(m) => write!(f, "crease law: {m}"),
        }
    }
}
impl std::error::Error for LawError {}

/// The root of `g` in [lo, hi] by bisection, until the bracket is narrower than `tol` (at most
/// 200 halvings), evaluating `g` once per halving; None when g(lo) and g(hi) have the same sign.
/// (The crease law's zero-moment angle; the Z-fold strip reference.)
pub fn bisect(g: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64) -> Option<f64> {
    let mut g_lo = g(lo);
    if g_lo * g(hi) > 0.0 {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let g_mid = g(mid);
        if g_lo * g_mid <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
            g_lo = g_mid;
        }
        if hi - lo < tol {
            break;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The default law, calibrated to the two numbers the paper gives (see README): zero-moment angle
/// θ0 = 9.4° (φ0 = 4.7°), linear elastic stiffness k_e up to φy = φ0 + 5°, then an exponential
/// approach to a plastic plateau Mp with hardening slope k_h:
/// M = My + (Mp − My)(1 − exp(−(k_e − k_h)(φ − φy)/(Mp − My))) + k_h(φ − φy), My = k_e(φy − φ0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalyticLaw {
    /// Zero-moment unilateral angle φ0 (rad). Default 4.7°.
    pub phi0: f64,
    /// Elastic stiffness k_e (N·m/(m·rad)). Default 2.0.
    pub k_elastic: f64,
    /// Width of the elastic range φy − φ0 (rad). Default 5°.
    pub elastic_range: f64,
    /// Plateau moment Mp (N·m/m). Default 0.534.
    pub m_plastic: f64,
    /// Hardening slope k_h (N·m/(m·rad)). Default 0.05.
    pub k_hardening: f64,
}

impl Default for AnalyticLaw {
    fn default() -> Self {
        AnalyticLaw {
            phi0: 4.7_f64.to_radians(),
            k_elastic: 2.0,
            elastic_range: 5.0_f64.to_radians(),
            m_plastic: 0.534,
            k_hardening: 0.05,
        }
    }
}

impl AnalyticLaw {
    /// (M, dM/dφ) at φ (rad).
    pub fn eval(&self, phi: f64) -> (f64, f64) {
        let phiy = self.phi0 + self.elastic_range;
        if phi <= phiy {
            return (self.k_elastic * (phi - self.phi0), self.k_elastic);
        }
        let my = self.k_elastic * self.elastic_range;
        let dm = self.m_plastic - my;
        let x = phi - phiy;
        let e = (-(self.k_elastic - self.k_hardening) * x / dm).exp();
        (
            my + dm * (1.0 - e) + self.k_hardening * x,
            (self.k_elastic - self.k_hardening) * e + self.k_hardening,
        )
    }

    /// Samples for the default CSV: φ from 0° to 180°, finer where the curvature of M is.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("# Default crease law M(phi), calibrated to the paper's theta0 = 9.4 deg and F1(gamma1 = 4.14 deg) = 12.72-12.73 N\n# (see README). Columns: unilateral angle phi (deg), moment per unit crease length M (N*m/m).\nphi_deg,M_N_m_per_m\n");
        let phiy_deg = (self.phi0 + self.elastic_range).to_degrees();
        let mut grid: Vec<f64> = Vec::new();
        let mut x = 0.0;
        while x < phiy_deg - 1e-9 {
            grid.push(x);
            x += 0.5;
        }
        grid.push(phiy_deg);
        let mut x = phiy_deg;
        while x < 60.0 {
            x += 0.1;
            grid.push(x);
        }
        while x < 180.0 - 1e-9 {
            x += 0.5;
            grid.push(x.min(180.0));
        }
        for g in grid {
            let (m, _) = self.eval(g.to_radians());
            s.push_str(&format!("{:.6},{:.12}\n", g, m));
        }
        s
    }
}

/// A tabulated crease law with monotone cubic Hermite interpolation.
#[derive(Clone, Debug, PartialEq)]
pub struct CreaseLaw {
    /// Sample angles φ_k (rad), strictly increasing.
    phi: Vec<f64>,
    /// Moments M_k (N·m/m).
    m: Vec<f64>,
    /// Fritsch–Carlson slopes at the samples (N·m/(m·rad)).
    slope: Vec<f64>,
    /// ∫ M dφ from φ_0 (the first sample) to φ_k (N·m/m·rad), exact for the cubic pieces.
    cumulative: Vec<f64>,
    /// Zero-moment angle φ0 (rad).
    zero_phi: f64,
    /// The facets' contact at closing, added to the law in terms of θ ([`Contact`]).
    contact: Contact,
}

impl CreaseLaw {
    /// The shipped default law (the analytic one sampled as in `fmu/scenes/crease_law.csv`).
    pub fn default_law() -> CreaseLaw {
        CreaseLaw::from_csv_str(&AnalyticLaw::default().to_csv()).expect("default law is valid")
    }

    pub fn from_csv_file(path: &Path) -> Result<CreaseLaw, LawError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| LawError::Io(format!("{}: {e}", path.display())))?;
        CreaseLaw::from_csv_str(&text)
    }

    /// Parses `phi_deg,M` rows; `#` comments, blank lines and one non-numeric header are skipped.
    pub fn from_csv_str(text: &str) -> Result<CreaseLaw, LawError> {
        let mut phi = Vec::new();
        let mut m = Vec::new();
        let mut header_seen = false;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = line.split(',').map(str::trim).collect();
            if cols.len() != 2 {
                return Err(LawError::Parse {
                    line: i + 1,
                    message: format!("expected 2 columns (phi_deg, M), found {}", cols.len()),
                });
            }
            let parsed = (cols[0].parse::<f64>(), cols[1].parse::<f64>());
            let (a, b) = match parsed {
                (Ok(a), Ok(b)) => (a, b),
                _ if !header_seen && phi.is_empty() => {
                    header_seen = true;
                    continue;
                }
                _ => {
                    return Err(LawError::Parse {
                        line: i + 1,
                        message: format!("not a number pair: {line:?}"),
                    })
                }
            };
            if !a.is_finite() || !b.is_finite() {
                return Err(LawError::Parse {
                    line: i + 1,
                    message: "non-finite value".into(),
                });
            }
            let a = a.to_radians();
            if let Some(&last) = phi.last() {
                if a <= last {
                    return Err(LawError::NotIncreasing { line: i + 1 });
                }
            }
            phi.push(a);
            m.push(b);
        }
        CreaseLaw::from_samples(phi, m)
    }

    /// Builds the interpolant from samples (φ in rad, M in N·m/m).
    pub fn from_samples(phi: Vec<f64>, m: Vec<f64>) -> Result<CreaseLaw, LawError> {
        let n = phi.len();
        if n < 2 || m.len() != n {
            return Err(LawError::TooFewPoints(n));
        }
        let delta: Vec<f64> = (0..n - 1)
            .map(|k| (m[k + 1] - m[k]) / (phi[k + 1] - phi[k]))
            .collect();
        // Fritsch–Carlson: three-point slopes, zero at local extrema, then limited so that each
        // interval's Hermite cubic stays monotone (α² + β² ≤ 9).
        let mut slope = vec![0.0; n];
        slope[0] = delta[0];
        slope[n - 1] = delta[n - 2];
        for k in 1..n - 1 {
            slope[k] = if delta[k - 1] * delta[k] <= 0.0 {
                0.0
            } else {
                0.5 * (delta[k - 1] + delta[k])
            };
        }
        for k in 0..n - 1 {
            if delta[k] == 0.0 {
                slope[k] = 0.0;
                slope[k + 1] = 0.0;
                continue;
            }
            let a = slope[k] / delta[k];
            let b = slope[k + 1] / delta[k];
            let r = a * a + b * b;
            if r > 9.0 {
                let t = 3.0 / r.sqrt();
                slope[k] = t * a * delta[k];
                slope[k + 1] = t * b * delta[k];
            }
        }
        let mut cumulative = vec![0.0; n];
        for k in 0..n - 1 {
            let h = phi[k + 1] - phi[k];
            cumulative[k + 1] = cumulative[k]
                + h * (m[k] + m[k + 1]) / 2.0
                + h * h * (slope[k] - slope[k + 1]) / 12.0;
        }
        let mut law = CreaseLaw {
            phi,
            m,
            slope,
            cumulative,
            zero_phi: 0.0,
            contact: Contact {
                zone: 0.0,
                scale: 0.0,
            },
        };
        law.zero_phi = law.find_zero().ok_or(LawError::NoZeroMoment)?;
        let scale = law.m.iter().fold(0.0f64, |a, m| a.max(m.abs()));
        law.contact = Contact::for_law(2.0 * law.zero_phi, scale);
        Ok(law)
    }

    fn find_zero(&self) -> Option<f64> {
        let n = self.phi.len();
        // The first sign change from negative to non-negative, or an extrapolated root.
        let k = (0..n - 1).find(|&k| self.m[k] < 0.0 && self.m[k + 1] >= 0.0);
        let (lo, hi) = match k {
            Some(k) => (self.phi[k], self.phi[k + 1]),
            None if self.m[0] >= 0.0 && self.slope[0] > 0.0 => {
                let r = self.phi[0] - self.m[0] / self.slope[0];
                return Some(r);
            }
            None if self.m[n - 1] < 0.0 && self.slope[n - 1] > 0.0 => {
                return Some(self.phi[n - 1] - self.m[n - 1] / self.slope[n - 1]);
            }
            None => return None,
        };
        bisect(|phi| self.eval(phi).0, lo, hi, 1e-15)
    }

    /// Zero-moment unilateral angle φ0 (rad).
    pub fn zero_moment_phi(&self) -> f64 {
        self.zero_phi
    }

    /// Zero-moment bilateral angle θ0 = 2φ0 (rad).
    pub fn zero_moment_theta(&self) -> f64 {
        2.0 * self.zero_phi
    }

    fn interval(&self, phi: f64) -> usize {
        let n = self.phi.len();
        match self.phi.binary_search_by(|p| p.total_cmp(&phi)) {
            Ok(k) => k.min(n - 2),
            Err(k) => k.saturating_sub(1).min(n - 2),
        }
    }

    /// (M, dM/dφ) at φ (rad).
    pub fn eval(&self, phi: f64) -> (f64, f64) {
        let n = self.phi.len();
        if phi <= self.phi[0] {
            return (
                self.m[0] + self.slope[0] * (phi - self.phi[0]),
                self.slope[0],
            );
        }
        if phi >= self.phi[n - 1] {
            return (
                self.m[n - 1] + self.slope[n - 1] * (phi - self.phi[n - 1]),
                self.slope[n - 1],
            );
        }
        let k = self.interval(phi);
        let h = self.phi[k + 1] - self.phi[k];
        let t = (phi - self.phi[k]) / h;
        let (t2, t3) = (t * t, t * t * t);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        let m = h00 * self.m[k]
            + h10 * h * self.slope[k]
            + h01 * self.m[k + 1]
            + h11 * h * self.slope[k + 1];
        let d00 = 6.0 * t2 - 6.0 * t;
        let d10 = 3.0 * t2 - 4.0 * t + 1.0;
        let d01 = -6.0 * t2 + 6.0 * t;
        let d11 = 3.0 * t2 - 2.0 * t;
        let dm = (d00 * self.m[k] + d01 * self.m[k + 1]) / h
            + d10 * self.slope[k]
            + d11 * self.slope[k + 1];
        (m, dm)
    }

    /// ∫_{φ_first}^{φ} M dφ', exact for the interpolant and its linear extensions.
    fn primitive(&self, phi: f64) -> f64 {
        let n = self.phi.len();
        if phi <= self.phi[0] {
            let x = phi - self.phi[0];
            return self.m[0] * x + 0.5 * self.slope[0] * x * x;
        }
        if phi >= self.phi[n - 1] {
            let x = phi - self.phi[n - 1];
            return self.cumulative[n - 1] + self.m[n - 1] * x + 0.5 * self.slope[n - 1] * x * x;
        }
        let k = self.interval(phi);
        let h = self.phi[k + 1] - self.phi[k];
        let t = (phi - self.phi[k]) / h;
        let (t2, t3, t4) = (t * t, t * t * t, t * t * t * t);
        // ∫_0^t of the Hermite basis, times h.
        let i00 = t4 / 2.0 - t3 + t;
        let i10 = t4 / 4.0 - 2.0 * t3 / 3.0 + t2 / 2.0;
        let i01 = -t4 / 2.0 + t3;
        let i11 = t4 / 4.0 - t3 / 3.0;
        self.cumulative[k]
            + h * (i00 * self.m[k]
                + i10 * h * self.slope[k]
                + i01 * self.m[k + 1]
                + i11 * h * self.slope[k + 1])
    }

    /// Crease moment per unit length and its derivative in terms of the bilateral angle θ (rad):
    /// (M(θ/2), dM/dθ = ½ dM/dφ) (Eq. 11).
    pub fn moment_theta(&self, theta: f64) -> (f64, f64) {
        let (m, dm) = self.eval(0.5 * theta);
        (m, 0.5 * dm)
    }

    /// Stored energy per unit crease length ∫_{θ0}^{θ} M dθ' = 2∫_{φ0}^{θ/2} M dφ (J/m), the
    /// potential of Eq. 2; zero at the zero-moment angle.
    pub fn energy_theta(&self, theta: f64) -> f64 {
        2.0 * (self.primitive(0.5 * theta) - self.primitive(self.zero_phi))
    }

    /// [`Self::moment_theta`] plus the facets' contact moment where the crease is within
    /// [`Self::contact`]'s zone of closing: the moment of the flexible model's crease springs
    /// (the rigid mechanisms have a kinematic stop at folded flat instead).
    pub fn moment_theta_with_contact(&self, theta: f64) -> (f64, f64) {
        let (m, dm) = self.moment_theta(theta);
        let (mc, dmc) = self.contact.moment(theta);
        (m + mc, dm + dmc)
    }

    /// [`Self::energy_theta`] plus the contact barrier's energy (zero outside its zone).
    pub fn energy_theta_with_contact(&self, theta: f64) -> f64 {
        self.energy_theta(theta) + self.contact.energy(theta)
    }

    /// The barrier that keeps this law's creases from folding through themselves.
    pub fn contact(&self) -> &Contact {
        &self.contact
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_table_matches_analytic_law_within_0_1_percent() {
        let a = AnalyticLaw::default();
        let law = CreaseLaw::default_law();
        let my = a.k_elastic * a.elastic_range;
        let mut worst: f64 = 0.0;
        for i in 0..=18000 {
            let phi = (i as f64 * 0.01).to_radians();
            let (ma, _) = a.eval(phi);
            let (mt, _) = law.eval(phi);
            // Relative to the moment, floored at 1% of My near the zero crossing.
            worst = worst.max((mt - ma).abs() / ma.abs().max(0.01 * my));
        }
        assert!(worst < 1e-3, "worst relative interpolation error {worst}");
        assert!((law.zero_moment_theta().to_degrees() - 9.4).abs() < 1e-9);
    }

    #[test]
    fn derivative_and_energy_are_consistent_with_the_moment() {
        let law = CreaseLaw::default_law();
        for i in 0..400 {
            let phi = -0.1 + i as f64 * 0.0091;
            let h = 1e-6;
            let (_, d) = law.eval(phi);
            let fd = (law.eval(phi + h).0 - law.eval(phi - h).0) / (2.0 * h);
            assert!(
                (d - fd).abs() < 1e-5 * (1.0 + d.abs()),
                "phi {phi}: {d} vs {fd}"
            );
            let th = 2.0 * phi;
            let fe = (law.energy_theta(th + h) - law.energy_theta(th - h)) / (2.0 * h);
            let m = law.moment_theta(th).0;
            assert!((fe - m).abs() < 1e-6, "energy derivative {fe} vs M {m}");
            // With the contact: the same outside its zone (which has its own test).
            if th > 0.0 && th < 2.0 * std::f64::consts::PI && !law.contact().active(th) {
                assert_eq!(law.moment_theta_with_contact(th), law.moment_theta(th));
                assert_eq!(law.energy_theta_with_contact(th), law.energy_theta(th));
            }
        }
        assert!(law.energy_theta(law.zero_moment_theta()).abs() < 1e-15);
    }

    #[test]
    fn interpolant_is_c1_and_monotone_on_monotone_data() {
        let phi: Vec<f64> = vec![0.0, 0.1, 0.2, 0.5, 0.6, 1.0];
        let m = vec![-1.0, 0.0, 0.05, 0.06, 2.0, 2.1];
        let law = CreaseLaw::from_samples(phi.clone(), m).unwrap();
        let mut prev = f64::NEG_INFINITY;
        for i in 0..=1000 {
            let x = i as f64 * 0.001;
            let (v, d) = law.eval(x);
            assert!(v >= prev - 1e-14, "not monotone at {x}");
            assert!(d >= -1e-12);
            prev = v;
        }
        for &p in &phi[1..5] {
            let (l, r) = (law.eval(p - 1e-12), law.eval(p + 1e-12));
            assert!((l.0 - r.0).abs() < 1e-9 && (l.1 - r.1).abs() < 1e-6);
        }
        // Linear extrapolation with the end slope.
        let (v1, d1) = law.eval(2.0);
        let (v0, d0) = law.eval(1.0);
        assert!((d1 - d0).abs() < 1e-12 && (v1 - v0 - d0).abs() < 1e-12);
    }

    #[test]
    fn malformed_tables_are_rejected_with_the_line() {
        assert!(matches!(
            CreaseLaw::from_csv_str("phi,M\n1,0\n1,1\n"),
            Err(LawError::NotIncreasing { line: 3 })
        ));
        assert!(matches!(
            CreaseLaw::from_csv_str("0,1\n1,abc\n"),
            Err(LawError::Parse { line: 2, .. })
        ));
        assert!(matches!(
            CreaseLaw::from_csv_str("0,1\n"),
            Err(LawError::TooFewPoints(1))
        ));
        assert!(matches!(
            CreaseLaw::from_csv_str("0,-1\n1,-0.5\n2,-0.5\n"),
            Err(LawError::NoZeroMoment)
        ));
    }
}
