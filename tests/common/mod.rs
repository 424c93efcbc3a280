//! Helpers shared by the end-to-end tests (each `tests/*.rs` is its own crate and includes
//! this module with `mod common;`).

use std::io::Write;
use std::process::{Command, Output, Stdio};

/// Runs the `btc` binary with `args`, feeding `stdin`, and collects its output.
pub fn btc(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_btc"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn btc");
    // A process that exits without reading its input closes the pipe: not an error here.
    let _ = child.stdin.take().expect("stdin").write_all(stdin);
    child.wait_with_output().expect("output")
}
