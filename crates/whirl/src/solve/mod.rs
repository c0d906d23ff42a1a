//! Analyses of an assembled [`System`](crate::system::System).

pub mod campbell;
pub mod damping;
pub mod hb;
pub mod modal;
pub(crate) mod newton;
pub mod problem;
pub mod sensitivity;
pub mod statics;
pub mod transient;
pub mod unbalance;
