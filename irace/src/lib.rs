//! irace
