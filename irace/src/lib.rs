//! irace
pub mod elimination;
pub mod stats;
