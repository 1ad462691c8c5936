//! Static plate scenes: single or several ANCF plate facets with edge supports and loads, for
//! benchmarks a user writes as a file (`membrane run SCENE --static`), in the conventions of the
//! deployment scenes (SI units, unknown keys rejected, ranges checked with the key named).
//!
//! ```toml
//! name = "ss_plate"
//! [material]
//! E = 1.0e6
//! nu = 0.3
//! h = 0.01
//! density = 1.0
//! [[facets]]
//! origin = [0.0, 0.0, 0.0]
//! a = [1.0, 0.0, 0.0]          # edge vector A (corner 0 -> 1), elements mesh[0] along it
//! b = [0.0, 1.0, 0.0]          # edge vector B (corner 0 -> 3)
//! mesh = [16, 16]
//! edges = ["simply_supported", "simply_supported", "simply_supported", "simply_supported"]
//! [[loads]]
//! kind = "pressure"            # pressure | edge_force | point_force | edge_moment
//! facet = 0
//! value = [0.0, 0.0, -1.0]     # N/m² (pressure), N/m (edge_force), N (point_force); N·m/m (edge_moment: a scalar)
//! follower = false             # edge_moment only: true keeps it a moment about the edge axis at
//!                              # any rotation (static runs; rectangular facets)
//! ```
//! Edges are numbered 0: corner 0→1, 1: corner 1→2, 2: corner 3→2, 3: corner 0→3; corners 0: origin,
//! 1: origin + A, 2: origin + A + B, 3: origin + B. Loads have fixed directions and are scaled by the
//! load factor λ from 0 to 1 (`--static`); in time (`--mode dynamic`) they are held at full value
//! from t = 0, with gravity, from rest in the reference configuration:
//!
//! ```toml
//! curvature = "stretch_normalized"   # second_fundamental_form (default: the paper's Eq. 18)
//! [[fixes]]                          # point supports: position components of facet corners
//! facet = 0
//! corner = 0
//! fix = ["x", "y", "z"]
//! [dynamics]
//! gravity = [0.0, 0.0, -9.81]        # m/s², default none
//! integrator_tolerance = 1e-4        # local position error per step × the largest facet edge
//!                                    # (fixed steps: the Newton stop, 1e-2 of it × the edge)
//! spectral_radius = 0.9              # generalized-α ρ∞
//! fixed_step = 0.0                   # s; 0 = adaptive
//! rayleigh_alpha = 0.0               # 1/s
//! rayleigh_beta = 0.0                # s
//! ```

use super::{Material, SceneError};
use crate::element::{Curvature, PlateMaterial, Quadrature};
use crate::mesh::Facet;
use crate::problem::{EdgeSupport, Load, NodeCoord, PlateProblem};
use crate::solve::dynamics::IntegratorOptions;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Support of a facet edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EdgeCondition {
    #[default]
    Free,
    /// Deflection and the slope along the edge held (the facet normal must be a global axis).
    SimplySupported,
    /// Additionally the slope across the edge.
    Clamped,
    /// All nine nodal coordinates of the edge nodes held.
    Fixed,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateFacet {
    /// Corner 0 (m).
    pub origin: [f64; 3],
    /// Edge vector A (m).
    pub a: [f64; 3],
    /// Edge vector B (m).
    pub b: [f64; 3],
    /// Elements along A and B.
    pub mesh: [u32; 2],
    /// Node grading towards the corners (1 = uniform; see `crate::mesh::grading_fractions`).
    #[serde(default = "one")]
    pub grading: f64,
    /// Supports of edges 0..4.
    #[serde(default)]
    pub edges: [EdgeCondition; 4],
}

fn one() -> f64 {
    1.0
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadKind {
    Pressure,
    EdgeForce,
    PointForce,
    EdgeMoment,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateLoad {
    pub kind: LoadKind,
    pub facet: usize,
    /// Edge for edge loads.
    #[serde(default)]
    pub edge: Option<usize>,
    /// Corner for point forces.
    #[serde(default)]
    pub corner: Option<usize>,
    /// Force vector, or a one-element list with the moment per length for edge moments.
    pub value: Vec<f64>,
    /// Edge moments only: the moment stays a moment about the edge's axis as the edge turns
    /// (large rotations; static runs). Default false: a dead generalised force on the
    /// cross-edge slope, exact to first order in the rotation.
    #[serde(default)]
    pub follower: bool,
}

/// Extra single-component supports at facet corners (e.g. to remove rigid-body motion).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CornerFix {
    pub facet: usize,
    pub corner: usize,
    /// Position components "x", "y", "z".
    pub fix: Vec<String>,
}

/// Load stepping.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StaticSolver {
    /// First load increment Δλ. Default 0.05.
    pub initial_increment: f64,
    /// Largest increment. Default 0.25.
    pub max_increment: f64,
    /// Relative residual tolerance. Default 1e-8.
    pub tolerance: f64,
}

impl Default for StaticSolver {
    fn default() -> Self {
        StaticSolver {
            initial_increment: 0.05,
            max_increment: 0.25,
            tolerance: 1e-8,
        }
    }
}

/// Time integration of a plate scene (`membrane run SCENE --mode dynamic`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlateDynamics {
    /// Gravitational acceleration (m/s²). Default none.
    pub gravity: [f64; 3],
    /// Local position error per step × the largest facet edge; with a fixed step, only the
    /// Newton iterations' stop (1e-2 of it × the edge). Default 1e-4.
    pub integrator_tolerance: f64,
    /// Generalized-α spectral radius ρ∞ in [0, 1]. Default 0.9.
    pub spectral_radius: f64,
    /// Fixed step (s); 0 adapts the steps. Default 0.
    pub fixed_step: f64,
    /// Rayleigh damping α_M (1/s). Default 0.
    pub rayleigh_alpha: f64,
    /// Rayleigh damping β_K (s). Default 0.
    pub rayleigh_beta: f64,
}

