//! Plain-data plate problem description and the static model built from it.
//!
//! A [`PlateProblem`] is what a scene file will produce: facets, material,
//! supports per facet edge, per-node fixes, slot sharing, loads. [`StaticModel`]
//! turns it into a mesh, a DOF map (elimination), elements, a sparse pattern
//! and the reduced external load, and evaluates
//!
//! `r(x, λ) = Q_s(q(x)) − λ Q_ext`,  `K = ∂r/∂x`,
//!
//! with `q(x)` the full slot vector ([`crate::mesh::DofMap::expand_into`]).
//!
//! # Supports (per facet edge, at every node of the edge)
//! Let `z` be the facet normal, which must be a global axis (a flat plate in a
//! coordinate plane); `t` the edge direction, with along-edge gradient
//! `g_t` (`r_x` for edges 0, 2; `r_y` for 1, 3) and cross-edge gradient `g_c`.
//! * `Free`.
//! * `SimplySupported`: `r·z` and `g_t·z` fixed (w = 0 along the edge ⇒ its
//!   derivative along the edge vanishes too).
//! * `Clamped`: additionally `g_c·z` (the slope across the edge). In-plane
//!   coordinates stay free.
//! * `FullyFixed`: all 9 coordinates fixed (encastre including the membrane).
//!
//! In-plane rigid modes (two translations and the rotation about `z`), which
//! out-of-plane supports leave free, are removed explicitly by
//! `remove_inplane_rigid`: the two in-plane components of `r` at corner 0 of
//! facet 0 and, at corner 1 of facet 0, the in-plane component most
//! perpendicular to edge A.
//!
//! # Loads (all fixed-direction, scaled by λ)
//! * `Pressure`: traction per reference area, `∫ Sᵀ f dA0`.
//! * `EdgeForce`: force per reference length on a facet edge, `∫ Sᵀ f ds`.
//! * `PointForce`: force on the position coordinates of one node.
//! * `EdgeMoment`: moment per length `m` about the edge tangent `t`
//!   (vector `m t`, `t = Â` on edges 0, 2 and `B̂` on 1, 3), applied as a
//!   generalised force on the cross-edge gradient `g_c`: a small rotation `θ`
//!   about `t` changes `g_c` by `δg_c = θ t × g_c0`, so the virtual work
//!   `m δθ` per length is `Q·δg_c` with `Q = m (t × g_c0)/|t × g_c0|²`.
//!   On a skew edge (`g_c0` not ⊥ `t`) the conjugate of `m` is the normal
//!   slope `(δg_c − (g_c0·t) δg_t)·n̂ / sin α`; since `∫ δg_t ds = δr(end) −
//!   δr(start)`, the `g_t` part is the exact force pair `±(g_c0·t) Q` on the
//!   positions of the edge's end nodes (zero on rectangles). The `g_c` part is
//!   lumped on the cross-edge gradients of the edge nodes with their
//!   tributary lengths (trapezoidal rule). The "consistent" `∫ ∂S_k/∂c · Q ds`
//!   is *not* used: the element is non-conforming (Adini), and for the exact
//!   constant-curvature field its internal forces are exactly the tributary
//!   lumped values (the inter-element slope jumps feed the boundary nodes), so
//!   only the lumped load passes the constant-curvature patch test (the
//!   integrated one gave 70–270 % curvature errors at the corners; see
//!   `verify::skew`). The moment is exact to first order in the rotation;
//!   at finite rotation it is a dead generalised force on `g_c`, not a
//!   follower or an axial moment: turned by θ about `t` its moment about
//!   the edge is m cos θ (its work per unit of further rotation).
//! * `FollowerEdgeMoment`: the same moment at any rotation about the fixed
//!   axis `t` (cylindrical bending; the roll-up of a cantilever strip into a
//!   circle). Each edge node carries the potential −λ m wₙ θₙ with wₙ its
//!   tributary length and θₙ the angle of its cross-edge gradient g_c,
//!   projected on the plane ⊥ `t`, from its reference direction: the
//!   generalised force λ m wₙ ∂θ/∂g_c = λ m wₙ (t × ĝ)/|g_⊥| and a symmetric
//!   load stiffness −λ m wₙ ∂²θ/∂g_c² (conservative, so Newton keeps its
//!   quadratic convergence). θ is continued from each converged step
//!   ([`crate::solve::newton::NonlinearSystem::accept`]) so that it passes ±π
//!   (a full circle is θ = 2π); the residual is a function of the state alone.
//!   The g_t part of a skew edge is not carried, so it is refused on edges
//!   whose cross-edge gradient is not perpendicular to them. It is a load of
//!   the Newton path of the plate scenes: its potential is not in
//!   [`crate::solve::minimize::EnergySystem`]'s energy (the deployment scenes
//!   have none) and time integration refuses it.

use nalgebra::{DMatrix, Vector3};

use crate::assembly::{SparseMatrix, SparsePattern, StencilId};
use crate::crease::spring::{fold_angle_value, spring_force, spring_force_tangent};
use crate::crease::CreaseLaw;
use crate::element::{
    flat_reference, Curvature, Mat36, PlateMaterial, PlateScratch, Quadrature, ThinPlate, Vec36,
};
use crate::mesh::{slot, DofMap, DofMapBuilder, Facet, Mesh};
use crate::solve::linear::SparseSolver;
use crate::solve::newton::{NonlinearSystem, ResidualNorms};
use nalgebra::{SMatrix, SVector};

/// Support condition of a facet edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EdgeSupport {
    /// No condition.
    #[default]
    Free,
    /// `r_z` and the z-component of the along-edge gradient fixed.
    SimplySupported,
    /// Simply supported plus the z-component of the cross-edge gradient.
    Clamped,
    /// All 9 coordinates fixed.
    FullyFixed,
}

/// A coordinate slot addressed by facet, facet-local node and coordinate `0..9`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NodeCoord {
    /// Facet index.
    pub facet: usize,
    /// Facet-local node index.
    pub node: usize,
    /// `3·kind + component` (kind 0 = r, 1 = r_x, 2 = r_y).
    pub coord: usize,
}

/// A load, scaled by the load factor λ.
#[derive(Clone, Debug, PartialEq)]
pub enum Load {
    /// Fixed-direction traction per reference area on a whole facet.
    Pressure {
        /// Facet index.
        facet: usize,
        /// Traction vector (N/m²).
        traction: Vector3<f64>,
    },
    /// Fixed-direction force per reference length on a facet edge.
    EdgeForce {
        /// Facet index.
        facet: usize,
        /// Facet edge 0..4.
        edge: usize,
        /// Force per length (N/m).
        force_per_length: Vector3<f64>,
    },
    /// Point force on a node position.
    PointForce {
        /// Facet index.
        facet: usize,
        /// Facet-local node.
        node: usize,
        /// Force (N).
        force: Vector3<f64>,
    },
    /// Moment per length about the edge tangent (see the module docs).
    EdgeMoment {
        /// Facet index.
        facet: usize,
        /// Facet edge 0..4.
        edge: usize,
        /// Moment per length (N·m/m) about `t`.
        moment_per_length: f64,
    },
    /// Moment per length about the (reference) edge tangent that stays a moment as the edge
    /// turns: the potential −λ m Σ wₙ θₙ of the rotation angles θₙ of the edge nodes' cross-edge
    /// gradients about `t` (see the module docs).
    FollowerEdgeMoment {
        /// Facet index.
        facet: usize,
        /// Facet edge 0..4.
        edge: usize,
        /// Moment per length (N·m/m) about `t`.
        moment_per_length: f64,
    },
}

/// A crease spring at one node couple (§2.2, Eq. 2–4): the fold angle θ from the two facets'
/// nodal gradients (signed formulation of [`crate::crease::spring`]), the moment
/// `M = L·M(θ/2)` of the crease law times the tributary length `L` of the couple.
#[derive(Clone, Debug, PartialEq)]
pub struct CreaseCouple {
    /// Which crease of the scene this couple belongs to (for the outputs).
    pub crease: usize,
    /// Facet and facet-local node of the first facet.
    pub node_i: (usize, usize),
    /// Facet and facet-local node of the second facet.
    pub node_j: (usize, usize),
    /// Swap the gradients (r_y, r_x) of facet i so that its normal points to the sheet's common
    /// side (facets whose A × B points the other way).
    pub flip_i: bool,
    /// Same for facet j.
    pub flip_j: bool,
    /// Which of the four (possibly swapped) gradients `[p1, p2, q1, q2]` runs along the crease.
    pub tangent: usize,
    /// Tributary crease length of the couple (m), trapezoid rule along the crease.
    pub length: f64,
    /// Its crease law: 0 the problem's `crease_law`, k ≥ 1 `extra_laws[k − 1]`.
    pub law: usize,
}

/// Plain-data plate problem.
#[derive(Clone, Debug)]
pub struct PlateProblem {
    /// Facets (each meshed structurally).
    pub facets: Vec<Facet>,
    /// Material of all facets.
    pub material: PlateMaterial,
    /// Element quadrature.
    pub quadrature: Quadrature,
    /// Bending strain measure of the elements (default: the paper's Eq. 18).
    pub curvature: Curvature,
    /// Per facet, the support of edges 0..4.
    pub supports: Vec<[EdgeSupport; 4]>,
    /// Extra fixed coordinates (held at their reference values).
    pub fixes: Vec<NodeCoord>,
    /// Coordinate pairs that are the same unknown (crease couples).
    pub shares: Vec<(NodeCoord, NodeCoord)>,
    /// Remove the in-plane rigid modes (see the module docs).
    pub remove_inplane_rigid: bool,
    /// Loads.
    pub loads: Vec<Load>,
    /// Crease springs at node couples (their shared coordinates go in `shares`).
    pub creases: Vec<CreaseCouple>,
    /// Moment–angle law of every crease (required when `creases` is not empty).
    pub crease_law: Option<CreaseLaw>,
    /// Further laws that couples name by `law` ≥ 1.
    pub extra_laws: Vec<CreaseLaw>,
    /// A symmetric half model: the axis (0, 1, 2) of the normal of a mirror plane through the
    /// origin that maps the structure, its supports and its loads onto themselves. The unknowns
    /// are those of the facets on one side ([`Mirror`]); `None`: the whole structure.
    pub mirror: Option<usize>,
}

