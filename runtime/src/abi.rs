//! (ABI: in progress)
