//! One module per subcommand, each with its `Args` (flags defined once, help next to them)
//! and a `run` that returns the exit code: 0 success, 1 input rejected, 2 usage error.
//! Standard output is written through [`output`] only, so that a closed pipe or a full
//! disk ends every subcommand by the same rule.

pub mod check;
pub mod compile;
pub mod design;
pub mod engine;
pub mod export;
pub mod fmt;
pub mod grammar;
pub mod import;
pub mod input;
pub mod irace;
pub mod lint;
pub mod output;
pub mod prune;
pub mod render;
pub mod report;
pub mod simulate;
pub mod watch;

/// Exit code: success.
pub const OK: u8 = 0;
/// Exit code: the input was rejected (diagnostics printed).
pub const REJECTED: u8 = 1;
/// Exit code: usage error.
pub const USAGE: u8 = 2;
