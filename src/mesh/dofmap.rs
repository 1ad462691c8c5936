//! DOF map by elimination: coordinate slots → global unknowns.
//!
//! Each slot (see [`crate::mesh`]) is
//! * **free**: mapped to a global unknown `x[k]`;
//! * **fixed**: held at a prescribed value (by default its reference value),
//!   eliminated from the system (no Lagrange multipliers, no penalty);
//! * **shared**: several slots (typically of different facets' crease node
//!   couples: the position `r` and the along-crease gradient) map to one
//!   unknown. Sharing is an equivalence relation, built with union-find.
//!   Shared slots must have equal reference values (the same coordinate of the
//!   same material point); if any slot of a class is fixed, the whole class is
//!   fixed (each slot at its own prescribed value).
//!
//! The full coordinate vector is `q[s] = x[dof(s)]` for free slots and
//! `q[s] = q_fixed[s]` otherwise. Because the same unknown appears in several
//! slots, the reduced residual is `r_k = Σ_{s: dof(s)=k} r_full[s]` (the
//! transpose of the expansion), and likewise for the tangent.
//! * **mirrored**: a slot that is the negated copy of another (a symmetric half model: the
//!   coordinate of the mirror image, `q[s2] = −q[s1]`, [`DofMapBuilder::share_signed`]). A class
//!   that holds a slot and its own negation (a coordinate that the mirror plane reverses, on the
//!   plane) is zero: it is fixed, at 0.
//!
//! Free unknowns are numbered in increasing order of their smallest slot.

/// Collects fix / share requests; [`DofMapBuilder::build`] freezes them.
#[derive(Clone, Debug)]
pub struct DofMapBuilder {
    parent: Vec<usize>,
    /// Sign of each slot relative to its parent (`q[s] = sign·q[parent]`).
    parity: Vec<f64>,
    /// Classes (by root) that contain a slot and its negation: zero.
    zero: Vec<bool>,
    fixed: Vec<Option<f64>>,
    reference: Vec<f64>,
}

/// Frozen slot → unknown map.
#[derive(Clone, Debug)]
pub struct DofMap {
    /// Number of free unknowns.
    pub num_free: usize,
    /// Per slot: `Some(k)` if the slot is the unknown `x[k]`, `None` if fixed.
    pub slot_dof: Vec<Option<usize>>,
    /// Per slot: the fixed value (meaningful only for fixed slots), else the reference.
    pub fixed_value: Vec<f64>,
    /// Per unknown: its representative (smallest) slot.
    pub dof_slot: Vec<usize>,
    /// Per slot: `q[s] = slot_sign[s]·x[dof(s)]` (±1; −1 only for mirrored slots).
    pub slot_sign: Vec<f64>,
    /// Per slot: in a zero class (held at 0 by the mirror, not by a support).
    pub zero: Vec<bool>,
}

impl DofMapBuilder {
    /// All slots free; `reference` gives the reference value of every slot
    /// (used for fixes to the reference and for the initial guess).
    pub fn new(reference: Vec<f64>) -> DofMapBuilder {
        let n = reference.len();
        DofMapBuilder {
            parent: (0..n).collect(),
            parity: vec![1.0; n],
            zero: vec![false; n],
            fixed: vec![None; n],
            reference,
        }
    }

    /// Number of slots.
    pub fn num_slots(&self) -> usize {
        self.parent.len()
    }

    /// Fixes `slot` to its reference value.
    pub fn fix(&mut self, slot: usize) {
        self.fixed[slot] = Some(self.reference[slot]);
    }

    /// Fixes `slot` to `value` (a prescribed coordinate, e.g. a support displacement).
    pub fn fix_to(&mut self, slot: usize, value: f64) {
        self.fixed[slot] = Some(value);
    }

    /// Whether `slot` itself was fixed (not considering sharing).
    pub fn is_fixed(&self, slot: usize) -> bool {
        self.fixed[slot].is_some()
    }

    /// The root of `s` and the sign of `s` relative to it.
    fn find(&mut self, s: usize) -> (usize, f64) {
        // Two passes: find the root, then point every slot on the way at it (with its sign).
        let (mut r, mut sign) = (s, 1.0);
        while self.parent[r] != r {
            sign *= self.parity[r];
            r = self.parent[r];
        }
        let (mut c, mut sc) = (s, sign);
        while self.parent[c] != r && c != r {
            let (next, pn) = (self.parent[c], self.parity[c]);
            self.parent[c] = r;
            self.parity[c] = sc;
            sc *= pn;
            c = next;
        }
        (r, sign)
    }

