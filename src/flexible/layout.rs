//! The flexible layout of a scene: its facets as parallelograms in the stress-free reference
//! configuration, the creases as pairs of facet edges, the named points and lines that supports
//! and loads refer to, the outline for ρ, and the loads per unit input.
//!
//! The stress-free reference is the rigid rest state e0ʳ of §3.1 (Miura-ori) or the fold at the
//! zero-moment angle (Z-fold), taken from the rigid mechanism's pose: the facets are flat there.
//!
//! Facet corners: 0 origin, 1 origin + A, 2 origin + A + B, 3 origin + B; edges 0: corner 0→1,
//! 1: 1→2, 2: 3→2, 3: 0→3 (see [`crate::mesh::facet`]).

use crate::pattern::{CheckedPattern, Pattern, PatternError};
use crate::rigid::mechanism::Mechanism;
use crate::rigid::{MiuraUnit, ZFold};
use crate::scene::{Geometry, LoadPattern, Scene};
use nalgebra::Vector3;

/// A facet of the layout.
#[derive(Clone, Debug)]
pub struct LayoutFacet {
    pub origin: Vector3<f64>,
    pub a: Vector3<f64>,
    pub b: Vector3<f64>,
    pub nx: usize,
    pub ny: usize,
    /// A × B points away from the sheet's common side: the crease springs swap its gradients.
    pub flip: bool,
}

/// A crease: edge `ei` of facet `fi` joined to edge `ej` of facet `fj`, both running the same way.
#[derive(Clone, Copy, Debug)]
pub struct LayoutCrease {
    pub fi: usize,
    pub ei: usize,
    pub fj: usize,
    pub ej: usize,
}

/// What a named support location covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    Corner { facet: usize, corner: usize },
    Edge { facet: usize, edge: usize },
}

/// A load per unit input.
#[derive(Clone, Debug)]
pub enum UnitLoad {
    /// A fixed-direction force (N per unit input) at a facet corner.
    Corner {
        facet: usize,
        corner: usize,
        force: Vector3<f64>,
    },
    /// A fixed-direction force per length (N/m per unit input) on a facet edge.
    Edge {
        facet: usize,
        edge: usize,
        force_per_length: Vector3<f64>,
    },
}

/// An actuator displacement output: the mean displacement of places along a direction.
#[derive(Clone, Debug)]
pub struct DispOutput {
    pub places: Vec<Place>,
    pub direction: Vector3<f64>,
}

#[derive(Clone, Debug)]
pub struct Layout {
    pub facets: Vec<LayoutFacet>,
    pub creases: Vec<LayoutCrease>,
    pub places: Vec<(String, Vec<Place>)>,
    /// Boundary chain (facet, edge, reversed) whose nodes form the outline polygon.
    pub outline: Vec<(usize, usize, bool)>,
    /// Per actuator, its loads per unit input.
    pub loads: Vec<Vec<UnitLoad>>,
    pub disp_outputs: Vec<DispOutput>,
    /// Σ0: point and unit normal.
    pub plane: (Vector3<f64>, Vector3<f64>),
    pub flat_area: f64,
    /// Characteristic size of the structure (m): the largest facet edge.
    pub size: f64,
}

