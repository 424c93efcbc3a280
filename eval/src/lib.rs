//! bt-eval
