//! `bt-compiler`: from checked trees to what runs.
//!
//! - [`diagnostics`]: renders the grammar's problems with codespan-reporting or as JSON;
//! - [`analysis`]: return sets of every node and the nodes that can never be ticked;
//! - [`lint`]: findings (`dead-node`, …) as diagnostics;
//! - [`prune`]: removes never-ticked nodes without changing any run;
//! - [`jit`]: compiles a tree into a native tick function with cranelift;
//! - [`automode`], [`btcpp`]: the AutoMoDe command-line format and BehaviorTree.CPP XML.

pub mod analysis;
pub mod automode;
pub mod btcpp;
pub mod diagnostics;
pub mod jit;
pub mod lint;
pub mod prune;
