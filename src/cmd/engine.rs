//! Engine selection (`--engine`): which [`TickEngine`] ticks the trees.
//!
//! The interpreter (`interp`) is the semantic reference. The JIT (`jit`) is not wired in
//! yet: asking for it is a usage error that says so. When the compiler's JIT lands, it is
//! added here and becomes the default; every engine gives the same bits (runtime invariant).

use bt_runtime::{Interpreter, Program, TickEngine};

/// The engines `--engine` accepts.
pub const NAMES: [&str; 2] = ["interp", "jit"];

/// The engine used when `--engine` is not given.
pub const DEFAULT: &str = "interp";

/// An engine ready to tick `program`. Compiled engines may keep code built for that
/// program, so the engine is made per program.
pub struct Engine {
    name: &'static str,
    inner: Box<dyn TickEngine>,
}

impl Engine {
    /// The `--engine` value it was chosen by (`interp`, `jit`).
    pub fn name(&self) -> &'static str {
        self.name
    }

    pub fn tick_engine(&self) -> &dyn TickEngine {
        self.inner.as_ref()
    }
}

/// Picks the engine called `name` for `program`; the error message is for the user
/// (exit code 2).
pub fn select(name: &str, _program: &Program) -> Result<Engine, String> {
    match name {
        "interp" | "interpreter" => Ok(Engine {
            name: "interp",
            inner: Box::new(Interpreter),
        }),
        "jit" => Err(
            "the JIT engine is not available yet in this build; use `--engine interp` (the default)"
                .to_string(),
        ),
        other => Err(format!(
            "unknown engine `{other}`; the engines are: {}",
            NAMES.join(", ")
        )),
    }
}
