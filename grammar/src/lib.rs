//! `bt-grammar`: the `.bt` language of btc.
//!
//! One pest grammar (`bt.pest`) is the single source of truth for the syntax. This crate
//! owns it, the syntax tree with spans ([`ast`]), the checked tree ([`tree`]), the module
//! catalogue ([`catalogue`]), the checker ([`check`]) and the canonical printer
//! ([`printer`]).
//!
//! Architecture invariant: this crate does no I/O and knows nothing of robots, terminals
//! or simulation; problems are plain data ([`problem::Problem`]) that callers render.

pub mod ast;
pub mod catalogue;
pub mod check;
pub mod parser;
pub mod printer;
pub mod problem;
pub mod tree;

pub use catalogue::{LeafKind, ModuleId, ParamType, ReturnSet, Signal, Value, CATALOGUE};
pub use check::{check, parse_and_check};
pub use parser::{parse, parse_strict};
pub use printer::{print, print_one_line};
pub use problem::{Problem, Severity};
pub use tree::{ControlKind, Leaf, Node, NodeKind, Span, Tree};

/// The text of `bt.pest`, for GE (which reads it with pest_meta) and `btc grammar`.
pub const GRAMMAR: &str = include_str!("bt.pest");
