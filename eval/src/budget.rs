//! Paying for a generation's simulations out of the evaluator's budget (the shared
//! generational run of GP and GE, [`crate::generational`]).
//!
//! The budget belongs to the evaluator: one that keeps a budget of simulations
//! (`remaining()` is `Some`; bt-eval's cache counts the simulations it actually runs, so a
//! cache hit is free) refuses a batch that does not fit, and one without a budget never
//! refuses. The run keeps no budget of its own. A batch that does not fit is cut to the
//! trees that surely fit (every run assumed a miss), in the order given, and the run ends, so
//! the budget is never exceeded.

use crate::{Evaluator, Job};
use bt_grammar::Tree;

/// Evaluates `trees[..k]` on every seed, for the largest `k` the evaluator's budget allows
/// (all of them when it fits, or when the evaluator keeps no budget). Returns the
/// objectives, tree-major, and `k`.
pub fn pay(ev: &dyn Evaluator, trees: &[&Tree], seeds: &[u64]) -> (Vec<f64>, usize) {
    let s = seeds.len().max(1);
    let jobs = |k: usize| -> Vec<Job<'_>> {
        trees[..k]
            .iter()
            .flat_map(|&tree| seeds.iter().map(move |&seed| Job { tree, seed }))
            .collect()
    };
    if trees.is_empty() || seeds.is_empty() {
        return (Vec::new(), 0);
    }
    match ev.remaining() {
        None => (ev.evaluate(&jobs(trees.len())), trees.len()),
        Some(_) => match ev.try_evaluate(&jobs(trees.len())) {
            Ok(o) => (o, trees.len()),
            Err(over) => {
                let k = trees.len().min((over.remaining / s as u64) as usize);
                if k == 0 {
                    return (Vec::new(), 0);
                }
                match ev.try_evaluate(&jobs(k)) {
                    Ok(o) => (o, k),
                    Err(_) => (Vec::new(), 0),
                }
            }
        },
    }
}

/// Whether the evaluator's budget can still pay for an evaluation on `seeds` seeds (always,
/// when it keeps none).
pub fn can_pay(ev: &dyn Evaluator, seeds: usize) -> bool {
    ev.remaining().is_none_or(|r| r >= seeds as u64)
}

/// The mean of a tree's objectives; NaN objectives or a short answer give the worst
/// fitness, so a misbehaving evaluator cannot crash or stall the run.
pub fn mean_objective(objs: Option<&[f64]>) -> f64 {
    match objs {
        Some(o) if !o.is_empty() && o.iter().all(|v| !v.is_nan()) => {
            o.iter().sum::<f64>() / o.len() as f64
        }
        _ => f64::NEG_INFINITY,
    }
}

/// JSON has no infinity: the worst fitness is written `null` and read back as −∞.
pub mod fitness_serde {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() { Some(*v) } else { None }.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NEG_INFINITY))
    }
}

/// [`fitness_serde`] for a list of (key, fitness) pairs.
pub mod pairs_serde {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<K: Serialize, S: Serializer>(v: &[(K, f64)], s: S) -> Result<S::Ok, S::Error> {
        let out: Vec<(&K, Option<f64>)> = v
            .iter()
            .map(|(k, f)| (k, if f.is_finite() { Some(*f) } else { None }))
            .collect();
        out.serialize(s)
    }

    pub fn deserialize<'de, K: Deserialize<'de>, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<(K, f64)>, D::Error> {
        let v = Vec::<(K, Option<f64>)>::deserialize(d)?;
        Ok(v.into_iter()
            .map(|(k, f)| (k, f.unwrap_or(f64::NEG_INFINITY)))
            .collect())
    }
}
