//! `bt-eval`: the one narrow door between the design methods and the simulator.
//!
//! irace, GP and GE see the world only through [`Evaluator`]: "evaluate these trees on these
//! seeds, give me their objectives". The same method therefore runs on a local rayon pool or
//! on a distributed backend, and tests can plug in a cheap synthetic objective.
//!
//! Architecture invariant: this crate knows nothing of the simulator; `btc` wires a
//! simulator-backed evaluator into it.

use bt_grammar::Tree;

/// One simulation run to make: a tree on a mission seed.
#[derive(Clone, Copy, Debug)]
pub struct Job<'a> {
    pub tree: &'a Tree,
    pub seed: u64,
}

/// Something that scores trees. Objectives are maximised (the mission's F).
///
/// One call evaluates a whole batch so that the implementation can run it in parallel; the
/// result must not depend on how it is parallelised (same jobs → same objectives).
pub trait Evaluator: Sync {
    fn evaluate(&self, jobs: &[Job<'_>]) -> Vec<f64>;
}