impl PlateProblem {
    /// A single-facet problem with free edges and no loads.
    pub fn single(facet: Facet, material: PlateMaterial) -> PlateProblem {
        PlateProblem {
            facets: vec![facet],
            material,
            quadrature: Quadrature::default(),
            curvature: Curvature::default(),
            supports: vec![[EdgeSupport::Free; 4]],
            fixes: Vec::new(),
            shares: Vec::new(),
            remove_inplane_rigid: false,
            loads: Vec::new(),
            creases: Vec::new(),
            crease_law: None,
            extra_laws: Vec::new(),
            mirror: None,
        }
    }
}

/// Why a [`PlateProblem`] cannot be built into a [`StaticModel`].
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// `supports` must hold one array per facet.
    SupportCount { supports: usize, facets: usize },
    /// An out-of-plane support on a facet whose normal is not a global axis.
    SupportNotAxisAligned { facet: usize },
    /// A crease whose two facets are coplanar in the reference: the fold direction (mountain
    /// or valley) is undefined. Facet and facet-local node of both sides.
    FlatCrease {
        crease: usize,
        node_i: (usize, usize),
        node_j: (usize, usize),
    },
    /// Creases without a crease law.
    MissingCreaseLaw,
    /// A follower edge moment on an edge whose cross-edge direction is not perpendicular to it.
    SkewFollower { facet: usize, edge: usize },
    /// The structure, its mesh, supports or loads are not mirror-symmetric: what is not.
    NotSymmetric(String),
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelError::SupportCount { supports, facets } => {
                write!(
                    f,
                    "{supports} support arrays for {facets} facets (one per facet)"
                )
            }
            ModelError::SupportNotAxisAligned { facet } => write!(
                f,
                "facet {facet}: out-of-plane supports need a facet normal along a global axis"
            ),
            ModelError::FlatCrease {
                crease,
                node_i,
                node_j,
            } => write!(
                f,
                "crease {crease} is flat in the reference (facet {} node {} against facet {} \
                 node {}): the fold direction is undefined; fold the reference state",
                node_i.0, node_i.1, node_j.0, node_j.1
            ),
            ModelError::MissingCreaseLaw => write!(f, "creases need a crease law"),
            ModelError::NotSymmetric(what) => {
                write!(f, "no symmetric half model: {what}")
            }
            ModelError::SkewFollower { facet, edge } => write!(
                f,
                "facet {facet}, edge {edge}: a follower edge moment needs a rectangular facet (the edge perpendicular to the facet's other edge)"
            ),
        }
    }
}

impl std::error::Error for ModelError {}

/// Index (0, 1, 2) of the global axis the normal of facet `fi` is aligned with.
fn normal_axis(f: &Facet, fi: usize) -> Result<usize, ModelError> {
    let n = f.a.cross(&f.b).normalize();
    let ax = n.iamax();
    if n[ax].abs() > 1.0 - 1e-9 {
        Ok(ax)
    } else {
        Err(ModelError::SupportNotAxisAligned { facet: fi })
    }
}

/// The mirror symmetry of a half model ([`PlateProblem::mirror`]): which facets carry the
/// unknowns, and how the coordinates of the others follow from them.
///
/// A symmetric state of the whole structure has, at the mirror image of every node of a kept
/// facet, the position and gradients reflected (the component along the plane's normal
/// reversed; a gradient also takes the sign of how the image facet's edge direction maps). The
/// DOF map makes each image coordinate the signed copy of its kept one; a coordinate that is its
/// own negated copy (the normal component of a position or along-plane gradient on the plane)
/// is zero. The elements of the image facets, and the crease couples between two image facets,
/// are not evaluated: each kept one counts twice (`weight` 2), which gives the residual Tᵀr(Tx)
/// and the tangent TᵀK(Tx)T of the whole structure exactly, T the expansion; a couple between a
/// kept facet and its image (a crease on the plane) counts once. With the signs of the image
/// coordinates reversed the same assembly is the tangent against antisymmetric perturbations.
#[derive(Clone, Debug)]
pub struct Mirror {
    /// Axis of the plane's normal.
    pub axis: usize,
    /// Per facet: true if it carries unknowns, false if it is the image of one that does.
    pub kept: Vec<bool>,
    /// `(kept slot, image slot, sign)`: `q[image] = sign·q[kept]` in a symmetric state.
    pub links: Vec<(usize, usize, f64)>,
}

impl Mirror {
    /// Pairs every facet with its mirror image (the lower index is kept) and links the image
    /// facets' coordinates to the kept ones; an error names what is not symmetric.
    pub fn new(mesh: &Mesh, axis: usize) -> Result<Mirror, ModelError> {
        if axis > 2 {
            return Err(ModelError::NotSymmetric(format!("mirror axis {axis}")));
        }
        let reflect = |v: &Vector3<f64>| {
            let mut w = *v;
            w[axis] = -w[axis];
            w
        };
        let size = mesh
            .facets
            .iter()
            .map(|f| f.facet.a.norm().max(f.facet.b.norm()))
            .fold(0.0, f64::max);
        let tol = 1e-9 * size;
        let nf = mesh.facets.len();
        let corners = |f: usize| -> Vec<Vector3<f64>> {
            (0..4)
                .map(|c| mesh.facets[f].positions[mesh.facets[f].corner_node(c)])
                .collect()
        };
        let image = (0..nf)
            .map(|f| {
                let cf = corners(f);
                (0..nf)
                    .find(|&g| {
                        g != f
                            && corners(g)
                                .iter()
                                .all(|p| cf.iter().any(|q| (reflect(p) - q).norm() <= tol))
                    })
                    .ok_or_else(|| {
                        ModelError::NotSymmetric(format!(
                            "facet {f} has no mirror image about the plane through the origin normal to axis {axis}"
                        ))
                    })
            })
            .collect::<Result<Vec<usize>, ModelError>>()?;
        let kept: Vec<bool> = (0..nf).map(|f| f < image[f]).collect();
        let mut links = Vec::new();
        for g in (0..nf).filter(|&g| !kept[g]) {
            let f = image[g];
            let (fm, gm) = (&mesh.facets[f], &mesh.facets[g]);
            // Each image gradient (r_x, r_y of facet g) is ± one of facet f's, reflected.
            let hats = [fm.a_hat, fm.b_hat];
            let mut grad = [(0usize, 0.0f64); 2];
            for (k, gh) in [gm.a_hat, gm.b_hat].iter().enumerate() {
                let r = reflect(gh);
                let m = (0..2)
                    .flat_map(|j| [(j, 1.0), (j, -1.0)])
                    .find(|&(j, sg)| (r - hats[j] * sg).norm() <= 1e-9);
                grad[k] = m.ok_or_else(|| {
                    ModelError::NotSymmetric(format!(
                        "the edges of facet {g} are not the mirror images of those of facet {f}"
                    ))
                })?;
            }
            for (ln, p) in gm.positions.iter().enumerate() {
                let r = reflect(p);
                let n = fm
                    .positions
                    .iter()
                    .position(|q| (q - r).norm() <= tol)
                    .ok_or_else(|| {
                        ModelError::NotSymmetric(format!(
                            "node {ln} of facet {g} is not the mirror image of a node of facet {f} (the meshes of the two facets are not mirror images: mesh and grading)"
                        ))
                    })?;
                let (sn, sg) = (mesh.global_node(f, n), mesh.global_node(g, ln));
                for c in 0..3 {
                    let flip = if c == axis { -1.0 } else { 1.0 };
                    links.push((slot(sn, c), slot(sg, c), flip));
                    for (k, &(j, sign)) in grad.iter().enumerate() {
                        links.push((
                            slot(sn, 3 + 3 * j + c),
                            slot(sg, 3 + 3 * k + c),
                            flip * sign,
                        ));
                    }
                }
            }
        }
        // The DOF map asserts these (the same criterion): refuse here instead.
        let reference = mesh.reference_coordinates();
        if let Some(&(s1, s2, _)) = links.iter().find(|&&(s1, s2, sign)| {
            let (v1, v2) = (sign * reference[s1], reference[s2]);
            (v1 - v2).abs() > 1e-9 * (1.0 + v1.abs().max(v2.abs()))
        }) {
            return Err(ModelError::NotSymmetric(format!(
                "coordinate slots {s1} and {s2} are not mirror images in the reference (1e-9)"
            )));
        }
        Ok(Mirror { axis, kept, links })
    }

    /// How often a term between facets `a` and `b` counts: twice between kept facets (once
    /// for its image), never between images, once between a kept facet and an image (a crease
    /// on the plane, its own image).
    fn weight_of_facets(&self, a: usize, b: usize) -> f64 {
        match (self.kept[a], self.kept[b]) {
            (true, true) => 2.0,
            (false, false) => 0.0,
            _ => 1.0,
        }
    }
}

/// The antisymmetric check of a half model: the DOF map of the antisymmetric perturbations, its
/// pattern, tangent and solver.
struct Antisymmetric {
    dofs: DofMap,
    pattern: SparsePattern,
    tangent: SparseMatrix,
    solver: SparseSolver,
    element_signs: Vec<Option<Box<[f64; 36]>>>,
    spring_signs: Vec<Option<[f64; 12]>>,
}