impl Default for PlateDynamics {
    fn default() -> Self {
        let o = IntegratorOptions::default();
        PlateDynamics {
            gravity: [0.0; 3],
            integrator_tolerance: o.tolerance,
            spectral_radius: o.spectral_radius,
            fixed_step: o.fixed_step,
            rayleigh_alpha: 0.0,
            rayleigh_beta: 0.0,
        }
    }
}

impl PlateDynamics {
    /// The integrator options (values checked by [`PlateScene::to_problem`]).
    pub fn options(&self) -> IntegratorOptions {
        IntegratorOptions {
            tolerance: self.integrator_tolerance,
            spectral_radius: self.spectral_radius,
            fixed_step: self.fixed_step,
            rayleigh_mass: self.rayleigh_alpha,
            rayleigh_stiffness: self.rayleigh_beta,
            ..IntegratorOptions::default()
        }
    }

    /// Gravity (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        vec3(self.gravity)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateScene {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default)]
    pub material: Material,
    pub facets: Vec<PlateFacet>,
    #[serde(default)]
    pub loads: Vec<PlateLoad>,
    #[serde(default)]
    pub fixes: Vec<CornerFix>,
    /// Remove the in-plane rigid modes of out-of-plane supported plates (see `crate::problem`).
    #[serde(default)]
    pub remove_inplane_rigid: bool,
    #[serde(default)]
    pub solver: StaticSolver,
    /// Bending strain measure of the elements.
    #[serde(default)]
    pub curvature: Curvature,
    #[serde(default)]
    pub dynamics: PlateDynamics,
}

fn err(key: String, message: String) -> SceneError {
    SceneError { key, message }
}

