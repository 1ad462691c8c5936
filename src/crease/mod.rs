//! Creases: the experimental moment–angle law and (with the flexible model) the torsional spring
//! between facets.

pub mod contact;
pub mod law;
pub mod spring;

pub use contact::Contact;
pub use law::{AnalyticLaw, CreaseLaw, LawError};
