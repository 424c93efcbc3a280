//! `bt-ge`: Cedrata-GE, grammatical evolution of behavior trees (paper Table 2), after
//! PonyGE2.
//!
//! A genome is a list of integer codons. [`Grammar`] is the `cedrata` rule of
//! `grammar/src/bt.pest`, read with pest_meta and precompiled into a flat table;
//! [`Grammar::map`] derives text from a genome (`codon mod choices`, leftmost first, no
//! wrapping); the text is parsed and checked by `bt-grammar` into the [`bt_grammar::Tree`]
//! that is simulated. [`Ge`] is the method the shared generational run of
//! `bt_eval::generational` drives (`bt_eval::generational::run::<Ge>`, or [`GeRun`] for step-by-step control and
//! checkpoints): `uniform_tree` initialisation, truncation 50 %, one-point crossover within
//! the used codons, flip-per-codon mutation 0.01, population 100, 1 elite.
//!
//! Decisions (documented where PonyGE2 and the paper leave room):
//! - codons are drawn in `0..=1000` (PonyGE2's `CODON_SIZE` is inclusive); no wrapping;
//!   unit rules read a codon; `variable_onepoint` (PonyGE2's default); no genome-length
//!   cap unless [`GeConfig::max_genome_length`] is set;
//! - invalid parents are left out of truncation (PonyGE2 raises an exception when one
//!   reaches crossover); `uniform_tree` re-draws derivations over the leaf limits;
//! - fitness is the mean of 10 mission seeds, fresh each generation and shared by its
//!   individuals; elites keep their fitness ([`SeedSchedule`]);
//! - the budget is the evaluator's (a generation asks for distinct valid trees × seeds
//!   runs; bt-eval's cache charges only those it simulates);
//! - the mapping writes one space between the tokens of normal pest rules; the text is
//!   parsed and checked once per distinct phenotype (memoised), so the hot mapping loop
//!   needs no `parse_strict`: the tests prove it equivalent on 100 000 genomes.
//!
//! The grammar's choice structure sets the distribution of parameter values: with
//! `real_0_1 = "1.00" | "0." d d`, half the derived `beta`s are 1.00 (`cargo run -p bt-ge
//! --example derive` prints the shares).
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

pub mod grammar;
pub mod mapper;
pub mod ops;
pub mod run;
mod segment;

pub use grammar::{CountLimit, Grammar, GrammarError};
pub use mapper::{Invalid, MapLimits, Mapped, Scratch};
pub use run::{
    Control, Ge, GeCheckpoint, GeConfig, GeCounts, GeResult, GeRun, GenerationReport,
    InvalidCounts, RunError, SeedSchedule,
};
