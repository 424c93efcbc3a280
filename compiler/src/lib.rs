//! bt-compiler