    /// Makes slots `s1` and `s2` the same unknown.
    ///
    /// # Panics
    /// If their reference values differ by more than `1e-9·(1 + |value|)`:
    /// sharing is only meaningful for the same coordinate of the same material point.
    pub fn share(&mut self, s1: usize, s2: usize) {
        self.share_signed(s1, s2, 1.0);
    }

    /// Makes slot `s2` equal to `sign·s1` (`sign` ±1: −1 for a coordinate that a mirror
    /// reverses). A class that comes to hold a slot with both signs is zero (fixed at 0).
    ///
    /// # Panics
    /// If the reference values disagree (`ref[s2] ≠ sign·ref[s1]` beyond
    /// `1e-9·(1 + |value|)`).
    pub fn share_signed(&mut self, s1: usize, s2: usize, sign: f64) {
        assert!(sign == 1.0 || sign == -1.0, "sign must be ±1");
        let (v1, v2) = (sign * self.reference[s1], self.reference[s2]);
        assert!(
            (v1 - v2).abs() <= 1e-9 * (1.0 + v1.abs().max(v2.abs())),
            "shared slots {s1}, {s2} have different reference values {v1} vs {v2}"
        );
        let ((r1, p1), (r2, p2)) = (self.find(s1), self.find(s2));
        // q[s1] = p1·q[r1], q[s2] = p2·q[r2] and q[s2] = sign·q[s1]: q[r2] = p2·sign·p1·q[r1].
        let rel = p1 * p2 * sign;
        if r1 == r2 {
            if rel != 1.0 {
                self.zero[r1] = true;
            }
            return;
        }
        // Smaller root wins so that the representative is the smallest slot.
        let (lo, hi) = if r1 < r2 { (r1, r2) } else { (r2, r1) };
        self.parent[hi] = lo;
        self.parity[hi] = rel;
        if self.zero[hi] {
            self.zero[lo] = true;
        }
    }

    /// Whether `slot`'s class is zero (a coordinate the mirror reverses on its plane).
    pub fn is_zero(&mut self, slot: usize) -> bool {
        let (r, _) = self.find(slot);
        self.zero[r]
    }

    /// Freezes the map.
    pub fn build(mut self) -> DofMap {
        let n = self.parent.len();
        let found: Vec<(usize, f64)> = (0..n).map(|s| self.find(s)).collect();
        let mut class_fixed = vec![false; n];
        for s in 0..n {
            if self.fixed[s].is_some() || self.zero[found[s].0] {
                class_fixed[found[s].0] = true;
            }
        }
        let mut root_dof = vec![usize::MAX; n];
        let mut dof_slot = Vec::new();
        let mut slot_dof = vec![None; n];
        let mut slot_sign = vec![1.0; n];
        let mut fixed_value = self.reference.clone();
        for s in 0..n {
            let (r, sign) = found[s];
            if class_fixed[r] {
                // A shared slot fixed through a partner keeps its own reference value; a zero
                // class is 0.
                fixed_value[s] = if self.zero[r] {
                    0.0
                } else {
                    self.fixed[s].unwrap_or(self.reference[s])
                };
                continue;
            }
            if root_dof[r] == usize::MAX {
                root_dof[r] = dof_slot.len();
                dof_slot.push(s);
            }
            slot_dof[s] = Some(root_dof[r]);
            slot_sign[s] = sign;
        }
        let zero = found.iter().map(|&(r, _)| self.zero[r]).collect();
        DofMap {
            num_free: dof_slot.len(),
            slot_dof,
            fixed_value,
            dof_slot,
            slot_sign,
            zero,
        }
    }
}

impl DofMap {
    /// Unknown vector holding the fixed/reference values of the representative slots
    /// (the natural initial guess: the reference configuration).
    pub fn initial_unknowns(&self) -> Vec<f64> {
        // The representative is the class's smallest slot, whose sign is +1.
        self.dof_slot.iter().map(|&s| self.fixed_value[s]).collect()
    }

    /// Expands unknowns into the full slot vector `q` (overwritten, length = slots).
    pub fn expand_into(&self, x: &[f64], q: &mut [f64]) {
        for (s, d) in self.slot_dof.iter().enumerate() {
            q[s] = match d {
                Some(k) => self.slot_sign[s] * x[*k],
                None => self.fixed_value[s],
            };
        }
    }

