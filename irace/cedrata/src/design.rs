//! The irace design method: Iterated F-race over the Cedrata space ([`crate::space`])
//! inside a design session.
//!
//! irace minimises a cost: the cost of a job is minus its objective. irace's budget counts
//! experiments; each experiment is at most one simulation (a cache hit costs none), so the
//! simulations never exceed the session's budget.

use crate::encoding::{decode, decode_values, space, Assignment};
use bt_eval::session::DesignSession;
use bt_eval::{Elite, Evaluator, IterationEntry};
use bt_grammar::Tree;

/// What the method found: the best tree of the last iteration, its mean objective and the
/// number of instances (mission seeds) that mean is over.
#[derive(Clone, Debug)]
pub struct Designed {
    pub tree: Tree,
    pub mean: f64,
    pub instances: u64,
}

/// Why a design ended without a tree; each holds a message for the user.
#[derive(Clone, Debug, PartialEq)]
pub enum DesignError {
    /// The budget cannot pay for the iterations asked for: found before any run, a usage
    /// error (the CLI's exit 2).
    InsufficientBudget(String),
    /// The design failed while running: a batch refused by the budget, a checkpoint that
    /// cannot be written, an internal error.
    Failed(String),
}

impl std::fmt::Display for DesignError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DesignError::InsufficientBudget(m) | DesignError::Failed(m) => f.write_str(m),
        }
    }
}

/// Runs irace over the Cedrata space on `session` (its settings give the budget and the
/// seed); `iterations` overrides irace's `nbIterations`. `on_iteration` is called after
/// each iteration has been recorded (and checkpointed) by the session.
pub fn design<E: Evaluator>(
    session: &DesignSession<E>,
    iterations: Option<u32>,
    on_iteration: impl FnMut(&IterationEntry),
) -> Result<Designed, DesignError> {
    let failed = DesignError::Failed;
    let space = space();
    let settings = session.settings();
    let mut scenario = irace::Scenario::new(settings.budget);
    if let Some(n) = iterations {
        scenario.nb_iterations = n;
    }
    let mut evaluator = IraceEvaluator { session };
    let mut observer = IraceObserver {
        session,
        alive: 0,
        error: None,
        on_iteration,
    };
    let result = irace::Irace::new(space, &scenario).run_observed(
        settings.seed,
        &mut evaluator,
        &mut observer,
    );
    if let Some(e) = observer.error {
        return Err(failed(e));
    }
    let result = result.map_err(|e| match e {
        irace::IraceError::InsufficientBudget { .. } => {
            DesignError::InsufficientBudget(if iterations.is_none() {
                format!(
                    "irace: {e}; give a larger --budget or fewer --iterations (e.g. --iterations 2)"
                )
            } else {
                format!("irace: {e}; give a larger --budget or fewer --iterations")
            })
        }
        e => failed(format!("irace: {e}")),
    })?;
    let best = result
        .elites
        .first()
        .ok_or_else(|| failed("irace returned no elite".to_string()))?;
    let tree = decode_values(&best.configuration.values).map_err(|e| {
        failed(format!(
            "internal error: the best configuration does not decode: {e}"
        ))
    })?;
    Ok(Designed {
        tree,
        mean: -best.mean_cost,
        instances: best.instances as u64,
    })
}

/// The session's evaluator as irace's: decodes the race step's configurations and pays
/// for their runs through the session's budget.
struct IraceEvaluator<'a, E> {
    session: &'a DesignSession<E>,
}

impl<E: Evaluator> irace::Evaluator for IraceEvaluator<'_, E> {
    fn evaluate(&mut self, jobs: &[irace::Job<'_>]) -> Result<Vec<f64>, irace::EvalError> {
        let mut trees: Vec<Tree> = Vec::with_capacity(jobs.len());
        for j in jobs {
            let t = decode_values(&j.configuration.values).map_err(|e| {
                irace::EvalError(format!(
                    "configuration {} does not decode: {e}",
                    j.configuration.id
                ))
            })?;
            trees.push(t);
        }
        let eval_jobs: Vec<bt_eval::Job> = trees
            .iter()
            .zip(jobs)
            .map(|(tree, j)| bt_eval::Job { tree, seed: j.seed })
            .collect();
        let objectives = self
            .session
            .evaluator()
            .try_evaluate(&eval_jobs)
            .map_err(|e| irace::EvalError(e.to_string()))?;
        // A run that could not be made (-inf) becomes +inf: irace rejects it.
        Ok(objectives.into_iter().map(|o| -o).collect())
    }
}

/// Shows the race on the session's progress bar and records every iteration's elites.
struct IraceObserver<'a, E, F> {
    session: &'a DesignSession<E>,
    alive: usize,
    error: Option<String>,
    on_iteration: F,
}

impl<E: Evaluator, F: FnMut(&IterationEntry)> irace::Observer for IraceObserver<'_, E, F> {
    fn race_step(&mut self, p: &irace::Progress) {
        self.alive = p.alive;
        // The race's best mean so far is on few instances; show it for orientation.
        self.session
            .show_status(p.iteration as u64, p.alive as u64, Some(-p.best_mean));
    }

    fn iteration(&mut self, log: &irace::IterationLog) {
        if self.error.is_some() {
            return;
        }
        let elites = log
            .elites
            .iter()
            .map(|e| {
                let a: Assignment = e.values.0.iter().cloned().collect();
                Elite {
                    tree: decode(&a)
                        .map(|t| bt_grammar::print_one_line(&t))
                        .unwrap_or_else(|err| format!("<undecodable: {err}>")),
                    mean: -e.mean_cost,
                    instances: e.instances as u64,
                }
            })
            .collect();
        match self.session.record_iteration(self.alive as u64, elites) {
            Ok(entry) => (self.on_iteration)(&entry),
            Err(e) => self.error = Some(format!("cannot write the checkpoint: {e}")),
        }
    }
}