/// Scales the local matrix by `w` and, where given, by the signs of its coordinates
/// (`m_ab ← w·σ_a·σ_b·m_ab`).
fn weigh<const N: usize>(m: &mut SMatrix<f64, N, N>, w: f64, signs: Option<&[f64; N]>) {
    match signs {
        Some(sg) => {
            for b in 0..N {
                for a in 0..N {
                    m[(a, b)] *= w * sg[a] * sg[b];
                }
            }
        }
        None if w != 1.0 => *m *= w,
        None => {}
    }
}

/// The signs of the slots where any is −1.
fn signs_of<const N: usize>(dofs: &DofMap, slots: &[usize; N]) -> Option<[f64; N]> {
    let sg = slots.map(|s| dofs.slot_sign[s]);
    sg.iter().any(|v| *v != 1.0).then_some(sg)
}

/// The elements with their slots, how often each counts and the signs of its slots.
struct ElementSet<'a> {
    elements: &'a [ThinPlate],
    slots: &'a [[usize; 36]],
    weights: &'a [f64],
    signs: &'a [Option<Box<[f64; 36]>>],
}

/// Adds every counted element's local matrix `kernel(element, e, ke)` at the slot coordinates
/// `q`, weighted and signed, into `out` on `pattern` (element stencils `0..n_el`); `false` as
/// soon as the kernel gives none.
fn assemble_elements(
    set: ElementSet,
    q: &[f64],
    pattern: &SparsePattern,
    out: &mut [f64],
    ke: &mut Mat36,
    mut kernel: impl FnMut(&ThinPlate, &Vec36, &mut Mat36) -> Option<()>,
) -> bool {
    for (ei, el) in set.elements.iter().enumerate() {
        let w = set.weights[ei];
        if w == 0.0 {
            continue;
        }
        let s = &set.slots[ei];
        let e = Vec36::from_fn(|i, _| q[s[i]]);
        if kernel(el, &e, ke).is_none() {
            return false;
        }
        weigh(ke, w, set.signs[ei].as_deref());
        pattern.scatter_add(StencilId(ei), ke.as_slice(), out);
    }
    true
}

/// Mesh + DOF map + elements + pattern + loads, and the residual/tangent.
pub struct StaticModel {
    /// The mesh.
    pub mesh: Mesh,
    /// The DOF map.
    pub dofs: DofMap,
    /// Elements in mesh order.
    pub elements: Vec<ThinPlate>,
    /// Per element its 36 slots.
    pub element_slots: Vec<[usize; 36]>,
    /// Per element its 36 global unknowns.
    pub element_dofs: Vec<[Option<usize>; 36]>,
    /// Tangent/mass pattern (lower CSC, element stencils have ids 0..n_el).
    pub pattern: SparsePattern,
    /// Full-slot external load at λ = 1.
    pub load_full: Vec<f64>,
    /// Reduced external load at λ = 1.
    pub load: Vec<f64>,
    /// A dead load held while λ scales `load` (reduced; empty: none): r = Q_s − base − λQ_ext,
    /// and the energy carries −baseᵀx. Set with [`StaticModel::set_loads`].
    pub load_base: Vec<f64>,
    base_norm: f64,
    load_norm: f64,
    tangent: SparseMatrix,
    q: Vec<f64>,
    f_full: Vec<f64>,
    fe: Vec36,
    ke: Mat36,
    scratch: PlateScratch,
    /// Largest diagonal entry of the tangent in the reference configuration (N/m): the
    /// stiffness scale of the rounding floor of the residual, fixed at build so that a residual
    /// depends on `x` alone, not on what was evaluated before it.
    stiffness_scale: f64,
    /// Crease springs with their 12 slots, orientation and the law.
    springs: Vec<Spring>,
    law: Option<CreaseLaw>,
    extra_laws: Vec<CreaseLaw>,
    /// Unknowns that are node positions (for step lengths in metres).
    position_unknowns: Vec<[Option<usize>; 3]>,
    /// Follower edge moments, one per loaded edge node.
    followers: Vec<Follower>,
    /// Per element: how often it counts (1; a half model: 2 kept, 0 image, [`Mirror`]).
    element_weight: Vec<f64>,
    /// Per element: the signs of its slots where any is −1 (a half model's image slots).
    element_signs: Vec<Option<Box<[f64; 36]>>>,
    /// The mirror of a half model.
    mirror: Option<Mirror>,
    /// The antisymmetric check of a half model.
    antisymmetric: Option<Box<Antisymmetric>>,
    /// A half model: the slots fixed only because their mirror image is (supports that the
    /// problem states on one side only).
    mirrored_fixes: Vec<usize>,
}

/// One edge node of a [`Load::FollowerEdgeMoment`]: the potential −λ·mw·θ of the rotation θ of
/// its cross-edge gradient g about the axis `t`, θ = θ_ref + atan2(g·e₂, g·e₁) with (e₁, e₂) the
/// direction of g ⊥ t at the last accepted state and t × e₁.
#[derive(Clone, Debug)]
struct Follower {
    /// Slots of the cross-edge gradient.
    slots: [usize; 3],
    /// Tangent positions of the 3×3 block (lower entries; `None`: a fixed coordinate).
    block: [[Option<usize>; 3]; 3],
    /// Moment per length × tributary length (N·m).
    mw: f64,
    t: Vector3<f64>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    theta_ref: f64,
}

impl Follower {
    /// (θ, ∂θ/∂g, ∂²θ/∂g²) at gradient `g`.
    fn angle(&self, g: &Vector3<f64>) -> (f64, Vector3<f64>, nalgebra::Matrix3<f64>) {
        let (u, v) = (g.dot(&self.e1), g.dot(&self.e2));
        let rho2 = u * u + v * v;
        let theta = self.theta_ref + v.atan2(u);
        let grad = (self.e2 * u - self.e1 * v) / rho2;
        // Hessian of atan2(v, u) in (u, v): [[2uv, v² − u²], [v² − u², −2uv]] / ρ⁴.
        let r4 = rho2 * rho2;
        let (huu, huv, hvv) = (2.0 * u * v / r4, (v * v - u * u) / r4, -2.0 * u * v / r4);
        let hess = self.e1 * self.e1.transpose() * huu
            + (self.e1 * self.e2.transpose() + self.e2 * self.e1.transpose()) * huv
            + self.e2 * self.e2.transpose() * hvv;
        (theta, grad, hess)
    }
}

/// A crease couple prepared for evaluation.
#[derive(Clone, Debug)]
struct Spring {
    couple: CreaseCouple,
    /// Slots of `[p1, p2, q1, q2]` (the gradients of both nodes, swapped where flipped).
    slots: [usize; 12],
    /// Sign s of θ = π − s·γ, fixed so that the reference fold angle lies in (0, π).
    orientation: f64,
    /// How often it counts (1; a half model: [`Mirror`]).
    weight: f64,
    /// The signs of its slots where any is −1.
    signs: Option<[f64; 12]>,
}

impl Spring {
    /// Its coordinates `[p1, p2, q1, q2]` in the slot vector `q`.
    fn gather(&self, q: &[f64]) -> SVector<f64, 12> {
        SVector::<f64, 12>::from_fn(|k, _| q[self.slots[k]])
    }

    /// Its generalized force and tangent (of one couple, unweighted) at slot coordinates `q`.
    fn force_tangent(
        &self,
        q: &[f64],
        law: &CreaseLaw,
        qc: &mut SVector<f64, 12>,
        kc: &mut SMatrix<f64, 12, 12>,
    ) {
        let x = self.gather(q);
        let theta = fold_angle_value(&x, self.couple.tangent, self.orientation);
        let (m, dm) = law.moment_theta_with_contact(theta);
        let l = self.couple.length;
        spring_force_tangent(
            &x,
            self.couple.tangent,
            self.orientation,
            l * m,
            l * dm,
            qc,
            kc,
        );
    }
}

impl StaticModel {
    /// The reduced load vector of `loads` at λ = 1 (on this model's mesh and DOF map).
    pub fn reduced_load(&self, loads: &[Load]) -> Vec<f64> {
        let full = external_load(loads, &self.mesh, &self.elements, &self.element_slots);
        let mut out = vec![0.0; self.dofs.num_free];
        self.dofs.reduce_add(&full, &mut out);
        out
    }

    /// Replaces the load λ scales and the dead load held beside it (reduced vectors; `base`
    /// empty for none). The displacement-control stencil is not rebuilt: force control only.
    pub fn set_loads(&mut self, load: Vec<f64>, base: Vec<f64>) {
        assert_eq!(load.len(), self.dofs.num_free, "load length");
        assert!(
            base.is_empty() || base.len() == self.dofs.num_free,
            "base length"
        );
        let follower_norm2: f64 = self.followers.iter().map(|f| f.mw * f.mw).sum();
        self.load_norm = (norm(&load).powi(2) + follower_norm2).sqrt();
        self.base_norm = norm(&base);
        self.load = load;
        self.load_base = base;
    }

