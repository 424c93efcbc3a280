//! bt-ge
