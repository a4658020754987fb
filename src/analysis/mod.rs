//! Studies built on the core: single-grain measurements for the oracle comparisons and the
//! run-time-against-error study.

pub mod accuracy;
pub mod checks;
pub mod golden;
pub mod paper;
pub mod readings;
pub mod separation;
pub mod signmap;
pub mod single_grain;
pub mod stability;
pub mod sweep;