    /// Builds everything from a problem known to be valid (the built-in verification problems).
    ///
    /// # Panics
    /// Where [`Self::try_new`] returns an error.
    pub fn new(p: &PlateProblem) -> StaticModel {
        Self::try_new(p).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Builds everything from the problem; a problem that cannot be built (from a user's scene)
    /// is an error naming what is wrong.
    pub fn try_new(p: &PlateProblem) -> Result<StaticModel, ModelError> {
        if p.supports.len() != p.facets.len() {
            return Err(ModelError::SupportCount {
                supports: p.supports.len(),
                facets: p.facets.len(),
            });
        }
        let mesh = Mesh::new(&p.facets);
        let mirror = match p.mirror {
            Some(axis) => {
                if p.loads
                    .iter()
                    .any(|l| matches!(l, Load::FollowerEdgeMoment { .. }))
                {
                    return Err(ModelError::NotSymmetric(
                        "follower edge moments are not supported by the half model".into(),
                    ));
                }
                Some(Mirror::new(&mesh, axis)?)
            }
            None => None,
        };
        // The DOF map from the supports, fixes, shares and, with `flip`, the mirror links
        // (`Some(-1.0)`: the antisymmetric perturbations of a half model, on a zero reference;
        // `None`: without the links).
        let build_dofs = |reference: Vec<f64>, flip: Option<f64>| -> Result<DofMap, ModelError> {
            let mut b = DofMapBuilder::new(reference);
            for (fi, sup) in p.supports.iter().enumerate() {
                for (edge, s) in sup.iter().enumerate() {
                    if *s == EdgeSupport::Free {
                        continue;
                    }
                    let fm = &mesh.facets[fi];
                    let (_, kt, kc) = fm.edge_tangent(edge);
                    let mut coords: Vec<usize> = match s {
                        EdgeSupport::FullyFixed => (0..9).collect(),
                        _ => {
                            let ax = normal_axis(&fm.facet, fi)?;
                            let mut c = vec![ax, 3 * kt + ax];
                            if *s == EdgeSupport::Clamped {
                                c.push(3 * kc + ax);
                            }
                            c
                        }
                    };
                    coords.sort_unstable();
                    for n in mesh.edge_nodes(fi, edge) {
                        for &c in &coords {
                            b.fix(slot(n, c));
                        }
                    }
                }
            }
            for f in &p.fixes {
                b.fix(slot(mesh.global_node(f.facet, f.node), f.coord));
            }
            for (s1, s2) in &p.shares {
                b.share(
                    slot(mesh.global_node(s1.facet, s1.node), s1.coord),
                    slot(mesh.global_node(s2.facet, s2.node), s2.coord),
                );
            }
            if p.remove_inplane_rigid {
                let f0 = &p.facets[0];
                let ax = normal_axis(f0, 0)?;
                let inplane: Vec<usize> = (0..3).filter(|c| *c != ax).collect();
                let n0 = mesh.corner_node(0, 0);
                for &c in &inplane {
                    b.fix(slot(n0, c));
                }
                let n1 = mesh.corner_node(0, 1);
                let ah = f0.a.normalize();
                // The component least aligned with A is the one most sensitive to rotation about z.
                let c = if ah[inplane[0]].abs() < ah[inplane[1]].abs() {
                    inplane[0]
                } else {
                    inplane[1]
                };
                b.fix(slot(n1, c));
            }
            if let (Some(m), Some(flip)) = (&mirror, flip) {
                for &(s1, s2, sign) in &m.links {
                    b.share_signed(s1, s2, flip * sign);
                }
            }
            Ok(b.build())
        };
        let dofs = build_dofs(mesh.reference_coordinates(), Some(1.0))?;
        // Supports of a half model whose mirror images the problem does not hold: the half model
        // holds them (each image coordinate is its kept one's copy).
        let mirrored_fixes: Vec<usize> = match &mirror {
            Some(m) => {
                let plain = build_dofs(mesh.reference_coordinates(), None)?;
                let fixed = |s: usize| plain.slot_dof[s].is_none();
                let mut v: Vec<usize> = m
                    .links
                    .iter()
                    .filter(|&&(s1, s2, _)| fixed(s1) != fixed(s2))
                    .map(|&(s1, s2, _)| if fixed(s1) { s2 } else { s1 })
                    .collect();
                v.sort_unstable();
                v.dedup();
                v
            }
            None => Vec::new(),
        };

        let mels = mesh.elements();
        let mut elements = Vec::with_capacity(mels.len());
        let mut element_slots = Vec::with_capacity(mels.len());
        let mut element_dofs = Vec::with_capacity(mels.len());
        for el in &mels {
            let (o, ea, eb) = mesh.element_geometry(el);
            let (a, bb, alpha, e0) = flat_reference(o, ea, eb);
            elements.push(
                ThinPlate::new(a, bb, alpha, &e0, p.material, p.quadrature)
                    .with_curvature(p.curvature),
            );
            let s = mesh.element_slots(el);
            element_dofs.push(dofs.element_dofs(&s));
            element_slots.push(s);
        }
        let reference = mesh.reference_coordinates();
        let mut springs = Vec::with_capacity(p.creases.len());
        for c in &p.creases {
            let grad = |(f, n): (usize, usize), flip: bool| {
                let g = mesh.global_node(f, n);
                let (a, b) = if flip { (6, 3) } else { (3, 6) };
                [a, a + 1, a + 2, b, b + 1, b + 2].map(|k| slot(g, k))
            };
            let (si, sj) = (grad(c.node_i, c.flip_i), grad(c.node_j, c.flip_j));
            let mut slots = [0usize; 12];
            slots[..6].copy_from_slice(&si);
            slots[6..].copy_from_slice(&sj);
            let x0 = SVector::<f64, 12>::from_fn(|k, _| reference[slots[k]]);
            // θ(s = +1) = π − γ: the reference γ fixes the branch (folded references only).
            let gamma = std::f64::consts::PI - fold_angle_value(&x0, c.tangent, 1.0);
            if gamma.abs() <= 1e-9 || !gamma.is_finite() {
                return Err(ModelError::FlatCrease {
                    crease: c.crease,
                    node_i: c.node_i,
                    node_j: c.node_j,
                });
            }
            springs.push(Spring {
                couple: c.clone(),
                slots,
                orientation: gamma.signum(),
                weight: mirror
                    .as_ref()
                    .map_or(1.0, |m| m.weight_of_facets(c.node_i.0, c.node_j.0)),
                signs: signs_of(&dofs, &slots),
            });
        }
        if !springs.is_empty() && p.crease_law.is_none() {
            return Err(ModelError::MissingCreaseLaw);
        }
        if p.creases.iter().any(|c| c.law > p.extra_laws.len()) {
            return Err(ModelError::MissingCreaseLaw);
        }
        let mut stencils: Vec<Vec<Option<usize>>> =
            element_dofs.iter().map(|d| d.to_vec()).collect();
        for s in &springs {
            stencils.push(s.slots.iter().map(|&k| dofs.slot_dof[k]).collect());
        }
        // External load at λ = 1 on slots (computed before the pattern: displacement control
        // couples the loaded unknowns through QQᵀ, one more stencil).
        let load_full = external_load(&p.loads, &mesh, &elements, &element_slots);
        if let Some(m) = &mirror {
            let scale = load_full.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if let Some(&(s1, s2, _)) = m.links.iter().find(|&&(s1, s2, sign)| {
                (load_full[s2] - sign * load_full[s1]).abs() > 1e-9 * scale
            }) {
                return Err(ModelError::NotSymmetric(format!(
                    "the loads are not mirror-symmetric (coordinate slots {s1} and {s2})"
                )));
            }
        }
        let mut load = vec![0.0; dofs.num_free];
        dofs.reduce_add(&load_full, &mut load);
        let loaded: Vec<Option<usize>> = (0..dofs.num_free)
            .filter(|&i| load[i] != 0.0)
            .map(Some)
            .collect();
        if !loaded.is_empty() && loaded.len() <= MAX_LOAD_STENCIL {
            stencils.push(loaded);
        }
        let pattern = SparsePattern::new(dofs.num_free, &stencils);
        let element_weight: Vec<f64> = mels
            .iter()
            .map(|el| {
                mirror
                    .as_ref()
                    .map_or(1.0, |m| m.weight_of_facets(el.facet, el.facet))
            })
            .collect();
        let element_signs = element_slots
            .iter()
            .map(|sl| signs_of(&dofs, sl).map(Box::new))
            .collect();
        let antisymmetric = match &mirror {
            None => None,
            Some(_) => {
                let anti = build_dofs(vec![0.0; mesh.num_slots()], Some(-1.0))?;
                let mut st: Vec<Vec<Option<usize>>> = element_slots
                    .iter()
                    .map(|sl| sl.iter().map(|&k| anti.slot_dof[k]).collect())
                    .collect();
                for sp in &springs {
                    st.push(sp.slots.iter().map(|&k| anti.slot_dof[k]).collect());
                }
                let pattern = SparsePattern::new(anti.num_free, &st);
                let solver = SparseSolver::new(&pattern).map_err(|e| {
                    ModelError::NotSymmetric(format!(
                        "the antisymmetric check's symbolic factorization: {e:?}"
                    ))
                })?;
                Some(Box::new(Antisymmetric {
                    tangent: SparseMatrix::zeros(&pattern),
                    element_signs: element_slots
                        .iter()
                        .map(|sl| signs_of(&anti, sl).map(Box::new))
                        .collect(),
                    spring_signs: springs
                        .iter()
                        .map(|sp| signs_of(&anti, &sp.slots))
                        .collect(),
                    dofs: anti,
                    pattern,
                    solver,
                }))
            }
        };
        let position_unknowns = (0..mesh.num_nodes)
            .map(|n| [0, 1, 2].map(|c| dofs.slot_dof[slot(n, c)]))
            .filter(|u| u.iter().any(Option::is_some))
            .collect();
        let followers = followers(&p.loads, &mesh, &dofs, &pattern)?;
        // The followers' generalised forces at λ = 1 in the reference (m·w on unit gradients)
        // count in the load scale.
        let follower_norm2: f64 = followers.iter().map(|f| f.mw * f.mw).sum();
        let load_norm = (norm(&load).powi(2) + follower_norm2).sqrt();
        let tangent = SparseMatrix::zeros(&pattern);
        let nslots = mesh.num_slots();
        let mut model = StaticModel {
            mesh,
            dofs,
            elements,
            element_slots,
            element_dofs,
            pattern,
            load_full,
            load,
            load_base: Vec::new(),
            base_norm: 0.0,
            load_norm,
            tangent,
            q: vec![0.0; nslots],
            f_full: vec![0.0; nslots],
            fe: Vec36::zeros(),
            ke: Mat36::zeros(),
            scratch: PlateScratch::default(),
            stiffness_scale: 0.0,
            springs,
            law: p.crease_law.clone(),
            extra_laws: p.extra_laws.clone(),
            position_unknowns,
            followers,
            element_weight,
            element_signs,
            mirror,
            antisymmetric,
            mirrored_fixes,
        };
        let x0 = model.initial_state();
        let mut r = vec![0.0; model.dofs.num_free];
        model.evaluate(&x0, 0.0, &mut r, Evaluation::ForceTangent);
        model.stiffness_scale = (0..model.pattern.n)
            .map(|j| model.tangent.values[model.pattern.col_ptr[j]].abs())
            .fold(0.0, f64::max);
        Ok(model)
    }
}

/// The edge nodes of the follower edge moments of `loads`, in the reference configuration.
fn followers(
    loads: &[Load],
    mesh: &Mesh,
    dofs: &DofMap,
    pattern: &SparsePattern,
) -> Result<Vec<Follower>, ModelError> {
    let reference = mesh.reference_coordinates();
    let mut out: Vec<Follower> = Vec::new();
    for l in loads {
        let Load::FollowerEdgeMoment {
            facet,
            edge,
            moment_per_length,
        } = l
        else {
            continue;
        };
        let fm = &mesh.facets[*facet];
        let (t, _, kc) = fm.edge_tangent(*edge);
        if !fm.edge_is_square(*edge) {
            return Err(ModelError::SkewFollower {
                facet: *facet,
                edge: *edge,
            });
        }
        let mut weight: Vec<(usize, f64)> = Vec::new();
        for (n0, n1, len) in edge_windows(mesh, *facet, *edge) {
            for n in [n0, n1] {
                match weight.iter_mut().find(|(m, _)| *m == n) {
                    Some(w) => w.1 += 0.5 * len,
                    None => weight.push((n, 0.5 * len)),
                }
            }
        }
        for (n, w) in weight {
            let slots = [0, 1, 2].map(|c| slot(n, 3 * kc + c));
            let g0 = Vector3::from_fn(|c, _| reference[slots[c]]);
            let gp = g0 - t * g0.dot(&t);
            let e1 = gp.normalize();
            let dof = slots.map(|k| dofs.slot_dof[k]);
            let block = [0, 1, 2].map(|a| {
                [0, 1, 2].map(|b| match (dof[a], dof[b]) {
                    (Some(i), Some(j)) if i >= j => pattern.position(i, j),
                    _ => None,
                })
            });
            out.push(Follower {
                slots,
                block,
                mw: moment_per_length * w,
                t,
                e1,
                e2: t.cross(&e1),
                theta_ref: 0.0,
            });
        }
    }
    Ok(out)
}

/// What one pass over the elements and springs computes besides the force.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Evaluation {
    /// The force only (no Hessians).
    Force,
    /// The internal energy and the force (line-search trials).
    EnergyForce,
    /// The force and the tangent.
    ForceTangent,
}

/// Loaded unknowns up to which the pattern holds the QQᵀ block of displacement control.
const MAX_LOAD_STENCIL: usize = 256;

/// Law `k` of a couple: 0 the problem's law, k ≥ 1 `extra[k − 1]` ([`CreaseCouple::law`]).
fn law_of<'a>(
    main: &'a Option<CreaseLaw>,
    extra: &'a [CreaseLaw],
    k: usize,
) -> Option<&'a CreaseLaw> {
    match k {
        0 => main.as_ref(),
        j => extra.get(j - 1),
    }
}

