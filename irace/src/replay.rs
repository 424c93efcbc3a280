//! Resuming an interrupted run by replay.
//!
//! A run is a pure function of (space, scenario, seed, costs). So a run can
//! be checkpointed by saving only the costs it has received, and resumed by
//! running again from the start with an evaluator that answers known jobs
//! from the saved costs: the replay takes the same decisions, reaches the
//! point where the first run stopped, and carries on with real evaluations.
//! The resumed run ends exactly as an uninterrupted one would.
//!
//! [`Replay`] is that evaluator. Give it the saved [`Record`]s and a sink
//! that appends each new batch of records to the checkpoint (atomically:
//! write a temporary file, fsync, rename) — it is called after every race
//! step, before the costs reach the race.

use crate::run::{EvalError, Evaluator, Job};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::HashMap;

/// One evaluated job of a run: enough to replay it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The configuration's ID.
    pub config: u32,
    /// The instance-log entry.
    pub entry: usize,
    /// The entry's seed (checked on replay).
    pub seed: u64,
    /// The cost returned (`+∞` is written as the string `"Inf"`).
    #[serde(serialize_with = "ser_cost", deserialize_with = "de_cost")]
    pub cost: f64,
}

fn ser_cost<S: Serializer>(c: &f64, s: S) -> Result<S::Ok, S::Error> {
    if c.is_finite() {
        s.serialize_f64(*c)
    } else if *c > 0.0 {
        s.serialize_str("Inf")
    } else {
        s.serialize_str("-Inf")
    }
}

fn de_cost<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum C {
        N(f64),
        S(String),
    }
    match C::deserialize(d)? {
        C::N(v) => Ok(v),
        C::S(s) if s == "Inf" => Ok(f64::INFINITY),
        C::S(s) if s == "-Inf" => Ok(f64::NEG_INFINITY),
        C::S(s) => Err(serde::de::Error::custom(format!("invalid cost '{s}'"))),
    }
}

type Sink<'a> = Box<dyn FnMut(&[Record]) -> Result<(), EvalError> + 'a>;

/// An evaluator that answers jobs already in its records and forwards the
/// others, in one batch, to the inner evaluator.
pub struct Replay<'a, E> {
    inner: E,
    cache: HashMap<(u32, usize), (u64, f64)>,
    sink: Option<Sink<'a>>,
    replayed: usize,
}

impl<'a, E: Evaluator> Replay<'a, E> {
    /// Replays `records` (from a checkpoint; empty for a fresh run) and
    /// evaluates anything else with `inner`.
    pub fn new(inner: E, records: impl IntoIterator<Item = Record>) -> Replay<'a, E> {
        let cache = records
            .into_iter()
            .map(|r| ((r.config, r.entry), (r.seed, r.cost)))
            .collect();
        Replay {
            inner,
            cache,
            sink: None,
            replayed: 0,
        }
    }

    /// Calls `sink` with the new records of every batch (after the inner
    /// evaluator returns, before the race sees the costs). An error from
    /// the sink stops the run.
    pub fn with_sink(mut self, sink: impl FnMut(&[Record]) -> Result<(), EvalError> + 'a) -> Self {
        self.sink = Some(Box::new(sink));
        self
    }

    /// Number of jobs answered from the records so far.
    pub fn replayed(&self) -> usize {
        self.replayed
    }

    /// The inner evaluator.
    pub fn inner_mut(&mut self) -> &mut E {
        &mut self.inner
    }
}

impl<E: Evaluator> Evaluator for Replay<'_, E> {
    fn evaluate(&mut self, jobs: &[Job<'_>]) -> Result<Vec<f64>, EvalError> {
        let mut out = vec![f64::NAN; jobs.len()];
        let mut missing = Vec::new();
        for (k, j) in jobs.iter().enumerate() {
            match self.cache.get(&(j.configuration.id, j.entry)) {
                Some(&(seed, cost)) => {
                    if seed != j.seed {
                        return Err(EvalError(format!(
                            "the checkpoint does not match this run: entry {} has seed {} \
                             in the checkpoint and {} now (different seed or scenario?)",
                            j.entry, seed, j.seed
                        )));
                    }
                    out[k] = cost;
                    self.replayed += 1;
                }
                None => missing.push(k),
            }
        }
        if !missing.is_empty() {
            let batch: Vec<Job<'_>> = missing.iter().map(|&k| jobs[k]).collect();
            let costs = self.inner.evaluate(&batch)?;
            if costs.len() != batch.len() {
                return Err(EvalError(format!(
                    "the evaluator returned {} costs for {} jobs",
                    costs.len(),
                    batch.len()
                )));
            }
            let mut fresh = Vec::with_capacity(batch.len());
            for (&k, &c) in missing.iter().zip(&costs) {
                out[k] = c;
                let j = &jobs[k];
                self.cache
                    .insert((j.configuration.id, j.entry), (j.seed, c));
                fresh.push(Record {
                    config: j.configuration.id,
                    entry: j.entry,
                    seed: j.seed,
                    cost: c,
                });
            }
            if let Some(sink) = self.sink.as_mut() {
                sink(&fresh)?;
            }
        }
        Ok(out)
    }
}
