//! # membrane
//!
//! Deployment of folded space membranes after Wang et al. (2022): facets as ANCF thin plates,
//! creases as nonlinear torsional springs with an experimental moment–angle law, shipped as an
//! FMI 2.0 co-simulation FMU.
//!
//! Data flows one way: [`scene`] (what to simulate) → models ([`rigid`], flexible to come) →
//! [`simulation`] (the state/step/outputs interface) → front ends ([`fmi`], the `membrane` tool).
//! Units are SI throughout; degrees appear only in scene keys ending in `_deg` and in display units.

pub mod assembly;
pub mod crease;
pub mod element;
pub mod field;
pub mod flexible;
pub mod fmi;
pub mod mesh;
pub mod pattern;
pub mod plan;
pub mod problem;
pub mod rigid;
pub mod scene;
pub mod simulation;
pub mod solve;
pub mod verify;
pub mod vtk;

pub use scene::Scene;
pub use simulation::{Model, Outputs, State};