/// The windows (first node, second node, length) of facet edge `edge` whose halves are the
/// tributary lengths of the edge nodes (trapezoidal lumping).
fn edge_windows(mesh: &Mesh, facet: usize, edge: usize) -> Vec<(usize, usize, f64)> {
    let fm = &mesh.facets[facet];
    let nodes = mesh.edge_nodes(facet, edge);
    let uniform = if edge.is_multiple_of(2) {
        fm.facet.a.norm() / fm.facet.nx as f64
    } else {
        fm.facet.b.norm() / fm.facet.ny as f64
    };
    nodes
        .windows(2)
        .map(|w| {
            let len = if fm.facet.grading == 1.0 {
                uniform
            } else {
                (mesh.reference_position(w[1]) - mesh.reference_position(w[0])).norm()
            };
            (w[0], w[1], len)
        })
        .collect()
}

/// Slot-level external load at λ = 1.
fn external_load(
    loads: &[Load],
    mesh: &Mesh,
    elements: &[ThinPlate],
    element_slots: &[[usize; 36]],
) -> Vec<f64> {
    {
        let mut load_full = vec![0.0; mesh.num_slots()];
        let add_el = |lf: &mut Vec<f64>, ei: usize, v: &Vec36| {
            for k in 0..36 {
                lf[element_slots[ei][k]] += v[k];
            }
        };
        for l in loads {
            match l {
                Load::Pressure { facet, traction } => {
                    for loc in 0..mesh.facets[*facet].elements.len() {
                        let ei = mesh.element_index(*facet, loc);
                        add_el(&mut load_full, ei, &elements[ei].surface_load(*traction));
                    }
                }
                Load::EdgeForce {
                    facet,
                    edge,
                    force_per_length,
                } => {
                    for (loc, le) in mesh.facets[*facet].edge_elements(*edge) {
                        let ei = mesh.element_index(*facet, loc);
                        add_el(
                            &mut load_full,
                            ei,
                            &elements[ei].edge_load(le, *force_per_length),
                        );
                    }
                }
                Load::PointForce { facet, node, force } => {
                    let g = mesh.global_node(*facet, *node);
                    for c in 0..3 {
                        load_full[slot(g, c)] += force[c];
                    }
                }
                Load::EdgeMoment {
                    facet,
                    edge,
                    moment_per_length,
                } => {
                    let fm = &mesh.facets[*facet];
                    let (t, _, kc) = fm.edge_tangent(*edge);
                    let gc0 = fm.cross_edge_hat(*edge);
                    let txg = t.cross(&gc0);
                    let qv = txg * (*moment_per_length / txg.norm_squared());
                    // On a skew edge the normal slope is (g_c − (g_c0·t) g_t)·n̂ / sin α;
                    // ∫ δg_t ds along the edge = δr(end) − δr(start), so the g_t part
                    // becomes a force pair on the edge's end positions.
                    let qt = qv * (-gc0.dot(&t));
                    // Tributary (trapezoidal) lumping on the cross-edge gradient of
                    // the edge nodes; see the module docs for why not ∫ S ds.
                    let nodes = mesh.edge_nodes(*facet, *edge);
                    for (n0, n1, len) in edge_windows(mesh, *facet, *edge) {
                        for n in [n0, n1] {
                            for c in 0..3 {
                                load_full[slot(n, 3 * kc + c)] += 0.5 * len * qv[c];
                            }
                        }
                    }
                    let (first, last) = (nodes[0], nodes[nodes.len() - 1]);
                    for c in 0..3 {
                        load_full[slot(last, c)] += qt[c];
                        load_full[slot(first, c)] -= qt[c];
                    }
                }
                // Configuration-dependent: evaluated with the forces (`StaticModel::followers`).
                Load::FollowerEdgeMoment { .. } => {}
            }
        }
        load_full
    }
}

impl StaticModel {
    /// Initial unknowns (the reference configuration).
    pub fn initial_state(&self) -> Vec<f64> {
        self.dofs.initial_unknowns()
    }

    /// Full slot vector of unknowns `x`.
    pub fn coordinates(&self, x: &[f64]) -> Vec<f64> {
        self.dofs.expand(x)
    }

    /// Current position of a global node.
    pub fn node_position(&self, x: &[f64], node: usize) -> Vector3<f64> {
        let q = self.coordinates(x);
        Vector3::new(q[slot(node, 0)], q[slot(node, 1)], q[slot(node, 2)])
    }

    /// Mean displacement `r − r0` of a set of global nodes.
    pub fn mean_displacement(&self, x: &[f64], nodes: &[usize]) -> Vector3<f64> {
        let q = self.coordinates(x);
        let mut s = Vector3::zeros();
        for &n in nodes {
            let p = Vector3::new(q[slot(n, 0)], q[slot(n, 1)], q[slot(n, 2)]);
            s += p - self.mesh.reference_position(n);
        }
        s / nodes.len() as f64
    }

    /// Node table for CSV output: `node,facet,x0,y0,z0,x,y,z` per line.
    pub fn positions_csv(&self, x: &[f64]) -> String {
        let q = self.coordinates(x);
        let mut s = String::from("node,facet,x0,y0,z0,x,y,z\n");
        for (fi, f) in self.mesh.facets.iter().enumerate() {
            for ln in 0..f.num_nodes() {
                let g = self.mesh.global_node(fi, ln);
                let p0 = f.positions[ln];
                s += &format!(
                    "{g},{fi},{},{},{},{},{},{}\n",
                    p0.x,
                    p0.y,
                    p0.z,
                    q[slot(g, 0)],
                    q[slot(g, 1)],
                    q[slot(g, 2)]
                );
            }
        }
        s
    }

    /// Total strain energy at unknowns `x`.
    pub fn strain_energy(&self, x: &[f64]) -> f64 {
        let q = self.coordinates(x);
        self.elements
            .iter()
            .zip(&self.element_slots)
            .map(|(el, s)| el.strain_energy(&self.mesh.gather(&q, s)))
            .sum()
    }

    /// Σ m·wₙ·θₙ of the follower edge moments at unknowns `x` (J per unit λ): their work from
    /// the reference, so that the load potential is −λ times it. θ is continued from the last
    /// accepted state ([`NonlinearSystem::accept`]).
    pub fn follower_work(&self, x: &[f64]) -> f64 {
        let q = self.coordinates(x);
        self.followers
            .iter()
            .map(|f| f.mw * f.angle(&Vector3::from_fn(|c, _| q[f.slots[c]])).0)
            .sum()
    }

