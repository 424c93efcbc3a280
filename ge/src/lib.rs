//! `bt-ge`: Cedrata-GE, grammatical evolution of behavior trees (paper Table 2), after
//! PonyGE2.
//!
//! A genome is a list of integer codons. [`Grammar`] is the `cedrata` rule of
//! `grammar/src/bt.pest`, read with pest_meta and precompiled into a flat table;
//! [`Grammar::map`] derives text from a genome (`codon mod choices`, leftmost first, no
//! wrapping); the text is parsed and checked by `bt-grammar` into the [`bt_grammar::Tree`]
//! that is simulated. [`run`] (or [`GeRun`] for step-by-step control and checkpoints) is
//! the generational loop: `uniform_tree` initialisation, truncation 50 %, one-point
//! crossover within the used codons, flip-per-codon mutation 0.01, population 100, 1 elite.
//!
//! Architecture invariants:
//! - GE derives from `bt.pest`; there is no second grammar. The tests map 100 000 random
//!   genomes and require every valid text to be accepted by the strict pest rule and by
//!   the checker, so the mapper cannot drift from the grammar.
//! - Invalid individuals (codons exhausted, more than 4 actions or 4 conditions) get the
//!   worst fitness, cost no simulation and never stop the run.
//! - A run is a pure function of its configuration, its seed and the evaluator's answers:
//!   all randomness comes from ChaCha8 streams seeded by the design seed, and evaluation
//!   is one batch per generation, so thread count cannot change the result.
//! - The budget (simulation runs) is never exceeded.

mod budget;
pub mod grammar;
pub mod mapper;
pub mod ops;
pub mod run;

pub use grammar::{CountLimit, Grammar, GrammarError};
pub use mapper::{Invalid, MapLimits, Mapped, Scratch};
pub use run::{
    run, Control, GeCheckpoint, GeConfig, GeError, GeResult, GeRun, GenerationReport, SeedSchedule,
};
