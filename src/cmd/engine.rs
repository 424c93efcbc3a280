//! Engine selection (`--engine`): which [`TickEngine`] ticks the trees.
//!
//! The interpreter (`interp`) is the semantic reference. The JIT (`jit`, the default)
//! compiles the program with cranelift (`bt_compiler::jit`); every engine gives the same
//! bits (runtime invariant, tested by the compiler's differential tests).

use bt_runtime::{Interpreter, Program, TickEngine};

/// The engines `--engine` accepts.
pub const NAMES: [&str; 2] = ["interp", "jit"];

/// The engine used when `--engine` is not given.
pub const DEFAULT: &str = "jit";

/// An engine ready to tick `program`. The JIT keeps code built for that program and
/// borrows it (so that it recognises it by address, at no cost per tick), so the engine is
/// made per program and lives no longer than it.
pub struct Engine<'p> {
    name: &'static str,
    inner: Inner<'p>,
}

/// No trait object and no `Drop` that involves `'p`: an engine may be a temporary that is
/// dropped after the program it borrows (as in `match select(…, &program) { … }` at the
/// end of a closure).
enum Inner<'p> {
    Interp(Interpreter),
    Jit(bt_compiler::jit::BoundJit<'p>),
}

impl Engine<'_> {
    /// The `--engine` value it was chosen by (`interp`, `jit`).
    pub fn name(&self) -> &'static str {
        self.name
    }

    pub fn tick_engine(&self) -> &dyn TickEngine {
        match &self.inner {
            Inner::Interp(i) => i,
            Inner::Jit(j) => j,
        }
    }
}

/// Picks the engine called `name` for `program`; the error message is for the user
/// (exit code 2).
pub fn select<'p>(name: &str, program: &'p Program) -> Result<Engine<'p>, String> {
    match name {
        "interp" | "interpreter" => Ok(Engine {
            name: "interp",
            inner: Inner::Interp(Interpreter),
        }),
        "jit" => {
            let jit = std::sync::Arc::new(
                bt_compiler::jit::compile(program)
                    .map_err(|e| format!("{e}; use `--engine interp`"))?,
            );
            let bound = jit
                .bind(program)
                .ok_or("internal error: the JIT does not recognise the program it compiled")?;
            Ok(Engine {
                name: "jit",
                inner: Inner::Jit(bound),
            })
        }
        other => Err(format!(
            "unknown engine `{other}`; the engines are: {}",
            NAMES.join(", ")
        )),
    }
}