    /// Fold angle θ (rad) and tributary length of every crease couple at unknowns `x`.
    pub fn crease_angles(&self, x: &[f64]) -> Vec<(usize, f64, f64)> {
        let q = self.coordinates(x);
        self.springs
            .iter()
            .map(|s| {
                let xs = SVector::<f64, 12>::from_fn(|k, _| q[s.slots[k]]);
                (
                    s.couple.crease,
                    fold_angle_value(&xs, s.couple.tangent, s.orientation),
                    s.couple.length,
                )
            })
            .collect()
    }

    /// The crease couples, in the order of [`Self::crease_angles`].
    pub fn couples(&self) -> impl Iterator<Item = &CreaseCouple> {
        self.springs.iter().map(|s| &s.couple)
    }

    /// The crease law, if the problem has creases.
    pub fn crease_law(&self) -> Option<&CreaseLaw> {
        self.law.as_ref()
    }

    /// The crease law of couple `k` (in the order of [`Self::couples`]).
    pub fn couple_law(&self, k: usize) -> Option<&CreaseLaw> {
        let s = self.springs.get(k)?;
        law_of(&self.law, &self.extra_laws, s.couple.law)
    }

    /// Crease energy Σ L ∫_{θ0}^{θ} M dθ over the couples (J).
    pub fn crease_energy(&self, x: &[f64]) -> f64 {
        self.crease_angles(x)
            .iter()
            .enumerate()
            .map(|(k, (_, th, l))| {
                self.couple_law(k)
                    .map_or(0.0, |law| l * law.energy_theta_with_contact(*th))
            })
            .sum()
    }

    /// Slot-level elastic force `Q_s(q)` of the full coordinate vector (allocating; tests/outputs).
    pub fn full_elastic_force(&self, q: &[f64]) -> Vec<f64> {
        let mut f = vec![0.0; q.len()];
        let mut fe = Vec36::zeros();
        for (el, s) in self.elements.iter().zip(&self.element_slots) {
            el.elastic_force_into(&self.mesh.gather(q, s), &mut fe);
            for k in 0..36 {
                f[s[k]] += fe[k];
            }
        }
        f
    }

    /// Assembled constant mass matrix on the tangent pattern.
    pub fn mass_matrix(&self) -> SparseMatrix {
        let mut m = SparseMatrix::zeros(&self.pattern);
        let mut me = Mat36::zeros();
        for (ei, el) in self.elements.iter().enumerate() {
            if self.element_weight[ei] == 0.0 {
                continue;
            }
            el.mass_matrix_into(&mut me);
            weigh(
                &mut me,
                self.element_weight[ei],
                self.element_signs[ei].as_deref(),
            );
            m.add(&self.pattern, StencilId(ei), me.as_slice());
        }
        m
    }

    /// The facets' material tangent `Σ_e K_m,e` at `x` (the elements' strain-rate stiffness,
    /// [`ThinPlate::material_tangent_into`]; the crease springs left out) on the tangent
    /// pattern, written into `out`; `false` (and `out` unspecified) where an element has none.
    pub fn material_tangent_into(&mut self, x: &[f64], out: &mut [f64]) -> bool {
        self.dofs.expand_into(x, &mut self.q);
        out.iter_mut().for_each(|v| *v = 0.0);
        let scratch = &mut self.scratch;
        assemble_elements(
            ElementSet {
                elements: &self.elements,
                slots: &self.element_slots,
                weights: &self.element_weight,
                signs: &self.element_signs,
            },
            &self.q,
            &self.pattern,
            out,
            &mut self.ke,
            |el, e, ke| el.material_tangent_into(e, ke, scratch),
        )
    }

    /// The facets' strain-rate force `K_m(x) v` (reduced) at unknowns `x` and velocities `v`,
    /// written into `out` ([`ThinPlate::material_force_into`]); `false` where an element has
    /// none.
    pub fn material_force_into(&mut self, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.dofs.expand_into(x, &mut self.q);
        let mut qv = vec![0.0; self.q.len()];
        self.dofs.expand_change_into(v, &mut qv);
        let f_full = &mut self.f_full;
        f_full.iter_mut().for_each(|f| *f = 0.0);
        let mut ok = true;
        for ei in 0..self.elements.len() {
            let w = self.element_weight[ei];
            if w == 0.0 {
                continue;
            }
            let s = &self.element_slots[ei];
            let e = Vec36::from_fn(|i, _| self.q[s[i]]);
            let ed = Vec36::from_fn(|i, _| qv[s[i]]);
            if self.elements[ei]
                .material_force_into(&e, &ed, &mut self.fe)
                .is_none()
            {
                ok = false;
                break;
            }
            for (&slot, f) in s.iter().zip(self.fe.iter()) {
                f_full[slot] += w * f;
            }
        }
        out.iter_mut().for_each(|o| *o = 0.0);
        self.dofs.reduce_add(&self.f_full, out);
        ok
    }

    /// A half model ([`PlateProblem::mirror`]): whether the tangent at `x` is positive definite
    /// against antisymmetric perturbations (the symmetric state is stable against breaking the
    /// symmetry); `None` for a whole structure. One assembly and one LLᵀ factorization of the
    /// antisymmetric system, the size of the half model's.
    pub fn antisymmetric_stable(&mut self, x: &[f64]) -> Option<bool> {
        let mut anti = self.antisymmetric.take()?;
        self.dofs.expand_into(x, &mut self.q);
        anti.tangent.clear();
        let (fe, scratch) = (&mut self.fe, &mut self.scratch);
        assemble_elements(
            ElementSet {
                elements: &self.elements,
                slots: &self.element_slots,
                weights: &self.element_weight,
                signs: &anti.element_signs,
            },
            &self.q,
            &anti.pattern,
            &mut anti.tangent.values,
            &mut self.ke,
            |el, e, ke| {
                el.force_and_tangent_with(e, fe, ke, scratch);
                Some(())
            },
        );
        let n_el = self.elements.len();
        let mut qc = SVector::<f64, 12>::zeros();
        let mut kc = SMatrix::<f64, 12, 12>::zeros();
        for (si, s) in self.springs.iter().enumerate() {
            if s.weight == 0.0 {
                continue;
            }
            let law = law_of(&self.law, &self.extra_laws, s.couple.law).expect("checked in new");
            s.force_tangent(&self.q, law, &mut qc, &mut kc);
            weigh(&mut kc, s.weight, anti.spring_signs[si].as_ref());
            anti.pattern.scatter_add(
                StencilId(n_el + si),
                kc.as_slice(),
                &mut anti.tangent.values,
            );
        }
        let stable = anti.dofs.num_free == 0 || anti.solver.factorize_llt(&anti.tangent.values);
        self.antisymmetric = Some(anti);
        Some(stable)
    }

    /// A half model: the coordinate slots that are fixed only because their mirror image is (a
    /// support the problem states on one side of the plane only; empty when the supports are
    /// symmetric).
    pub fn mirrored_fixes(&self) -> &[usize] {
        &self.mirrored_fixes
    }

    /// The mirror of a half model.
    pub fn mirror(&self) -> Option<&Mirror> {
        self.mirror.as_ref()
    }

    /// Unknowns of the antisymmetric perturbations of a half model.
    pub fn antisymmetric_unknowns(&self) -> Option<usize> {
        self.antisymmetric.as_ref().map(|a| a.dofs.num_free)
    }

    /// Reduced generalized force of a uniform acceleration field `g` (m/s², gravity) on the
    /// facets' mass: Σ_e M_e e_g with e_g the rigid translation by g (position coordinates g,
    /// gradients 0), which is the consistent load ∫ Sᵀ ρh g dA exactly.
    pub fn gravity_load(&self, g: Vector3<f64>) -> Vec<f64> {
        let mut f_full = vec![0.0; self.dofs.slot_dof.len()];
        let mut me = Mat36::zeros();
        let mut eg = Vec36::zeros();
        for k in [0, 3, 6, 9] {
            for i in 0..3 {
                eg[3 * k + i] = g[i];
            }
        }
        for (el, s) in self.elements.iter().zip(&self.element_slots) {
            el.mass_matrix_into(&mut me);
            let fe = me * eg;
            for (&slot, f) in s.iter().zip(fe.iter()) {
                f_full[slot] += f;
            }
        }
        let mut r = vec![0.0; self.dofs.num_free];
        self.dofs.reduce_add(&f_full, &mut r);
        r
    }

    /// Dense tangent at unknowns `x` (small problems: eigenvalues, tests).
    pub fn dense_tangent(&mut self, x: &[f64]) -> DMatrix<f64> {
        let mut r = vec![0.0; self.dofs.num_free];
        self.residual_and_tangent(x, 0.0, &mut r);
        self.tangent.to_dense(&self.pattern)
    }

