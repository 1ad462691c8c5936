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
//! Free unknowns are numbered in increasing order of their smallest slot.

/// Collects fix / share requests; [`DofMapBuilder::build`] freezes them.
#[derive(Clone, Debug)]
pub struct DofMapBuilder {
    parent: Vec<usize>,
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
}

impl DofMapBuilder {
    /// All slots free; `reference` gives the reference value of every slot
    /// (used for fixes to the reference and for the initial guess).
    pub fn new(reference: Vec<f64>) -> DofMapBuilder {
        let n = reference.len();
        DofMapBuilder {
            parent: (0..n).collect(),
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

    fn find(&mut self, mut s: usize) -> usize {
        while self.parent[s] != s {
            // Path halving keeps the trees flat without recursion.
            self.parent[s] = self.parent[self.parent[s]];
            s = self.parent[s];
        }
        s
    }

    /// Makes slots `s1` and `s2` the same unknown.
    ///
    /// # Panics
    /// If their reference values differ by more than `1e-9·(1 + |value|)`:
    /// sharing is only meaningful for the same coordinate of the same material point.
    pub fn share(&mut self, s1: usize, s2: usize) {
        let (v1, v2) = (self.reference[s1], self.reference[s2]);
        assert!(
            (v1 - v2).abs() <= 1e-9 * (1.0 + v1.abs().max(v2.abs())),
            "shared slots {s1}, {s2} have different reference values {v1} vs {v2}"
        );
        let (r1, r2) = (self.find(s1), self.find(s2));
        if r1 != r2 {
            // Smaller root wins so that the representative is the smallest slot.
            let (lo, hi) = if r1 < r2 { (r1, r2) } else { (r2, r1) };
            self.parent[hi] = lo;
        }
    }

    /// Freezes the map.
    pub fn build(mut self) -> DofMap {
        let n = self.parent.len();
        let roots: Vec<usize> = (0..n).map(|s| self.find(s)).collect();
        let mut class_fixed = vec![false; n];
        for s in 0..n {
            if self.fixed[s].is_some() {
                class_fixed[roots[s]] = true;
            }
        }
        let mut root_dof = vec![usize::MAX; n];
        let mut dof_slot = Vec::new();
        let mut slot_dof = vec![None; n];
        let mut fixed_value = self.reference.clone();
        for s in 0..n {
            let r = roots[s];
            if class_fixed[r] {
                // A shared slot fixed through a partner keeps its own reference value.
                fixed_value[s] = self.fixed[s].unwrap_or(self.reference[s]);
                continue;
            }
            if root_dof[r] == usize::MAX {
                root_dof[r] = dof_slot.len();
                dof_slot.push(s);
            }
            slot_dof[s] = Some(root_dof[r]);
        }
        DofMap {
            num_free: dof_slot.len(),
            slot_dof,
            fixed_value,
            dof_slot,
        }
    }
}

impl DofMap {
    /// Unknown vector holding the fixed/reference values of the representative slots
    /// (the natural initial guess: the reference configuration).
    pub fn initial_unknowns(&self) -> Vec<f64> {
        self.dof_slot.iter().map(|&s| self.fixed_value[s]).collect()
    }

    /// Expands unknowns into the full slot vector `q` (overwritten, length = slots).
    pub fn expand_into(&self, x: &[f64], q: &mut [f64]) {
        for (s, d) in self.slot_dof.iter().enumerate() {
            q[s] = match d {
                Some(k) => x[*k],
                None => self.fixed_value[s],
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
                r[*k] += full[s];
            }
        }
    }

    /// Global unknown index list of an element (`None` = fixed).
    pub fn element_dofs(&self, slots: &[usize; 36]) -> [Option<usize>; 36] {
        slots.map(|s| self.slot_dof[s])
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
}