    /// Expands a change (a velocity) of the unknowns: like [`Self::expand_into`] with the
    /// fixed slots 0.
    pub fn expand_change_into(&self, dx: &[f64], q: &mut [f64]) {
        for (s, d) in self.slot_dof.iter().enumerate() {
            q[s] = match d {
                Some(k) => self.slot_sign[s] * dx[*k],
                None => 0.0,
            };
        }
    }

    /// Full slot vector from unknowns (allocating convenience for outputs).
    pub fn expand(&self, x: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; self.slot_dof.len()];
        self.expand_into(x, &mut q);
        q
    }

    /// Adds a slot-level vector into the reduced one: `r[dof(s)] += full[s]` (free slots only).
    pub fn reduce_add(&self, full: &[f64], r: &mut [f64]) {
        for (s, d) in self.slot_dof.iter().enumerate() {
            if let Some(k) = d {
                r[*k] += self.slot_sign[s] * full[s];
            }
        }
    }

    /// Global unknown index list of an element (`None` = fixed).
    pub fn element_dofs(&self, slots: &[usize; 36]) -> [Option<usize>; 36] {
        slots.map(|s| self.slot_dof[s])
    }

    /// Whether any slot is mirrored (a sign −1).
    pub fn has_signs(&self) -> bool {
        self.slot_sign.iter().any(|s| *s != 1.0)
    }

    /// Number of slots.
    pub fn num_slots(&self) -> usize {
        self.slot_dof.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn share_and_fix() {
        let mut b = DofMapBuilder::new(vec![1.0, 2.0, 1.0, 3.0, 1.0]);
        b.share(0, 2);
        b.share(2, 4);
        b.fix(3);
        let m = b.build();
        assert_eq!(m.num_free, 2);
        assert_eq!(m.slot_dof, vec![Some(0), Some(1), Some(0), None, Some(0)]);
        let q = m.expand(&[5.0, 6.0]);
        assert_eq!(q, vec![5.0, 6.0, 5.0, 3.0, 5.0]);
        let mut r = vec![0.0; 2];
        m.reduce_add(&[1.0, 1.0, 1.0, 1.0, 1.0], &mut r);
        assert_eq!(r, vec![3.0, 1.0]);
    }

    #[test]
    fn mirrored_slots_carry_their_sign_and_a_self_mirrored_slot_is_zero() {
        // Slots 0..3 a point (x, y) and its mirror image (x, −y) about y = 0 in 2..4; slots
        // 4, 5 a point on the plane, mirrored onto itself.
        let mut b = DofMapBuilder::new(vec![1.0, 2.0, 1.0, -2.0, 3.0, 0.0]);
        b.share(0, 2);
        b.share_signed(1, 3, -1.0);
        b.share_signed(4, 4, 1.0);
        b.share_signed(5, 5, -1.0);
        assert!(b.is_zero(5) && !b.is_zero(4) && !b.is_zero(3));
        let m = b.build();
        assert_eq!(m.num_free, 3);
        assert_eq!(
            m.slot_dof,
            vec![Some(0), Some(1), Some(0), Some(1), Some(2), None]
        );
        assert_eq!(m.slot_sign, vec![1.0, 1.0, 1.0, -1.0, 1.0, 1.0]);
        let q = m.expand(&[5.0, 6.0, 7.0]);
        assert_eq!(q, vec![5.0, 6.0, 5.0, -6.0, 7.0, 0.0]);
        // The reduction is the transpose of the expansion: r·x = full·q for any x.
        let full = [0.5, 1.5, 2.5, 3.5, 4.5, 5.5];
        let mut r = vec![0.0; 3];
        m.reduce_add(&full, &mut r);
        assert_eq!(r, vec![3.0, -2.0, 4.5]);
        // A chain through a negated link: 0 ~ 1 (−), 1 ~ 2 (−) makes 2 = +0; then 2 ~ 0 (−)
        // closes an odd loop and the class is zero.
        let mut b = DofMapBuilder::new(vec![0.0; 3]);
        b.share_signed(0, 1, -1.0);
        b.share_signed(1, 2, -1.0);
        assert!(!b.is_zero(2));
        b.share_signed(2, 0, -1.0);
        assert!(b.is_zero(1));
        assert_eq!(b.build().num_free, 0);
    }
}
