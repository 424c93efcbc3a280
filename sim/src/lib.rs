//! swarm-sim
pub mod arena;
pub mod grid;
pub mod mission;
pub mod noise;
pub mod rng;
pub mod run;
pub mod world;

pub use arena::Arena;
pub use mission::{FloorPatch, Mission, MissionKind, Scorer, Shape};
pub use noise::NoiseModel;
pub use run::{
    place, run, run_batch, run_grid, run_traced, simulate, simulate_timed, Controller, Observer,
    PhaseTimes, RunConfig, RunResult, SimError, Trace, TraceRow, TreeController,
};
pub use world::World;