    /// One pass over elements and springs at unknowns `x`: writes `r(x, λ)`, refills the tangent
    /// for [`Evaluation::ForceTangent`], and returns the internal energy for
    /// [`Evaluation::EnergyForce`] (0 otherwise) and the residual norms.
    fn evaluate(
        &mut self,
        x: &[f64],
        lambda: f64,
        r: &mut [f64],
        what: Evaluation,
    ) -> (f64, ResidualNorms) {
        let with_tangent = what == Evaluation::ForceTangent;
        self.dofs.expand_into(x, &mut self.q);
        self.f_full.iter_mut().for_each(|v| *v = 0.0);
        if with_tangent {
            self.tangent.clear();
        }
        let mut energy = 0.0;
        for ei in 0..self.elements.len() {
            let w = self.element_weight[ei];
            if w == 0.0 {
                continue;
            }
            let s = &self.element_slots[ei];
            let e = Vec36::from_fn(|i, _| self.q[s[i]]);
            match what {
                Evaluation::ForceTangent => {
                    self.elements[ei].force_and_tangent_with(
                        &e,
                        &mut self.fe,
                        &mut self.ke,
                        &mut self.scratch,
                    );
                    weigh(&mut self.ke, w, self.element_signs[ei].as_deref());
                    self.pattern.scatter_add(
                        StencilId(ei),
                        self.ke.as_slice(),
                        &mut self.tangent.values,
                    );
                }
                Evaluation::EnergyForce => {
                    energy += w * self.elements[ei].energy_and_force_into(&e, &mut self.fe);
                }
                Evaluation::Force => self.elements[ei].elastic_force_into(&e, &mut self.fe),
            }
            for (&slot, f) in s.iter().zip(self.fe.iter()) {
                self.f_full[slot] += w * f;
            }
        }
        let n_el = self.elements.len();
        let mut qc = SVector::<f64, 12>::zeros();
        let mut kc = SMatrix::<f64, 12, 12>::zeros();
        for (si, s) in self.springs.iter().enumerate() {
            if s.weight == 0.0 {
                continue;
            }
            let law = law_of(&self.law, &self.extra_laws, s.couple.law).expect("checked in new");
            if with_tangent {
                s.force_tangent(&self.q, law, &mut qc, &mut kc);
                weigh(&mut kc, s.weight, s.signs.as_ref());
                self.pattern.scatter_add(
                    StencilId(n_el + si),
                    kc.as_slice(),
                    &mut self.tangent.values,
                );
            } else {
                let x = s.gather(&self.q);
                let l = s.couple.length;
                let theta = spring_force(
                    &x,
                    s.couple.tangent,
                    s.orientation,
                    |th| l * law.moment_theta_with_contact(th).0,
                    &mut qc,
                );
                if what == Evaluation::EnergyForce {
                    energy += s.weight * l * law.energy_theta_with_contact(theta);
                }
            }
            for (&slot, f) in s.slots.iter().zip(qc.iter()) {
                self.f_full[slot] += s.weight * f;
            }
        }
        for fl in &self.followers {
            let g = Vector3::from_fn(|c, _| self.q[fl.slots[c]]);
            let (_, grad, hess) = fl.angle(&g);
            for c in 0..3 {
                self.f_full[fl.slots[c]] -= lambda * fl.mw * grad[c];
            }
            if with_tangent {
                for a in 0..3 {
                    for b in 0..3 {
                        if let Some(pos) = fl.block[a][b] {
                            self.tangent.values[pos] -= lambda * fl.mw * hess[(a, b)];
                        }
                    }
                }
            }
        }
        r.iter_mut().for_each(|v| *v = 0.0);
        let mut reaction = 0.0;
        for (s, d) in self.dofs.slot_dof.iter().enumerate() {
            match d {
                Some(k) => r[*k] += self.dofs.slot_sign[s] * self.f_full[s],
                // A half model's coordinates held at 0 by the mirror carry internal forces that
                // the image cancels, not reactions.
                None if self.dofs.zero[s] => {}
                None => reaction += self.f_full[s] * self.f_full[s],
            }
        }
        for (ri, li) in r.iter_mut().zip(&self.load) {
            *ri -= lambda * li;
        }
        if !self.load_base.is_empty() {
            for (ri, bi) in r.iter_mut().zip(&self.load_base) {
                *ri -= bi;
            }
            if what == Evaluation::EnergyForce {
                energy -= self
                    .load_base
                    .iter()
                    .zip(x)
                    .map(|(b, v)| b * v)
                    .sum::<f64>();
            }
        }
        // Rounding floor: each residual entry sums terms of size ~ K_ii·|q|;
        // ε √n of that is unreachable noise (see `ResidualNorms::floor`).
        let q_max = self.q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let floor = f64::EPSILON * (r.len() as f64).sqrt() * self.stiffness_scale * q_max;
        let norms = ResidualNorms {
            residual: norm(r),
            load: lambda.abs() * self.load_norm + self.base_norm,
            reaction: reaction.sqrt(),
            floor,
        };
        (energy, norms)
    }
}