fn v(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

impl Layout {
    /// The layout of a scene at its rigid rest coordinate `q_rest`.
    pub fn new(scene: &Scene, q_rest: f64) -> Result<Layout, PatternError> {
        Ok(match &scene.geometry {
            Geometry::MiuraUnit {
                crease_length,
                sector_angle_deg,
                ..
            } => Layout::miura(
                &MiuraUnit::new(*crease_length, sector_angle_deg.to_radians()),
                q_rest,
                scene.mesh.n as usize,
                scene,
            )?,
            Geometry::MiuraSheet {
                crease_length,
                sector_angle_deg,
                units,
                ..
            } => Layout::miura_sheet(
                &MiuraUnit::new(*crease_length, sector_angle_deg.to_radians()),
                q_rest,
                [units[0] as usize, units[1] as usize],
                scene.mesh.n as usize,
                scene,
            )?,
            Geometry::Pattern { .. } => Layout::pattern(scene)?,
            Geometry::Zfold {
                facet_length,
                facet_width,
                ..
            } => Layout::zfold(
                &ZFold {
                    a: *facet_length,
                    b: *facet_width,
                },
                q_rest,
                scene.mesh.nx as usize,
                scene.mesh.ny as usize,
                scene,
            )?,
        })
    }

    /// The Miura-ori unit as the sheet of 1 × 1 units ([`Layout::miura_sheet`]).
    fn miura(m: &MiuraUnit, q: f64, n: usize, scene: &Scene) -> Result<Layout, PatternError> {
        Layout::miura_sheet(m, q, [1, 1], n, scene)
    }

    /// A Miura-ori sheet of `units` at the unit's rigid coordinate q, dragged at its four corners
    /// as the unit is at E…H (Eq. 29–32): F1 at corner_F and corner_G, F1·tan(γ0/2) at corner_E
    /// and corner_H, along the unit's facet diagonals in the deployment plane.
    pub fn miura_sheet(
        m: &MiuraUnit,
        q: f64,
        units: [usize; 2],
        n: usize,
        scene: &Scene,
    ) -> Result<Layout, PatternError> {
        let pattern = crate::rigid::sheet::sheet_pattern(m, q, units);
        let checked = pattern.check()?;
        let (f1, f4) = m.force_directions();
        let t = (0.5 * m.gamma0).tan();
        let mirror = |d: [f64; 3]| Vector3::new(d[0], -d[1], d[2]);
        let at = |name: &str| {
            let k = pattern.vertex(name).expect("a sheet corner");
            checked.first_corner(k)
        };
        let corner_load = |name: &str, force: Vector3<f64>| {
            let (facet, corner) = at(name);
            UnitLoad::Corner {
                facet,
                corner,
                force,
            }
        };
        let pattern_loads = vec![
            corner_load("corner_F", v(f1)),
            corner_load("corner_G", mirror(f1)),
            corner_load("corner_E", v(f4) * t),
            corner_load("corner_H", mirror(f4) * t),
        ];
        let loads = scene
            .actuators
            .iter()
            .map(|a| match a.pattern {
                LoadPattern::DiagonalCorners => pattern_loads.clone(),
                LoadPattern::FreeEdges | LoadPattern::PointForces => {
                    unreachable!("validated by the scene")
                }
            })
            .collect();
        let corner_place = |name: &str| {
            let (facet, corner) = at(name);
            vec![Place::Corner { facet, corner }]
        };
        let disp_outputs = vec![
            DispOutput {
                places: corner_place("corner_F"),
                direction: v(f1),
            },
            DispOutput {
                places: corner_place("corner_E"),
                direction: v(f4),
            },
        ];
        let cells = (units[0] * units[1]) as f64;
        Ok(Layout::from_pattern(
            &checked,
            n,
            loads,
            disp_outputs,
            m.flat_area() * cells,
            m.l,
        ))
    }

    /// A `pattern` scene: its point forces at the vertices' first facet corners; the actuator
    /// displacement output is that of the first force's vertex along the force.
    fn pattern(scene: &Scene) -> Result<Layout, PatternError> {
        let p = scene
            .geometry
            .pattern()
            .ok_or_else(|| PatternError("not a pattern scene".into()))?;
        let checked = p.check()?;
        let vertex = |name: &str| {
            p.vertex(name)
                .ok_or_else(|| PatternError(format!("{name:?} is not a vertex of the pattern")))
        };
        let mut loads = Vec::new();
        for a in &scene.actuators {
            let mut l = Vec::new();
            for f in &a.forces {
                let (facet, corner) = checked.first_corner(vertex(&f.at)?);
                l.push(UnitLoad::Corner {
                    facet,
                    corner,
                    force: v(f.force),
                });
            }
            for f in &a.edge_forces {
                let (u, w) = (vertex(&f.edge[0])?, vertex(&f.edge[1])?);
                let (facet, edge) = checked.boundary_edge(u, w).ok_or_else(|| {
                    PatternError(format!(
                        "actuator {:?}: the side {} to {} of an edge force is not on the pattern's boundary",
                        a.name, f.edge[0], f.edge[1]
                    ))
                })?;
                l.push(UnitLoad::Edge {
                    facet,
                    edge,
                    force_per_length: v(f.force_per_length),
                });
            }
            loads.push(l);
        }
        // The displacement output: at the first actuator's first nonzero point force, else at the
        // first vertex of its first nonzero edge force, along the force.
        let a0 = scene
            .actuators
            .first()
            .ok_or_else(|| PatternError("no actuator".into()))?;
        let (at, direction) = match a0.forces.iter().find(|f| f.force != [0.0; 3]) {
            Some(f) => (vertex(&f.at)?, v(f.force)),
            None => {
                let e = a0
                    .edge_forces
                    .iter()
                    .find(|f| f.force_per_length != [0.0; 3])
                    .ok_or_else(|| {
                        PatternError("the first actuator has no nonzero force".into())
                    })?;
                (vertex(&e.edge[0])?, v(e.force_per_length))
            }
        };
        let (facet, corner) = checked.first_corner(at);
        let disp_outputs = vec![DispOutput {
            places: vec![Place::Corner { facet, corner }],
            direction: direction.normalize(),
        }];
        let (area, size) = (checked.flat_area(), checked.largest_side());
        Ok(Layout::from_pattern(
            &checked,
            scene.mesh.n as usize,
            loads,
            disp_outputs,
            area,
            size,
        ))
    }

    /// The layout of a checked pattern with `n` × `n` elements per facet: the facets at the
    /// folded rest state, the creases, the named vertices (and `v<k>`) as places covering every
    /// facet corner at the vertex, the boundary loop; Σ0 is z = 0.
    pub fn from_pattern(
        p: &CheckedPattern,
        n: usize,
        loads: Vec<Vec<UnitLoad>>,
        disp_outputs: Vec<DispOutput>,
        flat_area: f64,
        size: f64,
    ) -> Layout {
        let x = &p.pattern.folded;
        let facets = p
            .corners
            .iter()
            .zip(&p.flip)
            .map(|(c, &flip)| {
                let o = v(x[c[0]]);
                LayoutFacet {
                    origin: o,
                    a: v(x[c[1]]) - o,
                    b: v(x[c[3]]) - o,
                    nx: n,
                    ny: n,
                    flip,
                }
            })
            .collect();
        let creases = p
            .creases
            .iter()
            .map(|c| LayoutCrease {
                fi: c.fi,
                ei: c.ei,
                fj: c.fj,
                ej: c.ej,
            })
            .collect();
        let corners_at = |k: usize| -> Vec<Place> {
            p.corners
                .iter()
                .enumerate()
                .filter_map(|(facet, c)| {
                    c.iter()
                        .position(|&w| w == k)
                        .map(|corner| Place::Corner { facet, corner })
                })
                .collect()
        };
        let mut places: Vec<(String, Vec<Place>)> = p
            .pattern
            .names
            .iter()
            .map(|(name, k)| (name.clone(), corners_at(*k)))
            .collect();
        for k in 0..x.len() {
            places.push((format!("v{k}"), corners_at(k)));
        }
        Layout {
            facets,
            creases,
            places,
            outline: p.outline.clone(),
            loads,
            disp_outputs,
            plane: (Vector3::zeros(), Vector3::z()),
            flat_area,
            size,
        }
    }

    /// The Z-fold as a two-facet pattern folded at φ: vertices 0 and 3 are the crease ends,
    /// 1–2 the free edge of facet 0 (+x), 4–5 that of facet 1; both facets start at vertex 0 so
    /// that the crease edges run the same way, and facet 1's A × B points down in the flat
    /// state (`flip`).
    fn zfold(
        z: &ZFold,
        phi: f64,
        nx: usize,
        ny: usize,
        scene: &Scene,
    ) -> Result<Layout, PatternError> {
        let (s, c) = phi.sin_cos();
        let (a, b) = (z.a, z.b);
        let assignment = match scene.geometry {
            Geometry::Zfold { assignment, .. } => assignment,
            _ => crate::scene::Assignment::Valley,
        };
        let pattern = Pattern {
            flat: vec![[0.0, 0.0], [a, 0.0], [a, b], [0.0, b], [-a, 0.0], [-a, b]],
            folded: vec![
                [0.0, 0.0, a * c],
                [a * s, 0.0, 0.0],
                [a * s, b, 0.0],
                [0.0, b, a * c],
                [-a * s, 0.0, 0.0],
                [-a * s, b, 0.0],
            ],
            facets: vec![[0, 1, 2, 3], [0, 4, 5, 3]],
            creases: vec![crate::pattern::PatternCrease {
                vertices: [0, 3],
                assignment,
            }],
            names: vec![],
        };
        let checked = pattern.check()?;
        let places = vec![
            ("crease".into(), vec![Place::Edge { facet: 0, edge: 3 }]),
            (
                "crease_end".into(),
                vec![Place::Corner {
                    facet: 0,
                    corner: 0,
                }],
            ),
            ("edge1".into(), vec![Place::Edge { facet: 0, edge: 1 }]),
            ("edge2".into(), vec![Place::Edge { facet: 1, edge: 1 }]),
            (
                "edge1_ends".into(),
                vec![
                    Place::Corner {
                        facet: 0,
                        corner: 1,
                    },
                    Place::Corner {
                        facet: 0,
                        corner: 2,
                    },
                ],
            ),
            (
                "edge2_ends".into(),
                vec![
                    Place::Corner {
                        facet: 1,
                        corner: 1,
                    },
                    Place::Corner {
                        facet: 1,
                        corner: 2,
                    },
                ],
            ),
        ];
        let loads = scene
            .actuators
            .iter()
            .map(|_| {
                vec![
                    UnitLoad::Edge {
                        facet: 0,
                        edge: 1,
                        force_per_length: Vector3::x(),
                    },
                    UnitLoad::Edge {
                        facet: 1,
                        edge: 1,
                        force_per_length: -Vector3::x(),
                    },
                ]
            })
            .collect();
        let disp_outputs = vec![DispOutput {
            places: vec![Place::Edge { facet: 0, edge: 1 }],
            direction: Vector3::x(),
        }];
        let mut layout = Layout::from_pattern(
            &checked,
            nx,
            loads,
            disp_outputs,
            z.flat_area(),
            z.a.max(z.b),
        );
        for f in &mut layout.facets {
            f.ny = ny;
        }
        layout.places = places;
        Ok(layout)
    }

    pub fn place(&self, name: &str) -> Option<&[Place]> {
        self.places
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, p)| p.as_slice())
    }
}
