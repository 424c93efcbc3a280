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

/// An engine ready to tick `program`. Compiled engines may keep code built for that
/// program, so the engine is made per program.
pub struct Engine {
    name: &'static str,
    inner: Box<dyn TickEngine>,
    jit: Option<std::sync::Arc<bt_compiler::jit::JitEngine>>,
}

impl Engine {
    /// The `--engine` value it was chosen by (`interp`, `jit`).
    pub fn name(&self) -> &'static str {
        self.name
    }

    pub fn tick_engine(&self) -> &dyn TickEngine {
        self.inner.as_ref()
    }

    /// The program to run with this engine: the JIT's own copy of `program` (which it
    /// recognises by address, at no cost per tick; given an equal program it compares it
    /// first), or `program` itself for the interpreter.
    #[allow(dead_code)]
    pub fn program<'a>(&'a self, program: &'a Program) -> &'a Program {
        self.jit.as_ref().map_or(program, |j| j.program())
    }
}

/// Picks the engine called `name` for `program`; the error message is for the user
/// (exit code 2).
pub fn select(name: &str, program: &Program) -> Result<Engine, String> {
    match name {
        "interp" | "interpreter" => Ok(Engine {
            name: "interp",
            inner: Box::new(Interpreter),
            jit: None,
        }),
        "jit" => {
            let jit = std::sync::Arc::new(
                bt_compiler::jit::compile(program)
                    .map_err(|e| format!("{e}; use `--engine interp`"))?,
            );
            Ok(Engine {
                name: "jit",
                inner: Box::new(SharedJit(jit.clone())),
                jit: Some(jit),
            })
        }
        other => Err(format!(
            "unknown engine `{other}`; the engines are: {}",
            NAMES.join(", ")
        )),
    }
}

/// The JIT engine shared between [`Engine::tick_engine`] and [`Engine::program`].
struct SharedJit(std::sync::Arc<bt_compiler::jit::JitEngine>);

impl TickEngine for SharedJit {
    fn tick_root(&self, program: &Program, robot: &mut bt_runtime::Robot) -> bt_runtime::Status {
        self.0.tick_root(program, robot)
    }
    fn name(&self) -> &'static str {
        self.0.name()
    }
}