impl NonlinearSystem for StaticModel {
    fn num_unknowns(&self) -> usize {
        self.dofs.num_free
    }
    fn pattern(&self) -> &SparsePattern {
        &self.pattern
    }
    fn residual(&mut self, x: &[f64], lambda: f64, r: &mut [f64]) -> ResidualNorms {
        self.evaluate(x, lambda, r, Evaluation::Force).1
    }
    fn residual_and_tangent(&mut self, x: &[f64], lambda: f64, r: &mut [f64]) -> ResidualNorms {
        self.evaluate(x, lambda, r, Evaluation::ForceTangent).1
    }
    fn tangent_values(&self) -> &[f64] {
        &self.tangent.values
    }
    fn accept(&mut self, x: &[f64]) {
        if self.followers.is_empty() {
            return;
        }
        self.dofs.expand_into(x, &mut self.q);
        for fl in &mut self.followers {
            let g = Vector3::from_fn(|c, _| self.q[fl.slots[c]]);
            let (theta, _, _) = fl.angle(&g);
            let gp = g - fl.t * g.dot(&fl.t);
            if gp.norm() > 0.0 {
                fl.e1 = gp.normalize();
                fl.e2 = fl.t.cross(&fl.e1);
                fl.theta_ref = theta;
            }
        }
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl crate::solve::minimize::EnergySystem for StaticModel {
    fn internal_energy(&mut self, x: &[f64]) -> f64 {
        let base: f64 = self.load_base.iter().zip(x).map(|(b, v)| b * v).sum();
        self.strain_energy(x) + self.crease_energy(x) - base
    }
    fn energy_and_residual(
        &mut self,
        x: &[f64],
        lambda: f64,
        r: &mut [f64],
    ) -> (f64, ResidualNorms) {
        self.evaluate(x, lambda, r, Evaluation::EnergyForce)
    }
    fn load_vector(&self) -> &[f64] {
        &self.load
    }
    /// One trial (or time step) of a solver may turn no crease couple by more than π/2. A fold
    /// angle that jumps by more than π has passed θ = 0 ≡ 2π: its facets have folded through
    /// each other, over the contact barrier of its law (infinite at closing, but a finite step
    /// can jump it), where the crease potential jumps. With no trial turning a couple by more
    /// than π/2, a jump across the cut (at least 3π/2) is never mistaken for a turn, and the
    /// fold angle along a solver's iterates is continuous.
    fn admissible(&self, from: &[f64], to: &[f64]) -> Result<(), String> {
        let (a, b) = (self.crease_angles(from), self.crease_angles(to));
        for (i, ((crease, ta, _), (_, tb, _))) in a.iter().zip(&b).enumerate() {
            let jump = (tb - ta).abs();
            // (A NaN angle is no turn the solvers may take either.)
            if jump.is_nan() || jump > std::f64::consts::FRAC_PI_2 {
                let why = if jump > std::f64::consts::PI {
                    "across 0 = 360 deg: it folds through itself, over its facets' contact"
                } else {
                    "more than 90 deg in one step"
                };
                return Err(format!(
                    "crease {} turns at couple {i} from {:.1} deg to {:.1} deg, {why}",
                    crease + 1,
                    ta.to_degrees(),
                    tb.to_degrees()
                ));
            }
        }
        Ok(())
    }

    fn material_stiffness(&mut self, x: &[f64], out: &mut [f64]) -> bool {
        self.material_tangent_into(x, out)
    }

    fn material_force(&mut self, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.material_force_into(x, v, out)
    }

    fn motion(&self, dx: &[f64]) -> f64 {
        self.position_unknowns
            .iter()
            .map(|u| {
                u.iter()
                    .flatten()
                    .map(|&i| dx[i] * dx[i])
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::facet::Refine;

    fn facet(origin: Vector3<f64>, b: Vector3<f64>) -> Facet {
        Facet {
            origin,
            a: Vector3::new(0.0, 1.0, 0.0),
            b,
            nx: 1,
            ny: 1,
            grading: 1.0,
            refine: [Refine::Both; 2],
        }
    }

    /// Two unit facets meeting along the edge x = 0, y ∈ [0, 1]; facet 1 folded by `fold` (rad)
    /// out of the plane of facet 0; one crease couple at the corner nodes (0, 0, 0).
    fn two_facets(fold: f64, law: bool) -> PlateProblem {
        let f0 = facet(Vector3::zeros(), Vector3::new(-1.0, 0.0, 0.0));
        let f1 = facet(Vector3::zeros(), Vector3::new(fold.cos(), 0.0, fold.sin()));
        let material = PlateMaterial {
            young: 1e9,
            poisson: 0.3,
            thickness: 1e-3,
            density: 1000.0,
        };
        let mut p = PlateProblem::single(f0, material);
        p.facets.push(f1);
        p.supports.push([EdgeSupport::Free; 4]);
        p.creases.push(CreaseCouple {
            crease: 3,
            node_i: (0, 0),
            node_j: (1, 0),
            flip_i: false,
            flip_j: true,
            tangent: 0,
            length: 0.5,
            law: 0,
        });
        if law {
            p.crease_law = Some(CreaseLaw::default_law());
        }
        p
    }

    /// The second facet swung from 0.5 to 0.6 rad is a step the model represents; swung from
    /// 3.0 to −3.0 rad (past fully folded, through the first facet) it is not: the fold angle
    /// wraps at 0 = 2π; nor is a swing of 1.8 rad in one step.
    #[test]
    fn a_crease_folding_through_itself_is_not_admissible() {
        use crate::solve::minimize::EnergySystem;
        let m = StaticModel::try_new(&two_facets(0.5, true)).unwrap();
        let x = |fold: f64| {
            StaticModel::try_new(&two_facets(fold, true))
                .unwrap()
                .initial_state()
        };
        let theta = |fold: f64| m.crease_angles(&x(fold))[0].1;
        assert!((theta(0.6) - theta(0.5)).abs() < 0.2);
        assert!(m.admissible(&x(0.5), &x(0.6)).is_ok());
        assert!(m.admissible(&x(3.0), &x(2.9)).is_ok());
        let (a, b) = (theta(3.0), theta(-3.0));
        assert!((a - b).abs() > std::f64::consts::PI, "{a} {b}");
        let err = m.admissible(&x(3.0), &x(-3.0)).unwrap_err();
        assert!(
            err.contains("crease 4 turns") && err.contains("folds through itself"),
            "{err}"
        );
        // A turn of more than 90 deg in one trial is not taken either (halved by the solvers).
        let err = m.admissible(&x(0.2), &x(2.0)).unwrap_err();
        assert!(err.contains("more than 90 deg"), "{err}");
        assert!(m.admissible(&x(0.2), &x(1.6)).is_ok());
    }

    /// A crease pressed into its facets' contact zone (θ = 0.5°, the zone is 1°): the barrier
    /// is in energy, residual and tangent alike (central differences; the plate made soft so
    /// that the crease's terms set the scale), it pushes the crease open, and it is larger
    /// there than the law's own moment, so an error in it would show.
    #[test]
    fn a_crease_in_contact_has_an_exact_force_and_tangent() {
        use crate::solve::minimize::EnergySystem;
        let mut p = two_facets(std::f64::consts::PI - 0.5_f64.to_radians(), true);
        p.material.young = 1e-3;
        let mut m = StaticModel::try_new(&p).unwrap();
        let n = m.dofs.num_free;
        let x0 = perturbed(&m.initial_state(), 1e-5);
        let law = CreaseLaw::default_law();
        let theta = m.crease_angles(&x0)[0].1;
        assert!(theta > 0.0 && theta < law.contact().zone, "{theta}");
        let (mc, _) = law.contact().moment(theta);
        let (ml, _) = law.eval(0.5 * theta);
        assert!(mc < 0.0 && mc.abs() > 3.0 * ml.abs(), "{mc} {ml}");
        let mut r = vec![0.0; n];
        m.residual_and_tangent(&x0, 0.0, &mut r);
        let k = m.tangent.to_dense(&m.pattern);
        assert_gradient(&mut m, &x0, &r, 1e-8, |m, x| m.internal_energy(x));
        assert_tangent(&mut m, &x0, 0.0, &k, 1e-8, 1e-5);
    }

    /// With a dead load held beside λ·Q (`set_loads`) and the couple on a second law, the
    /// energy the minimizer sees is the potential of the residual: central differences of
    /// (energy − λQᵀx) match r(x, λ) entry by entry, and `internal_energy` is the same energy.
    #[test]
    fn the_dead_load_and_a_couples_own_law_are_in_energy_and_residual_alike() {
        use crate::solve::minimize::EnergySystem;
        let mut p = two_facets(0.5, true);
        p.extra_laws = vec![CreaseLaw::default_law()];
        p.creases[0].law = 1;
        let mut m = StaticModel::try_new(&p).unwrap();
        let n = m.dofs.num_free;
        let load: Vec<f64> = (0..n).map(|i| 0.3 * ((i % 5) as f64 - 2.0)).collect();
        let base: Vec<f64> = (0..n).map(|i| 0.2 * ((i % 3) as f64 - 1.0)).collect();
        m.set_loads(load.clone(), base);
        // A deformed state: the initial state perturbed.
        let x0 = perturbed(&m.initial_state(), 1e-3);
        let lambda = 0.7;
        let mut r = vec![0.0; n];
        let (e0, _) = m.energy_and_residual(&x0, lambda, &mut r);
        assert!((m.internal_energy(&x0) - e0).abs() <= 1e-12 * e0.abs().max(1e-12));
        let pot = |m: &mut StaticModel, x: &[f64]| {
            let mut s = vec![0.0; n];
            let (e, _) = m.energy_and_residual(x, lambda, &mut s);
            e - lambda * load.iter().zip(x).map(|(q, v)| q * v).sum::<f64>()
        };
        assert_gradient(&mut m, &x0, &r, 1e-7, pot);
        // A law index beyond the given laws is a build error.
        p.creases[0].law = 2;
        assert_eq!(
            StaticModel::try_new(&p).err(),
            Some(ModelError::MissingCreaseLaw)
        );
    }

    /// The follower edge moment: its generalised force is the gradient of its potential −λΣmwθ
    /// and its load stiffness the derivative of that force (central differences, at a state
    /// rolled past θ = π, which the continuation of θ must carry), and its work is m·b·θ_tip.
    #[test]
    fn a_follower_edge_moment_is_conservative_with_an_exact_tangent() {
        use crate::solve::linear::SparseSolver;
        use crate::solve::minimize::EnergySystem;
        use crate::solve::path::{solve_path, PathOptions};
        let (l, m_end) = (12.0, 0.6 * 50.0 * std::f64::consts::PI / 3.0);
        let mut p = PlateProblem::single(
            Facet {
                origin: Vector3::zeros(),
                a: Vector3::new(l, 0.0, 0.0),
                b: Vector3::new(0.0, 1.0, 0.0),
                nx: 6,
                ny: 1,
                grading: 1.0,
                refine: [Refine::Both; 2],
            },
            PlateMaterial {
                young: 1.2e6,
                poisson: 0.0,
                thickness: 0.1,
                density: 1.0,
            },
        );
        p.supports[0][3] = EdgeSupport::FullyFixed;
        p.loads.push(Load::FollowerEdgeMoment {
            facet: 0,
            edge: 1,
            moment_per_length: m_end,
        });
        let mut m = StaticModel::try_new(&p).unwrap();
        let mut solver = SparseSolver::new(&m.pattern).unwrap();
        let mut x = m.initial_state();
        let opts = PathOptions {
            initial_increment: 0.05,
            max_increment: 0.05,
            ..PathOptions::default()
        };
        solve_path(&mut m, &mut solver, &mut x, &opts, |_, _| {}).unwrap();
        // 0.6 of the moment that closes the circle: the end turned by 0.6·2π = 3.77 rad > π.
        let theta_tip = m.follower_work(&x) / m_end;
        assert!(
            (theta_tip - 1.2 * std::f64::consts::PI).abs() < 1e-2 * theta_tip,
            "{theta_tip}"
        );
        let n = m.dofs.num_free;
        let x0 = perturbed(&x, 1e-3);
        let lambda = 0.8;
        let pot =
            |m: &mut StaticModel, x: &[f64]| m.internal_energy(x) - lambda * m.follower_work(x);
        let mut r = vec![0.0; n];
        m.residual_and_tangent(&x0, lambda, &mut r);
        let k = m.tangent.to_dense(&m.pattern);
        assert_gradient(&mut m, &x0, &r, 1e-6, pot);
        assert_tangent(&mut m, &x0, lambda, &k, 1e-6, 1e-6);
        // The follower part alone: the dead edge moment's tangent has no load term, the
        // follower's does (the check above is not passed by the elastic tangent alone).
        let mut r0 = vec![0.0; n];
        m.residual_and_tangent(&x0, 0.0, &mut r0);
        let k0 = m.tangent.to_dense(&m.pattern);
        assert!((&k - &k0).norm() > 1e-3 * m_end, "no load stiffness");
    }

    /// `x` with a fixed pattern of perturbations of amplitude `amp` (a state off the reference).
    fn perturbed(x: &[f64], amp: f64) -> Vec<f64> {
        x.iter()
            .enumerate()
            .map(|(i, v)| v + amp * ((i * 7 % 11) as f64 / 11.0 - 0.5))
            .collect()
    }

    /// Asserts that `k` is the derivative of the residual r(·, λ) at `x0`: central differences
    /// of step `h`, column by column, within `rel` of k's largest entry.
    fn assert_tangent(
        m: &mut StaticModel,
        x0: &[f64],
        lambda: f64,
        k: &nalgebra::DMatrix<f64>,
        h: f64,
        rel: f64,
    ) {
        let n = x0.len();
        let kscale = k.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let (mut xp, mut xm) = (x0.to_vec(), x0.to_vec());
            xp[i] += h;
            xm[i] -= h;
            m.residual(&xp, lambda, &mut rp);
            m.residual(&xm, lambda, &mut rm);
            for j in 0..n {
                let fdk = (rp[j] - rm[j]) / (2.0 * h);
                assert!(
                    (fdk - k[(j, i)]).abs() <= rel * kscale,
                    "tangent ({j}, {i}): difference {fdk:e}, analytic {:e}",
                    k[(j, i)]
                );
            }
        }
    }

    /// Asserts that `r` is the gradient of `pot` at `x0`: central differences of step `h`, entry
    /// by entry, within 1e-5 of r's largest entry.
    fn assert_gradient(
        m: &mut StaticModel,
        x0: &[f64],
        r: &[f64],
        h: f64,
        pot: impl Fn(&mut StaticModel, &[f64]) -> f64,
    ) {
        let scale = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for i in 0..x0.len() {
            let (mut xp, mut xm) = (x0.to_vec(), x0.to_vec());
            xp[i] += h;
            xm[i] -= h;
            let fd = (pot(m, &xp) - pot(m, &xm)) / (2.0 * h);
            assert!(
                (fd - r[i]).abs() <= 1e-5 * scale,
                "entry {i}: potential difference {fd:e}, residual {:e}",
                r[i]
            );
        }
    }

    #[test]
    fn a_flat_crease_is_a_build_error_naming_it() {
        assert!(StaticModel::try_new(&two_facets(0.5, true)).is_ok());
        let err = StaticModel::try_new(&two_facets(0.0, true)).err().unwrap();
        assert_eq!(
            err,
            ModelError::FlatCrease {
                crease: 3,
                node_i: (0, 0),
                node_j: (1, 0)
            }
        );
        assert!(err.to_string().contains("crease 3 is flat"), "{err}");
        assert_eq!(
            StaticModel::try_new(&two_facets(0.5, false)).err(),
            Some(ModelError::MissingCreaseLaw)
        );
        let mut p = two_facets(0.5, true);
        p.supports.pop();
        assert!(matches!(
            StaticModel::try_new(&p),
            Err(ModelError::SupportCount { .. })
        ));
    }
}
