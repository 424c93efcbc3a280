//! `bt-cedrata`: Cedrata, the irace design method of btc (beside Cedrata-GP, `bt-gp`, and
//! Cedrata-GE, `bt-ge`).
//!
//! - [`encoding`]: the Cedrata encoding, a conditional [`irace::ParameterSpace`] built
//!   directly with `irace`'s constructors, whose every configuration decodes into a valid
//!   Cedrata tree and into which every Cedrata tree encodes; its parameter file
//!   ([`parameter_file`]) for R irace and `btc design --emit-parameters`; the target
//!   runner's command line ([`decode_args`], [`encode_args`]).
//! - [`design()`]: irace over that space inside a [`bt_eval::session::DesignSession`]:
//!   the session's evaluator behind an [`irace::Evaluator`], and an [`irace::Observer`]
//!   that records every iteration's elites in the session's log and checkpoint.
//!
//! Invariants: the crate sees the world only through [`bt_eval::Evaluator`] (it knows
//! nothing of the simulator); the space is one value ([`space`]), the one the parameter
//! file is written from and the one [`irace::ParameterSpace::parse`] reads that file back
//! to (tested); decoding repairs nothing on a valid tree, so tree → configuration → tree is
//! the identity.

pub mod design;
pub mod encoding;

pub use design::{design, DesignError, Designed};
pub use encoding::{
    decode, decode_args, decode_values, encode, encode_args, parameter_file, random_tree,
    random_trees, sample, space, to_args, to_values, Assignment, DecodeError, EncodeError,
};
