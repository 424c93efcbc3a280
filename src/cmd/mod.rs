//! One module per subcommand, each with its `Args` (flags defined once, help next to them)
//! and a `run` that returns the exit code: 0 success, 1 input rejected, 2 usage error.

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

/// `n` with its noun in the right number ("1 generation", "3 generations"), so that no
/// message says "1 generations" or "problem(s)". Nouns here take a plain "s".
pub fn count(n: impl Into<u64>, noun: &str) -> String {
    let n = n.into();
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn count_says_one_and_many() {
        assert_eq!(super::count(1u64, "generation"), "1 generation");
        assert_eq!(super::count(0u64, "generation"), "0 generations");
        assert_eq!(super::count(3u32, "file"), "3 files");
    }
}
