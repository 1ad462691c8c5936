//! Second-order forward-mode automatic differentiation in one variable.
//!
//! The rigid models are one-degree-of-freedom mechanisms: every position, angle and actuator
//! displacement is a smooth function of the mechanism coordinate q. Carrying (f, f', f'') through
//! the closed-form kinematics gives the exact Jacobians the Lagrange equation needs
//! (J'(q) for the velocity-squared term, θ'(q) for the crease forces) without hand-derived
//! formulas that are singular at the flat state (Eq. 27 and 36 divide by sin θ2 and tan γ1).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// Value, first and second derivative with respect to the mechanism coordinate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jet {
    pub v: f64,
    pub d: f64,
    pub dd: f64,
}

impl Jet {
    pub const fn constant(v: f64) -> Jet {
        Jet { v, d: 0.0, dd: 0.0 }
    }
    /// The independent variable itself.
    pub const fn variable(v: f64) -> Jet {
        Jet { v, d: 1.0, dd: 0.0 }
    }
    /// Chain rule for a scalar function with value f, derivative f1 and second derivative f2 at self.v.
    fn chain(self, f: f64, f1: f64, f2: f64) -> Jet {
        Jet {
            v: f,
            d: f1 * self.d,
            dd: f2 * self.d * self.d + f1 * self.dd,
        }
    }
    pub fn sin(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    pub fn cos(self) -> Jet {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    pub fn sqrt(self) -> Jet {
        let r = self.v.sqrt();
        self.chain(r, 0.5 / r, -0.25 / (r * self.v))
    }
    pub fn recip(self) -> Jet {
        let r = 1.0 / self.v;
        self.chain(r, -r * r, 2.0 * r * r * r)
    }
    /// atan2(y, x) with derivatives; smooth wherever x² + y² > 0.
    pub fn atan2(y: Jet, x: Jet) -> Jet {
        let r2 = x.v * x.v + y.v * y.v;
        let v = y.v.atan2(x.v);
        // dθ = (x dy − y dx)/r²
        let num = x.v * y.d - y.v * x.d;
        let d = num / r2;
        let dnum = x.d * y.d + x.v * y.dd - y.d * x.d - y.v * x.dd;
        let dr2 = 2.0 * (x.v * x.d + y.v * y.d);
        let dd = dnum / r2 - num * dr2 / (r2 * r2);
        Jet { v, d, dd }
    }
    pub fn scale(self, k: f64) -> Jet {
        Jet {
            v: self.v * k,
            d: self.d * k,
            dd: self.dd * k,
        }
    }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
}
impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }
}
impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        self.scale(-1.0)
    }
}
impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }
}
impl Div for Jet {
    type Output = Jet;
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn div(self, o: Jet) -> Jet {
        self * o.recip()
    }
}
impl Mul<f64> for Jet {
    type Output = Jet;
    fn mul(self, k: f64) -> Jet {
        self.scale(k)
    }
}

/// A 3-vector of jets: a point or direction moving with the mechanism.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JVec3(pub [Jet; 3]);

impl JVec3 {
    pub fn constant(v: [f64; 3]) -> JVec3 {
        JVec3([
            Jet::constant(v[0]),
            Jet::constant(v[1]),
            Jet::constant(v[2]),
        ])
    }
    pub fn new(x: Jet, y: Jet, z: Jet) -> JVec3 {
        JVec3([x, y, z])
    }
    pub fn value(&self) -> [f64; 3] {
        [self.0[0].v, self.0[1].v, self.0[2].v]
    }
    pub fn deriv(&self) -> [f64; 3] {
        [self.0[0].d, self.0[1].d, self.0[2].d]
    }
    pub fn deriv2(&self) -> [f64; 3] {
        [self.0[0].dd, self.0[1].dd, self.0[2].dd]
    }
    pub fn dot(&self, o: &JVec3) -> Jet {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    pub fn dot_const(&self, o: [f64; 3]) -> Jet {
        self.0[0] * o[0] + self.0[1] * o[1] + self.0[2] * o[2]
    }
    pub fn cross(&self, o: &JVec3) -> JVec3 {
        let (a, b) = (&self.0, &o.0);
        JVec3([
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    }
    pub fn add(&self, o: &JVec3) -> JVec3 {
        JVec3([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
    pub fn sub(&self, o: &JVec3) -> JVec3 {
        JVec3([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
    pub fn scale(&self, k: f64) -> JVec3 {
        JVec3([self.0[0] * k, self.0[1] * k, self.0[2] * k])
    }
    pub fn norm(&self) -> Jet {
        self.dot(self).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(f: impl Fn(Jet) -> Jet, x: f64) {
        let h = 1e-4;
        let j = f(Jet::variable(x));
        let fp = f(Jet::constant(x + h)).v;
        let fm = f(Jet::constant(x - h)).v;
        let d_fd = (fp - fm) / (2.0 * h);
        let dd_fd = (fp - 2.0 * j.v + fm) / (h * h);
        assert!(
            (j.d - d_fd).abs() < 1e-7 * (1.0 + j.d.abs()),
            "d {} vs {}",
            j.d,
            d_fd
        );
        assert!(
            (j.dd - dd_fd).abs() < 1e-4 * (1.0 + j.dd.abs()),
            "dd {} vs {}",
            j.dd,
            dd_fd
        );
    }

    #[test]
    fn jet_derivatives_match_finite_differences() {
        fd_check(|x| (x * x).sin() / (x.cos() + Jet::constant(2.0)), 0.7);
        fd_check(|x| (x * x + Jet::constant(1.0)).sqrt() * x.recip(), 1.3);
        fd_check(
            |x| Jet::atan2(x.sin() * 3.0, x.cos() - Jet::constant(0.2)),
            2.9,
        );
        fd_check(|x| Jet::atan2(x.sin(), x.cos()), 3.1);
    }
}
