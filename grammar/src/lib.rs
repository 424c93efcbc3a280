//! bt-grammar
