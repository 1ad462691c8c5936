//! The flexible layout of a scene: its facets as parallelograms in the stress-free reference
//! configuration, the creases as pairs of facet edges, the named points and lines that supports
//! and loads refer to, the outline for ρ, and the loads per unit input.
//!
//! The stress-free reference is the rigid rest state e0ʳ of §3.1 (Miura-ori) or the fold at the
//! zero-moment angle (Z-fold), taken from the rigid mechanism's pose: the facets are flat there.
//!
//! Facet corners: 0 origin, 1 origin + A, 2 origin + A + B, 3 origin + B; edges 0: corner 0→1,
//! 1: 1→2, 2: 3→2, 3: 0→3 (see [`crate::mesh::facet`]).

use crate::rigid::jet::Jet;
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
    pub places: Vec<(&'static str, Vec<Place>)>,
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
    pub fn new(scene: &Scene, q_rest: f64) -> Layout {
        match &scene.geometry {
            Geometry::MiuraUnit {
                crease_length,
                sector_angle_deg,
                ..
            } => Layout::miura(
                &MiuraUnit::new(*crease_length, sector_angle_deg.to_radians()),
                q_rest,
                scene.mesh.n as usize,
                scene,
            ),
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
            ),
        }
    }

    fn miura(m: &MiuraUnit, q: f64, n: usize, scene: &Scene) -> Layout {
        let pose = m.pose(Jet::constant(q));
        let facets = pose
            .facets
            .iter()
            .map(|f| LayoutFacet {
                origin: v(f.p0.value()),
                a: v(f.a.value()),
                b: v(f.b.value()),
                nx: n,
                ny: n,
                flip: false,
            })
            .collect();
        // Crease x_c is edge 0 of facet c and edge 3 of facet c−1, both running from o.
        let creases = (0..4)
            .map(|c| LayoutCrease {
                fi: (c + 3) % 4,
                ei: 3,
                fj: c,
                ej: 0,
            })
            .collect();
        let corner = |facet, corner| vec![Place::Corner { facet, corner }];
        let places = vec![
            (
                "o",
                (0..4)
                    .map(|f| Place::Corner {
                        facet: f,
                        corner: 0,
                    })
                    .collect(),
            ),
            ("A", corner(0, 1)),
            ("B", corner(1, 1)),
            ("C", corner(2, 1)),
            ("D", corner(3, 1)),
            ("E", corner(0, 2)),
            ("F", corner(1, 2)),
            ("G", corner(2, 2)),
            ("H", corner(3, 2)),
        ];
        let outline = (0..4).flat_map(|f| [(f, 1, false), (f, 2, true)]).collect();
        let (f1, f4) = m.force_directions();
        let t = (0.5 * m.gamma0).tan();
        let mirror = |d: [f64; 3]| Vector3::new(d[0], -d[1], d[2]);
        let pattern_loads = vec![
            UnitLoad::Corner {
                facet: 1,
                corner: 2,
                force: v(f1),
            },
            UnitLoad::Corner {
                facet: 2,
                corner: 2,
                force: mirror(f1),
            },
            UnitLoad::Corner {
                facet: 0,
                corner: 2,
                force: v(f4) * t,
            },
            UnitLoad::Corner {
                facet: 3,
                corner: 2,
                force: mirror(f4) * t,
            },
        ];
        let loads = scene
            .actuators
            .iter()
            .map(|a| match a.pattern {
                LoadPattern::DiagonalCorners => pattern_loads.clone(),
                LoadPattern::FreeEdges => unreachable!("validated by the scene"),
            })
            .collect();
        let disp_outputs = vec![
            DispOutput {
                places: corner(1, 2),
                direction: v(f1),
            },
            DispOutput {
                places: corner(0, 2),
                direction: v(f4),
            },
        ];
        Layout {
            facets,
            creases,
            places,
            outline,
            loads,
            disp_outputs,
            plane: (Vector3::zeros(), Vector3::z()),
            flat_area: m.flat_area(),
            size: m.l,
        }
    }

    fn zfold(z: &ZFold, phi: f64, nx: usize, ny: usize, scene: &Scene) -> Layout {
        let (s, c) = phi.sin_cos();
        let top = Vector3::new(0.0, 0.0, z.a * c);
        let along = Vector3::new(0.0, z.b, 0.0);
        // Both facets start at the same crease end so that the crease edges run the same way;
        // facet 1's A × B then points down in the flat state, hence `flip`.
        let facets = vec![
            LayoutFacet {
                origin: top,
                a: Vector3::new(z.a * s, 0.0, -z.a * c),
                b: along,
                nx,
                ny,
                flip: false,
            },
            LayoutFacet {
                origin: top,
                a: Vector3::new(-z.a * s, 0.0, -z.a * c),
                b: along,
                nx,
                ny,
                flip: true,
            },
        ];
        let creases = vec![LayoutCrease {
            fi: 0,
            ei: 3,
            fj: 1,
            ej: 3,
        }];
        let places = vec![
            ("crease", vec![Place::Edge { facet: 0, edge: 3 }]),
            (
                "crease_end",
                vec![Place::Corner {
                    facet: 0,
                    corner: 0,
                }],
            ),
            ("edge1", vec![Place::Edge { facet: 0, edge: 1 }]),
            ("edge2", vec![Place::Edge { facet: 1, edge: 1 }]),
            (
                "edge1_ends",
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
                "edge2_ends",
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
        let outline = vec![
            (0, 1, false),
            (0, 2, true),
            (1, 2, false),
            (1, 1, true),
            (1, 0, true),
            (0, 0, false),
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
        Layout {
            facets,
            creases,
            places,
            outline,
            loads,
            disp_outputs,
            plane: (Vector3::zeros(), Vector3::z()),
            flat_area: z.flat_area(),
            size: z.a.max(z.b),
        }
    }

    pub fn place(&self, name: &str) -> Option<&[Place]> {
        self.places
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, p)| p.as_slice())
    }
}
