//! bt-gp
