//! irace
pub mod elimination;
pub mod expr;
mod model;
pub mod paramfile;
mod rng;
mod run;
pub mod scenario;
pub mod space;
pub mod stats;

pub use elimination::TestType;
pub use expr::{Expr, ExprError};
pub use run::{
    Assignment, ConfigLog, Elite, EliteLog, EvalError, Evaluator, Irace, IraceError, IterationLog,
    Job, NoObserver, Observer, Progress, RunLog, RunResult,
};
pub use scenario::Scenario;
pub use space::{Configuration, Domain, Parameter, ParameterSpace, SpaceError, Value};
