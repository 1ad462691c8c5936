//! FMI 2.0 co-simulation front end: the variable table ([`variables`]), the model description
//! written from it ([`model_description`]), the instance and its state machine ([`instance`]), the
//! thin `extern "C"` layer ([`ffi`]) and the `.fmu` packager ([`package`]). Holds no physics.

pub mod ffi;
pub mod instance;
pub mod model_description;
pub mod package;
pub mod variables;
