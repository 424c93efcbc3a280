//! # irace: Iterated F-race
//!
//! A re-implementation of the R package **irace 3.5** (López-Ibáñez et al.,
//! "The irace package: Iterated racing for automatic algorithm
//! configuration", 2016): given a parameter space, a budget of target runs
//! and an evaluator, it searches for the configuration of lowest expected
//! **cost** (irace minimises; negate an objective you want to maximise).
//! The algorithm follows `shared/reference/irace-spec.md`, and irace 3.5's
//! R code where the spec leaves something open.
//!
//! ## How it works
//!
//! A run is a sequence of iterations. Iteration 1 samples configurations
//! uniformly; later ones sample new configurations around the elites (a
//! probabilistic model per elite: categorical probability vectors pushed
//! towards the elite's values, truncated normals around its numerical values
//! whose sd shrinks every iteration, soft restarts when the configurations
//! converge). Each iteration *races* its configurations: all are run on the
//! same instance-log entries (instance + seed) one entry at a time, and after
//! `first_test` entries (then every `each_test`) a statistical test (Friedman
//! with Conover's post-hoc, Wilcoxon for two, or paired t-tests) eliminates
//! those significantly worse than the best. Races are elitist: elites keep
//! their earlier results, start on a new entry, and cannot be eliminated
//! before the newcomers have caught up with them. The survivors become the
//! next elites. The budget is split over iterations as irace does.
//!
//! ## Using it
//!
//! 1. Build a [`ParameterSpace`]: programmatically with [`Parameter`]
//!    constructors and conditions ([`Parameter::when`] with R text, or
//!    [`Parameter::condition`] with an [`Expr`] tree), or by reading an irace
//!    parameter file ([`ParameterSpace::parse`]; [`ParameterSpace::to_irace_string`]
//!    writes one).
//! 2. Fill a [`Scenario`] (budget, number of instances, test type, …; the
//!    defaults are irace's).
//! 3. Implement [`Evaluator`]: one call receives a whole race step, every
//!    [`Job`] (configuration, instance, seed) that needs a cost, so it can
//!    run them in parallel or on a cluster.
//! 4. [`Irace::run`] (or [`Irace::run_observed`] for progress reports)
//!    returns the final elites, best first, and a serialisable [`RunLog`]
//!    with every iteration's elites (mean cost, number of instances),
//!    sampled configurations and experiments used.
//!
//! ```
//! use irace::{Irace, Job, Parameter, ParameterSpace, Scenario};
//!
//! let space = ParameterSpace::new(vec![
//!     Parameter::categorical("algo", "--algo ", &["a", "b"]),
//!     Parameter::real("x", "--x ", -5.0, 5.0),
//!     Parameter::integer("n", "--n ", 1, 50).when(r#"algo == "b""#).unwrap(),
//! ], vec![]).unwrap();
//! let mut evaluator = |jobs: &[Job]| -> Vec<f64> {
//!     jobs.iter().map(|job| {
//!         let c = job.configuration;
//!         let x = c.real(&space, "x").unwrap();
//!         match c.int(&space, "n") {
//!             Some(n) => (x - 1.0).powi(2) + (n as f64 - 7.0).abs() / 10.0,
//!             None => 1.0 + x * x,
//!         }
//!     }).collect()
//! };
//! let scenario = Scenario { instances: 10, ..Scenario::new(1000) };
//! let result = Irace::new(&space, &scenario).run(1, &mut evaluator).unwrap();
//! assert_eq!(result.best().cat(&space, "algo"), Some("b"));
//! println!("{}", space.command_line(&result.best().values).join(" "));
//! ```
//!
//! ## Invariants
//!
//! - **Knows nothing of robots.** This crate is a generic tuner: parameters,
//!   configurations, costs. Encodings of behaviour trees into parameters and
//!   the simulator live elsewhere and use only the public API.
//! - **A run is a pure function of (space, scenario, seed, costs).** All
//!   randomness comes from one ChaCha8 stream seeded by the run's seed, with
//!   our own transformations (no dependence on `rand`'s distribution
//!   algorithms), and nothing depends on how the evaluator schedules a
//!   batch: same seed and same costs → identical log, whatever the thread
//!   count. This is also what makes [`replay`] checkpoints work.
//! - **The budget is never exceeded**: a run uses at most
//!   `scenario.max_experiments` evaluations.
//! - **Elimination decisions are irace's**: the tests reproduce irace 3.5's
//!   decisions and p-values on its own 240 test vectors
//!   (`tests/elim_vectors.rs`).
//! - **Errors are values.** Malformed parameter files and expressions give
//!   [`SpaceError`] / [`ExprError`] with positions; a failing evaluator or
//!   an impossible sampling constraint give [`IraceError`]. Nothing panics on
//!   user input.
//!
//! ## Differences from R irace 3.5
//!
//! R's random streams are not reproduced, so runs agree with R
//! statistically, not run by run. Not implemented: `maxTime` mode,
//! capping, dependent domains, post-selection (off by default in 3.5
//! anyway), repair functions, testing. Where irace 3.5 has an apparent slip, we
//! follow the spec's intent and say so in the code: without
//! `sampleInstances`, the elitist race's past instances are `1..next-1`
//! (3.5 repeats entry `next`); log-scale back-transforms are clamped to the
//! domain (as 4.x does) instead of failing an assertion. Strings are
//! compared bytewise in conditions (R uses the locale's collation).
//!
//! ## Command-line plumbing
//!
//! For `btc irace`, a drop-in for R irace's command line: [`scenario_file`]
//! reads scenario files and resolves irace's options into a [`Setup`]
//! (paths in a scenario file are relative to its directory, as in irace);
//! [`TargetRunner`] is an [`Evaluator`] that runs an external target runner
//! with irace's protocol, several at once, costs in job order; and
//! [`random_search()`] is the baseline irace is compared with (same budget,
//! same evaluator).

pub mod elimination;
pub mod expr;
mod model;
pub mod paramfile;
pub mod random_search;
pub mod replay;
mod rng;
mod run;
pub mod scenario;
pub mod scenario_file;
pub mod space;
pub mod stats;
pub mod target_runner;

pub use elimination::TestType;
pub use expr::{Expr, ExprError};
pub use random_search::random_search;
pub use replay::{Record, Replay};
pub use run::{
    Assignment, ConfigLog, Elite, EliteLog, EvalError, Evaluator, Irace, IraceError, IterationLog,
    Job, NoObserver, Observer, Progress, RunLog, RunResult,
};
pub use scenario::Scenario;
pub use scenario_file::{OptionError, Options, Setup};
pub use space::{Configuration, Domain, Parameter, ParameterSpace, SpaceError, Value};
pub use target_runner::TargetRunner;
