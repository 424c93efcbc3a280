//! `bt-runtime`: the robot's side of btc: its view of the world, the 14 Cedrata modules
//! with their per-robot state, the tree-walking interpreter (the semantic reference) and the
//! ABI that JIT-compiled trees call.

pub mod io;
pub mod profile;

pub use io::{Actuators, RabPacket, RawSensors};
pub use profile::Profile;
