//! `bt-gp`: Cedrata-GP, genetic programming on behavior trees (paper Table 2), after the
//! DEAP setup of the paper.
//!
//! Individuals are compact genomes ([`Genome`]): a tree's nodes in prefix order, held
//! inline (at most 13 nodes of at most 3 parameters), so that a clone is a memcpy and
//! crossover and mutation are slice splices (a `bt_grammar::Tree` costs about twenty
//! allocations per clone). Trees are built only at the boundary: the distinct trees sent
//! to the evaluator, the result, and checkpoints (canonical texts). [`gen`] draws
//! half-and-half trees, [`ops`] holds one-point crossover and the uniform, shrink,
//! node-replacement and ephemeral mutations, and [`Gp`] is the method the shared
//! generational run of `bt_eval::generational` drives (`bt_eval::generational::run::<Gp>`, or [`GpRun`] for
//! step-by-step control and checkpoints): elitist, tournament of 3, crossover 0.8, mutation
//! chain 0.05/0.1/0.5/0.5, population 25, 3 elites.
//!
//! Decisions (documented where DEAP and the paper leave room): heights 1–2 (DEAP's
//! convention, root depth 0: Cedrata's three levels); grow trees put a control node at
//! level 2 with probability ½; a leaf is an action or a condition ½–½, then a module
//! uniform in its kind (GE's grammar does the same); the four mutations are applied
//! independently in DEAP's order uniform → shrink → node replacement → ephemeral;
//! crossover draws uniformly among the valid (point, point) pairs; offspring identical to
//! their parent keep its fitness; fitness is the mean of 10 mission seeds, fresh each
//! generation ([`SeedSchedule`]); the budget is the evaluator's (a generation asks for
//! distinct changed trees × seeds runs; bt-eval's cache charges only those it simulates).
//!
//! Architecture invariants:
//! - Operators keep trees Cedrata-valid by construction: typed by level (root control
//!   node, at most 3 levels, 1–3 children, level-3 nodes leaves), at most 4 actions and 4
//!   conditions, parameters in their catalogue domains, `nmin <= nmax`. Nothing is
//!   repaired, rejected or retried; the tests apply each operator 100 000 times and check
//!   every result with [`Genome::validate`] (prefix layout and padding, then
//!   [`shape::validate`] on the tree) and, on a sample, with `bt_grammar::parse_and_check`
//!   on the printed text.
//! - A genome is its tree: `Genome::from_tree` and `Genome::to_tree` round-trip, genome
//!   equality is `Tree::same`, and `Genome::write_one_line` writes exactly
//!   `bt_grammar::print_one_line`'s text (tested), so checkpoints, logs and the memo hold
//!   the same texts as when individuals were trees.
//! - The operators and generators make the same random draws in the same order as the
//!   tree-based ones did: `tests/same_draws.rs` holds digests of whole runs and of each
//!   operator's results recorded before the genome.
//! - Parameters are drawn from the catalogue's domains (`bt_grammar::catalogue`), never
//!   from a list written here.
//! - A run is a pure function of its configuration, its seed and the evaluator's answers:
//!   all randomness comes from ChaCha8 streams seeded by the design seed, and evaluation
//!   is one batch per generation, so thread count cannot change the result.
//! - The budget (simulation runs) is never exceeded.

pub mod gen;
pub mod genome;
pub mod ops;
pub mod run;
pub mod shape;

pub use gen::TreeShape;
pub use genome::Genome;
pub use ops::MutationRates;
pub use run::{
    Control, GenerationReport, Gp, GpCheckpoint, GpConfig, GpCounts, GpResult, GpRun, RunError,
    SeedSchedule,
};
pub use shape::validate;
