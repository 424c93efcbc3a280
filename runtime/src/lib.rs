//! `bt-runtime`: the robot's side of btc: its view of the world, the 14 Cedrata modules
//! with their per-robot state, the tree-walking interpreter (the semantic reference) and the
//! ABI that JIT-compiled trees call.
//!
//! A [`Program`] is a checked tree flattened once; a [`TickEngine`] is built for one
//! program and owns it (the [`Interpreter`], or the JIT's compiled code), and is shared by
//! the whole swarm; a [`Robot`] holds everything that changes (view, module state, memory
//! slots, RNG); [`Robot::control_step`] runs one 100 ms control step through an engine:
//! update the view from the raw readings, zero wheels and signal, tick the root of the
//! engine's program once, zero the wheels if the root returned success or failure, return
//! the actuators.
//!
//! Code map:
//! - [`io`]: the contract with the simulator ([`RawSensors`] in, [`Actuators`] out).
//! - [`view`]: the DAO — aggregated proximity, 5-tick ground filter, single-tick neighbour
//!   count, 11-tick message buffer and the vectors derived from it.
//! - [`program`]: the flattened tree with typed, profile-truncated module parameters.
//! - [`modules`]: the 14 modules and the random-draw rule.
//! - [`robot`]: per-robot state, [`Status`], [`TickEngine`].
//! - [`interpreter`]: the reference engine.
//! - [`abi`]: the `extern "C"` functions compiled trees call, listed once in
//!   [`abi::Import`], and the field offsets they use.
//! - [`profile`]: `paper` / `automode` as named quirk switches.
//! - [`testing`]: random trees and readings for differential tests of engines.
//!
//! Architecture invariants:
//! - The runtime is the robot's view: it never sees the truth. It reads only
//!   [`RawSensors`] (noise already applied by the simulator) and writes only
//!   [`Actuators`]; it knows no pose, no arena, no other robot's state.
//! - The [`Interpreter`] is the reference: any other engine (the cranelift JIT) must give
//!   the same statuses, wheels and signals.
//! - Same draws in the same order in every engine: the robot's RNG is consumed only by the
//!   modules, by the rule documented in [`modules`]; engines reach the modules through the
//!   same functions ([`abi`] for compiled code), so a run is bit-identical whatever the
//!   engine.
//! - A robot's randomness comes only from the seed given to [`Robot::new`]; nothing reads a
//!   clock or a global RNG.

pub mod abi;
pub mod interpreter;
pub mod io;
pub mod modules;
pub mod profile;
pub mod program;
pub mod robot;
pub mod testing;
pub mod view;

pub use interpreter::Interpreter;
pub use io::{Actuators, RabPacket, RawSensors};
pub use profile::Profile;
pub use program::{LeafProgram, Module, Op, Program};
pub use robot::{Robot, Status, TickEngine};
pub use view::{Message, Vec2, View};