fn vec3(v: [f64; 3]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

impl PlateScene {
    /// The largest facet edge (m): the length scale of the integrator tolerance.
    pub fn size(&self) -> f64 {
        self.facets
            .iter()
            .flat_map(|f| [vec3(f.a).norm(), vec3(f.b).norm()])
            .fold(0.0, f64::max)
    }

    pub fn from_toml_str(text: &str) -> Result<PlateScene, SceneError> {
        let s: PlateScene = toml::from_str(text).map_err(|e| super::toml_error(text, &e))?;
        s.to_problem()?;
        Ok(s)
    }

    pub fn from_file(path: &std::path::Path) -> Result<PlateScene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            err(
                String::new(),
                format!("cannot read {}: {e}", path.display()),
            )
        })?;
        PlateScene::from_toml_str(&text)
    }

    /// The plate problem, with every value checked.
    pub fn to_problem(&self) -> Result<PlateProblem, SceneError> {
        let m = &self.material;
        let range = |key: &str, v: f64, ok: bool, what: &str| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(err(key.into(), format!("{v} is out of range {what}")))
            }
        };
        // The ranges of the deployment scenes (`Scene::validate`).
        range(
            "material.E",
            m.young,
            m.young > 0.0 && m.young <= 1e15,
            "(0, 1e15] Pa",
        )?;
        range("material.nu", m.nu, (0.0..0.5).contains(&m.nu), "[0, 0.5)")?;
        range("material.h", m.h, m.h > 0.0 && m.h <= 1.0, "(0, 1] m")?;
        range(
            "material.density",
            m.density,
            m.density > 0.0 && m.density <= 1e5,
            "(0, 1e5] kg/m³",
        )?;
        if self.facets.is_empty() {
            return Err(err("facets".into(), "at least one facet is needed".into()));
        }
        let mut facets = Vec::new();
        let mut supports = Vec::new();
        for (i, f) in self.facets.iter().enumerate() {
            for (key, v) in [("origin", f.origin), ("a", f.a), ("b", f.b)] {
                if let Some(x) = v.iter().find(|x| !(x.is_finite() && x.abs() <= 1e6)) {
                    return Err(err(
                        format!("facets[{i}].{key}"),
                        format!("{x} is out of range [-1e6, 1e6] m"),
                    ));
                }
            }
            let (a, b) = (vec3(f.a), vec3(f.b));
            let n = a.cross(&b);
            if n.norm().is_nan() || n.norm() <= 1e-12 * a.norm() * b.norm() {
                return Err(err(
                    format!("facets[{i}].b"),
                    "edges a and b must not be parallel".into(),
                ));
            }
            for (k, v) in f.mesh.iter().enumerate() {
                if !(1..=128).contains(v) {
                    return Err(err(
                        format!("facets[{i}].mesh[{k}]"),
                        format!("{v} is out of range [1, 128]"),
                    ));
                }
            }
            range(
                &format!("facets[{i}].grading"),
                f.grading,
                (1.0..=8.0).contains(&f.grading),
                "[1, 8]",
            )?;
            let axis_aligned = n.normalize().iamax();
            let needs_axis = f
                .edges
                .iter()
                .any(|e| matches!(e, EdgeCondition::SimplySupported | EdgeCondition::Clamped));
            if needs_axis && n.normalize()[axis_aligned].abs() < 1.0 - 1e-9 {
                return Err(err(
                    format!("facets[{i}].edges"),
                    "simply supported and clamped edges need a facet normal along a global axis"
                        .into(),
                ));
            }
            facets.push(Facet {
                origin: vec3(f.origin),
                a,
                b,
                nx: f.mesh[0] as usize,
                ny: f.mesh[1] as usize,
                grading: f.grading,
                refine: [crate::mesh::facet::Refine::Both; 2],
            });
            supports.push(f.edges.map(|e| match e {
                EdgeCondition::Free => EdgeSupport::Free,
                EdgeCondition::SimplySupported => EdgeSupport::SimplySupported,
                EdgeCondition::Clamped => EdgeSupport::Clamped,
                EdgeCondition::Fixed => EdgeSupport::FullyFixed,
            }));
        }
        let mut loads = Vec::new();
        for (i, l) in self.loads.iter().enumerate() {
            let key = |k: &str| format!("loads[{i}].{k}");
            if l.facet >= facets.len() {
                return Err(err(
                    key("facet"),
                    format!("{} is not a facet index (0..{})", l.facet, facets.len()),
                ));
            }
            let need = |o: Option<usize>, k: &str| {
                o.filter(|v| *v < 4)
                    .ok_or_else(|| err(key(k), format!("needs `{k}` in 0..4")))
            };
            let v3 = || {
                if l.value.len() == 3 && l.value.iter().all(|v| v.is_finite()) {
                    Ok(Vector3::new(l.value[0], l.value[1], l.value[2]))
                } else {
                    Err(err(
                        key("value"),
                        "must be a vector of 3 finite numbers".into(),
                    ))
                }
            };
            if l.follower && l.kind != LoadKind::EdgeMoment {
                return Err(err(key("follower"), "applies to edge moments only".into()));
            }
            loads.push(match l.kind {
                LoadKind::Pressure => Load::Pressure {
                    facet: l.facet,
                    traction: v3()?,
                },
                LoadKind::EdgeForce => Load::EdgeForce {
                    facet: l.facet,
                    edge: need(l.edge, "edge")?,
                    force_per_length: v3()?,
                },
                LoadKind::PointForce => {
                    let c = need(l.corner, "corner")?;
                    let fm = crate::mesh::FacetMesh::new(&facets[l.facet]);
                    Load::PointForce {
                        facet: l.facet,
                        node: fm.corner_node(c),
                        force: v3()?,
                    }
                }
                LoadKind::EdgeMoment => {
                    if l.value.len() != 1 || !l.value[0].is_finite() {
                        return Err(err(
                            key("value"),
                            "an edge moment is one number (N·m/m)".into(),
                        ));
                    }
                    let edge = need(l.edge, "edge")?;
                    if l.follower {
                        if !crate::mesh::FacetMesh::new(&facets[l.facet]).edge_is_square(edge) {
                            return Err(err(
                                key("follower"),
                                format!("edge {edge} of facet {} is not perpendicular to the facet's other edge: a follower edge moment needs a rectangular facet", l.facet),
                            ));
                        }
                        Load::FollowerEdgeMoment {
                            facet: l.facet,
                            edge,
                            moment_per_length: l.value[0],
                        }
                    } else {
                        Load::EdgeMoment {
                            facet: l.facet,
                            edge,
                            moment_per_length: l.value[0],
                        }
                    }
                }
            });
        }
        let mut fixes = Vec::new();
        for (i, f) in self.fixes.iter().enumerate() {
            if f.facet >= facets.len() || f.corner >= 4 {
                return Err(err(
                    format!("fixes[{i}]"),
                    "facet or corner out of range".into(),
                ));
            }
            let node = crate::mesh::FacetMesh::new(&facets[f.facet]).corner_node(f.corner);
            for c in &f.fix {
                let coord = ["x", "y", "z"].iter().position(|x| x == c).ok_or_else(|| {
                    err(
                        format!("fixes[{i}].fix"),
                        format!("{c:?} is not one of \"x\", \"y\", \"z\""),
                    )
                })?;
                fixes.push(NodeCoord {
                    facet: f.facet,
                    node,
                    coord,
                });
            }
        }
        let s = &self.solver;
        range(
            "solver.initial_increment",
            s.initial_increment,
            s.initial_increment > 0.0 && s.initial_increment <= 1.0,
            "(0, 1]",
        )?;
        range(
            "solver.max_increment",
            s.max_increment,
            s.max_increment >= s.initial_increment && s.max_increment <= 1.0,
            "[initial_increment, 1]",
        )?;
        range(
            "solver.tolerance",
            s.tolerance,
            s.tolerance >= 1e-14 && s.tolerance <= 1e-2,
            "[1e-14, 1e-2]",
        )?;
        let d = &self.dynamics;
        range(
            "dynamics.gravity",
            d.gravity.iter().map(|g| g.abs()).fold(0.0, f64::max),
            d.gravity.iter().all(|g| g.abs() <= 1e4),
            "[-1e4, 1e4] m/s² per component",
        )?;
        range(
            "dynamics.integrator_tolerance",
            d.integrator_tolerance,
            (1e-12..=1e-1).contains(&d.integrator_tolerance),
            "[1e-12, 0.1]",
        )?;
        range(
            "dynamics.spectral_radius",
            d.spectral_radius,
            (0.0..=1.0).contains(&d.spectral_radius),
            "[0, 1]",
        )?;
        range(
            "dynamics.fixed_step",
            d.fixed_step,
            d.fixed_step == 0.0 || (1e-9..=10.0).contains(&d.fixed_step),
            "0 or [1e-9, 10] s",
        )?;
        range(
            "dynamics.rayleigh_alpha",
            d.rayleigh_alpha,
            (0.0..=1e6).contains(&d.rayleigh_alpha),
            "[0, 1e6] 1/s",
        )?;
        range(
            "dynamics.rayleigh_beta",
            d.rayleigh_beta,
            (0.0..=1.0).contains(&d.rayleigh_beta),
            "[0, 1] s",
        )?;
        Ok(PlateProblem {
            facets,
            material: PlateMaterial {
                young: m.young,
                poisson: m.nu,
                thickness: m.h,
                density: m.density,
            },
            quadrature: Quadrature::default(),
            curvature: self.curvature,
            supports,
            fixes,
            shares: Vec::new(),
            remove_inplane_rigid: self.remove_inplane_rigid,
            loads,
            creases: Vec::new(),
            crease_law: None,
            extra_laws: Vec::new(),
            mirror: None,
        })
    }
}
