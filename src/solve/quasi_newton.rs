//! Limited-memory BFGS corrections of a kept iteration matrix.
//!
//! Modified Newton iterates with the factor of a matrix S₀ taken at an earlier point. Where
//! the true Jacobian has moved away from it in a few directions (the soft modes of a folding
//! structure, whose stiffness changes with the state), the iterations contract slowly. The
//! BFGS update of the inverse, started from S₀⁻¹ (Matthies & Strang 1979, the quasi-Newton
//! method of nonlinear finite element codes), takes in what each accepted step s and its
//! change of the residual y = R(q + s) − R(q) say about the Jacobian, at the cost of a few
//! vector operations per pair: H = (I − ρ s yᵀ) H₀ (I − ρ y sᵀ) + ρ s sᵀ, ρ = 1/(yᵀs),
//! applied by the two-loop recursion. H stays symmetric positive definite where S₀ is and
//! every pair has yᵀs > 0, so −H R is a descent direction of the step's potential.

/// The stored pairs (workspace; cleared with the factor they correct).
#[derive(Clone, Debug, Default)]
pub struct QuasiNewton {
    /// (s, y, 1/(yᵀs)), oldest first.
    pairs: Vec<(Vec<f64>, Vec<f64>, f64)>,
    /// Pairs kept (the oldest is dropped beyond).
    capacity: usize,
    alphas: Vec<f64>,
    /// The last accepted step and the residual before it, waiting for the residual after it
    /// ([`Self::record`], [`Self::update`]).
    step: Vec<f64>,
    residual_before: Vec<f64>,
    pending: bool,
    y: Vec<f64>,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl QuasiNewton {
    /// Keeps up to `capacity` pairs (0: plain modified Newton).
    pub fn new(capacity: usize) -> QuasiNewton {
        QuasiNewton {
            pairs: Vec::new(),
            capacity,
            alphas: Vec::new(),
            step: Vec::new(),
            residual_before: Vec::new(),
            pending: false,
            y: Vec::new(),
        }
    }

    /// Drops the pairs and a recorded step (a new start).
    pub fn clear(&mut self) {
        self.pairs.clear();
        self.pending = false;
    }

    /// Drops the pairs, not a recorded step: a new base matrix, whose first pair may still be
    /// the step taken just before it.
    pub fn new_base(&mut self) {
        self.pairs.clear();
    }

    /// Records an accepted step, component `i` being `s(i)`, taken from where the residual was
    /// `residual_before`; [`Self::update`] makes the pair once the residual after it is known.
    pub fn record(&mut self, s: impl Fn(usize) -> f64, residual_before: &[f64]) {
        if self.capacity == 0 {
            return;
        }
        let n = residual_before.len();
        self.step.clear();
        self.step.extend((0..n).map(s));
        self.residual_before.clear();
        self.residual_before.extend_from_slice(residual_before);
        self.pending = true;
    }

    /// Takes in the pair of the recorded step, `residual` being the residual at its end (no
    /// step recorded: nothing).
    pub fn update(&mut self, residual: &[f64]) {
        if !self.pending {
            return;
        }
        self.pending = false;
        let mut y = std::mem::take(&mut self.y);
        y.clear();
        y.extend(
            residual
                .iter()
                .zip(&self.residual_before)
                .map(|(a, b)| a - b),
        );
        let s = std::mem::take(&mut self.step);
        self.push(&s, &y);
        (self.step, self.y) = (s, y);
    }

    /// Pairs held.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether no pair is held.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Takes in the step `s` and the residual change `y`; a pair without positive curvature
    /// (yᵀs ≤ 1e-12 |y||s|) is left out, which keeps H positive definite.
    pub fn push(&mut self, s: &[f64], y: &[f64]) {
        if self.capacity == 0 {
            return;
        }
        let ys = dot(y, s);
        let scale = dot(y, y).sqrt() * dot(s, s).sqrt();
        if !ys.is_finite() || ys <= 1e-12 * scale {
            return;
        }
        let mut pair = if self.pairs.len() >= self.capacity {
            self.pairs.remove(0)
        } else {
            (vec![0.0; s.len()], vec![0.0; s.len()], 0.0)
        };
        pair.0.copy_from_slice(s);
        pair.1.copy_from_slice(y);
        pair.2 = 1.0 / ys;
        self.pairs.push(pair);
    }

    /// Overwrites `v` (a residual) with H v, where `base` applies S₀⁻¹ in place.
    pub fn apply<E>(
        &mut self,
        v: &mut [f64],
        mut base: impl FnMut(&mut [f64]) -> Result<(), E>,
    ) -> Result<(), E> {
        self.alphas.clear();
        for (s, y, rho) in self.pairs.iter().rev() {
            let a = rho * dot(s, v);
            for (vi, yi) in v.iter_mut().zip(y) {
                *vi -= a * yi;
            }
            self.alphas.push(a);
        }
        base(v)?;
        for ((s, y, rho), a) in self.pairs.iter().zip(self.alphas.iter().rev()) {
            let b = rho * dot(y, v);
            for (vi, si) in v.iter_mut().zip(s) {
                *vi += (a - b) * si;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a quadratic with Hessian A, started from H₀ = D⁻¹ (a wrong diagonal), the pairs of
    /// n independent steps make H A s = s on every step taken (the secant condition of the
    /// newest pair exactly), and with all n pairs of conjugate steps H = A⁻¹.
    #[test]
    fn pairs_of_a_quadratic_recover_its_inverse() {
        let a = nalgebra::Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0);
        let d = [1.0, 2.0, 0.5];
        let mut qn = QuasiNewton::new(8);
        let base = |v: &mut [f64]| -> Result<(), ()> {
            for (vi, di) in v.iter_mut().zip(&d) {
                *vi /= di;
            }
            Ok(())
        };
        // BFGS with exact line searches on ½xᵀAx from x0: the steps are A-conjugate and H
        // becomes A⁻¹ after n of them.
        let mut x = nalgebra::Vector3::new(1.0, -2.0, 0.7);
        for _ in 0..3 {
            let g = a * x;
            let mut p = [g.x, g.y, g.z];
            qn.apply(&mut p, base).unwrap();
            let p = -nalgebra::Vector3::from(p);
            let t = -(g.dot(&p)) / p.dot(&(a * p));
            let s = p * t;
            let y = a * s;
            qn.push(s.as_slice(), y.as_slice());
            x += s;
        }
        assert!(x.norm() < 1e-12, "minimum after n exact BFGS steps: {x}");
        let inv = a.try_inverse().unwrap();
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = 1.0;
            qn.apply(&mut e, base).unwrap();
            for i in 0..3 {
                assert!(
                    (e[i] - inv[(i, j)]).abs() < 1e-10,
                    "H[{i},{j}] {} vs {}",
                    e[i],
                    inv[(i, j)]
                );
            }
        }
        // A recorded step paired with the residual after it is the same pair as pushed; a step
        // recorded before `clear` makes none, one recorded before `new_base` still does.
        let s = [0.3, -0.1, 0.2];
        let (r0, r1) = ([1.0, 2.0, -1.0], [1.5, 1.0, -0.4]);
        let y: Vec<f64> = r1.iter().zip(&r0).map(|(a, b)| a - b).collect();
        let mut pushed = QuasiNewton::new(4);
        pushed.push(&s, &y);
        let mut recorded = QuasiNewton::new(4);
        recorded.record(|i| s[i], &r0);
        recorded.new_base();
        recorded.update(&r1);
        let (mut a, mut b) = ([0.7, 0.1, -0.3], [0.7, 0.1, -0.3]);
        pushed.apply(&mut a, base).unwrap();
        recorded.apply(&mut b, base).unwrap();
        assert_eq!(a, b);
        recorded.record(|i| s[i], &r0);
        recorded.clear();
        recorded.update(&r1);
        assert!(recorded.is_empty());
        // A pair without positive curvature is left out.
        qn.push(&[1.0, 0.0, 0.0], &[-1.0, 0.0, 0.0]);
        assert_eq!(qn.len(), 3);
        qn.clear();
        assert!(qn.is_empty());
    }
}
