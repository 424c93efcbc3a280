//! `bt-eval`: the one narrow door between the design methods and the simulator, and the
//! machinery every design run shares.
//!
//! irace, GP and GE see the world only through [`Evaluator`]: "evaluate these trees on these
//! seeds, give me their objectives". The same method therefore runs on a local rayon pool or
//! on a distributed backend, and tests can plug in a cheap synthetic objective.
//!
//! What lives here:
//! - [`Evaluator`] and [`Job`], the contract;
//! - [`cache::CachedEvaluator`], the evaluation cache keyed by (canonical pruned tree, seed)
//!   that also keeps the budget of simulation runs;
//! - [`log::DesignLog`] and [`checkpoint::Checkpoint`], the JSON log of a design run and the
//!   state that lets a killed run resume;
//! - [`progress::Progress`], the terminal progress bar;
//! - [`session::DesignSession`], which ties the four together for `btc design`;
//! - [`generational`], the generational run GP and GE share (evaluate, select, breed, log,
//!   checkpoint, stop on the evaluator's budget): a method supplies its genome, operators
//!   and decoding as a [`generational::Method`];
//! - [`contract`], the tests every generational design method (GP, GE) instantiates.
//!
//! Architecture invariants:
//! - Design methods see the world only through [`Evaluator`]. This crate knows nothing of
//!   the simulator; `btc` wires a simulator-backed evaluator into it, and the pruning
//!   function of `bt-compiler` into the cache (as a closure, so `eval` does not depend on the
//!   compiler).
//! - The budget counts simulations run, not evaluations requested: a cache hit is free, a
//!   batch that would need more simulations than remain is refused whole
//!   ([`OverBudget`]), so a budget is never exceeded.
//! - Resume = uninterrupted: a resumed run replays the deterministic method from its seed;
//!   every evaluation finished before the interruption is a cache hit on the checkpointed
//!   cache *and is charged to the budget as it was the first time*, so the resumed run makes
//!   the same decisions, spends the same budget and ends with the same log and tree.
//! - Same jobs → same objectives, whatever the number of threads; the cache never changes
//!   a value, only whether it is simulated again.

pub mod budget;
pub mod cache;
pub mod checkpoint;
pub mod contract;
pub mod cpu_time;
pub mod generational;
pub mod log;
pub mod progress;
pub mod session;

use bt_grammar::Tree;

pub use cache::{CacheEntry, CacheStats, CachedEvaluator};
pub use log::{DesignLog, DesignSettings, Elite, IterationEntry};

/// One simulation run to make: a tree on a mission seed.
#[derive(Clone, Copy, Debug)]
pub struct Job<'a> {
    pub tree: &'a Tree,
    pub seed: u64,
}

/// A batch needs more simulation runs than the budget has left. Nothing of the batch was
/// simulated, so the caller can stop cleanly with what it has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OverBudget {
    /// Simulation runs the batch needs (cache misses).
    pub needed: u64,
    /// Simulation runs the budget still allows.
    pub remaining: u64,
}

impl std::fmt::Display for OverBudget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the batch needs {} simulation runs but only {} remain in the budget",
            self.needed, self.remaining
        )
    }
}

impl std::error::Error for OverBudget {}

/// Something that scores trees. Objectives are maximised (the mission's F).
///
/// One call evaluates a whole batch so that the implementation can run it in parallel; the
/// result must not depend on how it is parallelised (same jobs → same objectives).
///
/// Budget-aware callers use [`Evaluator::try_evaluate`] and [`Evaluator::remaining`]; a plain
/// evaluator has no budget and never refuses.
pub trait Evaluator: Sync {
    /// Objectives of the jobs, in job order.
    fn evaluate(&self, jobs: &[Job<'_>]) -> Vec<f64>;

    /// Like [`Evaluator::evaluate`], but refuses (simulating nothing) a batch that would
    /// exceed the budget of simulation runs.
    fn try_evaluate(&self, jobs: &[Job<'_>]) -> Result<Vec<f64>, OverBudget> {
        Ok(self.evaluate(jobs))
    }

    /// Simulation runs the budget still allows; `None` when there is no budget.
    fn remaining(&self) -> Option<u64> {
        None
    }
}

impl<E: Evaluator + ?Sized> Evaluator for &E {
    fn evaluate(&self, jobs: &[Job<'_>]) -> Vec<f64> {
        (**self).evaluate(jobs)
    }
    fn try_evaluate(&self, jobs: &[Job<'_>]) -> Result<Vec<f64>, OverBudget> {
        (**self).try_evaluate(jobs)
    }
    fn remaining(&self) -> Option<u64> {
        (**self).remaining()
    }
}

/// An evaluator from a per-job function, for tests and synthetic objectives. It evaluates
/// the batch sequentially.
pub struct FnEvaluator<F>(pub F);

impl<F: Fn(&Tree, u64) -> f64 + Sync> Evaluator for FnEvaluator<F> {
    fn evaluate(&self, jobs: &[Job<'_>]) -> Vec<f64> {
        jobs.iter().map(|j| (self.0)(j.tree, j.seed)).collect()
    }
}

/// An evaluator from a per-job function, run in parallel over the batch with rayon. The
/// objectives come back in job order and, the function being pure, are the same bits
/// whatever the number of threads. `btc` makes its simulator-backed evaluator this way.
pub struct ParEvaluator<F>(pub F);

impl<F: Fn(&Tree, u64) -> f64 + Sync + Send> Evaluator for ParEvaluator<F> {
    fn evaluate(&self, jobs: &[Job<'_>]) -> Vec<f64> {
        use rayon::prelude::*;
        jobs.par_iter().map(|j| (self.0)(j.tree, j.seed)).collect()
    }
}

/// The mean of a slice (0 for an empty one, so an unevaluated tree never looks good by NaN).
pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        0.0
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}
