//! The evaluation cache: a tree is simulated at most once per seed.
//!
//! The key is (canonical one-line text of the *pruned* tree, seed). Pruning never changes a
//! run, so two trees that differ only in never-ticked nodes are one key, and so are an elite
//! and its re-evaluation on a seed it has already seen. Only misses reach the inner
//! evaluator, and they reach it as one batch (deduplicated), so it can still run them in
//! parallel.
//!
//! The cache also keeps the budget, because only it knows how many simulations a batch
//! really costs: a batch whose misses exceed what remains is refused whole.
//!
//! Determinism: a call holds the cache's lock from lookup to insertion, so concurrent callers
//! are serialised batch by batch (the parallelism is inside a batch, in the inner
//! evaluator). With one caller — as in every design method — the hits, misses and counts are a
//! function of the sequence of batches alone.

use crate::{Evaluator, Job, OverBudget};
use bt_grammar::{print_one_line, Tree};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::Mutex;

/// The function that removes never-ticked nodes (`bt_compiler::prune` in `btc`), passed in
/// so that this crate does not depend on the compiler.
pub type Pruner = dyn Fn(&Tree) -> Tree + Send + Sync;

/// Called after every batch with the entries it added (in job order; the checkpoint
/// journal) and the counts so far (the progress bar).
pub type EntrySink = dyn Fn(&[CacheEntry], &CacheStats) + Send + Sync;

/// One cached simulation: the canonical pruned tree text, the seed and the objective.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CacheEntry {
    pub tree: String,
    pub seed: u64,
    pub objective: f64,
}

/// What the cache has seen. `simulations_run` is the budget's unit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CacheStats {
    /// Jobs asked for, hits and misses alike.
    pub evaluations_requested: u64,
    /// Simulation runs charged to the budget: fresh ones plus those replayed from a
    /// checkpoint (which the interrupted run had paid for).
    pub simulations_run: u64,
    /// Of `simulations_run`, those answered from a checkpoint instead of simulated again.
    pub replayed: u64,
    /// Jobs in batches refused because they would have exceeded the budget.
    pub refused: u64,
}

impl CacheStats {
    /// Simulations this process actually made.
    pub fn fresh_simulations(&self) -> u64 {
        self.simulations_run - self.replayed
    }
    /// Evaluations answered without a simulation being charged.
    pub fn saved(&self) -> u64 {
        self.evaluations_requested
            .saturating_sub(self.simulations_run + self.refused)
    }
}

struct Slot {
    objective: f64,
    /// Loaded from a checkpoint and not yet asked for: the first hit is charged to the
    /// budget, as the simulation was in the interrupted run.
    unclaimed: bool,
}

#[derive(Default)]
struct State {
    map: HashMap<(String, u64), Slot>,
    stats: CacheStats,
}

/// An [`Evaluator`] that simulates each (pruned tree, seed) once and keeps the budget.
pub struct CachedEvaluator<E> {
    inner: E,
    prune: Box<Pruner>,
    budget: Option<u64>,
    state: Mutex<State>,
    sink: Option<Box<EntrySink>>,
}

impl<E: Evaluator> CachedEvaluator<E> {
    /// A cache over `inner` with no pruning (the key is the canonical text) and no budget.
    pub fn new(inner: E) -> CachedEvaluator<E> {
        CachedEvaluator {
            inner,
            prune: Box::new(|t: &Tree| t.clone()),
            budget: None,
            state: Mutex::new(State::default()),
            sink: None,
        }
    }

    /// Uses `prune` to canonicalise trees before keying and simulating them.
    pub fn with_pruner(mut self, prune: impl Fn(&Tree) -> Tree + Send + Sync + 'static) -> Self {
        self.prune = Box::new(prune);
        self
    }

    /// Limits the simulation runs to `budget`.
    pub fn with_budget(mut self, budget: u64) -> Self {
        self.budget = Some(budget);
        self
    }

    /// Calls `sink` after every batch that was not refused (see [`EntrySink`]).
    pub fn with_sink(
        mut self,
        sink: impl Fn(&[CacheEntry], &CacheStats) + Send + Sync + 'static,
    ) -> Self {
        self.sink = Some(Box::new(sink));
        self
    }

    /// Loads entries from a checkpoint. Each is charged to the budget the first time it is
    /// asked for, so a resumed run spends its budget exactly as the interrupted one did.
    pub fn preload(&self, entries: impl IntoIterator<Item = CacheEntry>) {
        let mut st = self.lock();
        for e in entries {
            st.map.entry((e.tree, e.seed)).or_insert(Slot {
                objective: e.objective,
                unclaimed: true,
            });
        }
    }

    /// The counts so far.
    pub fn stats(&self) -> CacheStats {
        self.lock().stats
    }

    /// The budget, if any.
    pub fn budget(&self) -> Option<u64> {
        self.budget
    }

    /// Number of distinct (tree, seed) pairs known.
    pub fn len(&self) -> usize {
        self.lock().map.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The key of a tree: its pruned canonical one-line text.
    pub fn key(&self, tree: &Tree) -> String {
        print_one_line(&(self.prune)(tree))
    }

    /// The inner evaluator.
    pub fn inner(&self) -> &E {
        &self.inner
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        // A panic inside the inner evaluator poisons the lock; the map is still consistent
        // (it is only written after a batch completes), so keep using it.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn run(&self, jobs: &[Job<'_>]) -> Result<Vec<f64>, OverBudget> {
        let mut st = self.lock();
        st.stats.evaluations_requested += jobs.len() as u64;
        // Classify every job: a known key, or a miss to simulate (deduplicated in the batch).
        enum Answer {
            Known(usize),
            Miss(usize),
        }
        let mut keys: Vec<(String, u64)> = Vec::with_capacity(jobs.len());
        let mut answers = Vec::with_capacity(jobs.len());
        let mut miss_index: HashMap<(String, u64), usize> = HashMap::new();
        let mut miss_trees: Vec<(Tree, u64)> = Vec::new();
        let mut claims: Vec<(String, u64)> = Vec::new();
        for job in jobs {
            let pruned = (self.prune)(job.tree);
            let key = (print_one_line(&pruned), job.seed);
            match st.map.get(&key) {
                Some(slot) => {
                    if slot.unclaimed && !claims.contains(&key) {
                        claims.push(key.clone());
                    }
                    answers.push(Answer::Known(keys.len()));
                }
                None => {
                    let i = match miss_index.get(&key) {
                        Some(&i) => i,
                        None => {
                            miss_trees.push((pruned, job.seed));
                            miss_index.insert(key.clone(), miss_trees.len() - 1);
                            miss_trees.len() - 1
                        }
                    };
                    answers.push(Answer::Miss(i));
                }
            }
            keys.push(key);
        }
        let cost = (miss_trees.len() + claims.len()) as u64;
        if let Some(budget) = self.budget {
            let remaining = budget.saturating_sub(st.stats.simulations_run);
            if cost > remaining {
                st.stats.refused += jobs.len() as u64;
                return Err(OverBudget {
                    needed: cost,
                    remaining,
                });
            }
        }
        let miss_jobs: Vec<Job<'_>> = miss_trees
            .iter()
            .map(|(tree, seed)| Job { tree, seed: *seed })
            .collect();
        let fresh = if miss_jobs.is_empty() {
            Vec::new()
        } else {
            self.inner.evaluate(&miss_jobs)
        };
        assert_eq!(
            fresh.len(),
            miss_jobs.len(),
            "an Evaluator must return one objective per job"
        );
        for key in &claims {
            if let Some(slot) = st.map.get_mut(key) {
                slot.unclaimed = false;
            }
        }
        st.stats.replayed += claims.len() as u64;
        st.stats.simulations_run += cost;
        let mut new_entries = Vec::with_capacity(fresh.len());
        let mut fresh_keys: Vec<Option<(String, u64)>> = vec![None; fresh.len()];
        for (key, &i) in &miss_index {
            fresh_keys[i] = Some(key.clone());
        }
        for (i, key) in fresh_keys.into_iter().enumerate() {
            if let Some(key) = key {
                new_entries.push(CacheEntry {
                    tree: key.0.clone(),
                    seed: key.1,
                    objective: fresh[i],
                });
                st.map.insert(
                    key,
                    Slot {
                        objective: fresh[i],
                        unclaimed: false,
                    },
                );
            }
        }
        let out = answers
            .iter()
            .map(|a| match *a {
                Answer::Known(k) => st.map.get(&keys[k]).map_or(f64::NAN, |s| s.objective),
                Answer::Miss(i) => fresh[i],
            })
            .collect();
        if let Some(sink) = &self.sink {
            sink(&new_entries, &st.stats);
        }
        Ok(out)
    }
}

impl<E: Evaluator> Evaluator for CachedEvaluator<E> {
    /// Evaluates through the cache. A batch over budget is refused: its jobs get
    /// `f64::NEG_INFINITY` (the worst objective) and are counted in
    /// [`CacheStats::refused`]. Budget-aware methods call [`Evaluator::try_evaluate`].
    fn evaluate(&self, jobs: &[Job<'_>]) -> Vec<f64> {
        self.run(jobs)
            .unwrap_or_else(|_| vec![f64::NEG_INFINITY; jobs.len()])
    }

    fn try_evaluate(&self, jobs: &[Job<'_>]) -> Result<Vec<f64>, OverBudget> {
        self.run(jobs)
    }

    fn remaining(&self) -> Option<u64> {
        self.budget
            .map(|b| b.saturating_sub(self.lock().stats.simulations_run))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FnEvaluator;
    use bt_grammar::parse_and_check;
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::sync::Arc;

    fn tree(src: &str) -> Tree {
        parse_and_check(src).expect("test tree is valid")
    }

    /// A synthetic objective that counts its calls.
    fn counting() -> (Arc<AtomicU64>, impl Evaluator) {
        let calls = Arc::new(AtomicU64::new(0));
        let c = calls.clone();
        let ev = FnEvaluator(move |t: &Tree, seed: u64| {
            c.fetch_add(1, Ordering::SeqCst);
            (print_one_line(t).len() as u64 * 1000 + seed) as f64
        });
        (calls, ev)
    }

    /// Test pruner: drops every child after an `exploration` (which always runs), as the
    /// real pruner would.
    fn drop_after_exploration(t: &Tree) -> Tree {
        use bt_grammar::{ModuleId, Node, NodeKind};
        fn walk(n: &Node) -> Node {
            match &n.kind {
                NodeKind::Leaf(_) => n.without_spans(),
                NodeKind::Control { kind, children } => {
                    let mut kept = Vec::new();
                    for c in children {
                        kept.push(walk(c));
                        if c.as_leaf().map(|l| l.module) == Some(ModuleId::Exploration) {
                            break;
                        }
                    }
                    Node::control(*kind, kept)
                }
            }
        }
        Tree::new(walk(&t.root))
    }

    #[test]
    fn same_tree_twice_is_one_simulation() {
        let (calls, ev) = counting();
        let cache = CachedEvaluator::new(ev);
        let t = tree("sequence { exploration(tau = 5) }");
        let a = cache.evaluate(&[Job { tree: &t, seed: 7 }]);
        let b = cache.evaluate(&[Job { tree: &t, seed: 7 }, Job { tree: &t, seed: 7 }]);
        assert_eq!(calls.load(Ordering::SeqCst), 1);
        assert_eq!(a[0], b[0]);
        assert_eq!(b[0], b[1]);
        let s = cache.stats();
        assert_eq!(s.evaluations_requested, 3);
        assert_eq!(s.simulations_run, 1);
        assert_eq!(s.saved(), 2);
    }

    #[test]
    fn other_seed_is_another_simulation() {
        let (calls, ev) = counting();
        let cache = CachedEvaluator::new(ev);
        let t = tree("sequence { stop }");
        let r = cache.evaluate(&[Job { tree: &t, seed: 1 }, Job { tree: &t, seed: 2 }]);
        assert_eq!(calls.load(Ordering::SeqCst), 2);
        assert_ne!(r[0], r[1]);
    }

    #[test]
    fn a_tree_and_its_pruned_version_are_one_simulation() {
        let (calls, ev) = counting();
        let cache = CachedEvaluator::new(ev).with_pruner(drop_after_exploration);
        let full = tree("selector { exploration(tau = 5) stop grouping }");
        let pruned = tree("selector { exploration(tau = 5) }");
        let a = cache.evaluate(&[Job {
            tree: &full,
            seed: 3,
        }]);
        let b = cache.evaluate(&[Job {
            tree: &pruned,
            seed: 3,
        }]);
        assert_eq!(calls.load(Ordering::SeqCst), 1);
        assert_eq!(a, b);
        // The inner evaluator saw the pruned tree: its objective is the pruned text's.
        assert_eq!(
            a[0],
            (print_one_line(&pruned).len() as u64 * 1000 + 3) as f64
        );
    }

    #[test]
    fn differently_written_same_tree_is_one_key() {
        let (calls, ev) = counting();
        let cache = CachedEvaluator::new(ev);
        let a = tree("sequence{exploration}");
        let b = tree("sequence {\n  exploration(tau = 50) // default\n}");
        cache.evaluate(&[Job { tree: &a, seed: 0 }, Job { tree: &b, seed: 0 }]);
        assert_eq!(calls.load(Ordering::SeqCst), 1);
    }

    #[test]
    fn budget_is_never_exceeded() {
        let (calls, ev) = counting();
        let cache = CachedEvaluator::new(ev).with_budget(5);
        let t = tree("sequence { stop }");
        let jobs: Vec<Job> = (0..3).map(|s| Job { tree: &t, seed: s }).collect();
        assert!(cache.try_evaluate(&jobs).is_ok());
        assert_eq!(cache.remaining(), Some(2));
        let more: Vec<Job> = (2..5).map(|s| Job { tree: &t, seed: s }).collect();
        // Seed 2 is a hit: the batch costs 2, exactly what remains.
        assert!(cache.try_evaluate(&more).is_ok());
        assert_eq!(cache.remaining(), Some(0));
        let over = [Job { tree: &t, seed: 9 }];
        assert_eq!(
            cache.try_evaluate(&over),
            Err(OverBudget {
                needed: 1,
                remaining: 0
            })
        );
        // Through the plain trait the refused job gets the worst objective.
        assert_eq!(cache.evaluate(&over), vec![f64::NEG_INFINITY]);
        // Hits stay free once the budget is spent.
        assert!(cache.try_evaluate(&jobs).is_ok());
        assert_eq!(calls.load(Ordering::SeqCst), 5);
        let s = cache.stats();
        assert_eq!(s.simulations_run, 5);
        assert_eq!(s.refused, 2);
    }

    #[test]
    fn random_batches_never_exceed_the_budget() {
        use rand::{Rng, SeedableRng};
        let trees: Vec<Tree> = (1..=6)
            .map(|t| tree(&format!("sequence {{ exploration(tau = {t}) }}")))
            .collect();
        for seed in 0..50 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let budget = rng.random_range(0..60);
            let (calls, ev) = counting();
            let cache = CachedEvaluator::new(ev).with_budget(budget);
            for _ in 0..30 {
                let n = rng.random_range(0..12);
                let jobs: Vec<Job> = (0..n)
                    .map(|_| Job {
                        tree: &trees[rng.random_range(0..trees.len())],
                        seed: rng.random_range(0..4),
                    })
                    .collect();
                let before = cache.stats().simulations_run;
                match cache.try_evaluate(&jobs) {
                    Ok(r) => assert_eq!(r.len(), jobs.len()),
                    Err(e) => {
                        assert!(e.needed > e.remaining);
                        assert_eq!(cache.stats().simulations_run, before, "refused but charged");
                    }
                }
                let s = cache.stats();
                assert!(
                    s.simulations_run <= budget,
                    "{} > {budget}",
                    s.simulations_run
                );
                assert_eq!(calls.load(Ordering::SeqCst), s.simulations_run);
            }
        }
    }

    #[test]
    fn preloaded_entries_are_charged_once_and_not_simulated() {
        let (calls, ev) = counting();
        let t = tree("sequence { stop }");
        let first = CachedEvaluator::new(ev).with_budget(10);
        let jobs: Vec<Job> = (0..4).map(|s| Job { tree: &t, seed: s }).collect();
        let want = first.evaluate(&jobs);
        let saved: Vec<CacheEntry> = (0..4)
            .map(|s| CacheEntry {
                tree: first.key(&t),
                seed: s,
                objective: want[s as usize],
            })
            .collect();
        let (calls2, ev2) = counting();
        let resumed = CachedEvaluator::new(ev2).with_budget(10);
        resumed.preload(saved);
        assert_eq!(resumed.evaluate(&jobs), want);
        assert_eq!(resumed.evaluate(&jobs), want);
        assert_eq!(calls2.load(Ordering::SeqCst), 0);
        assert_eq!(resumed.stats().simulations_run, 4);
        assert_eq!(resumed.stats().replayed, 4);
        assert_eq!(resumed.stats().evaluations_requested, 8);
        assert_eq!(resumed.remaining(), first.remaining());
        assert_eq!(calls.load(Ordering::SeqCst), 4);
    }

    #[test]
    fn sink_gets_new_entries_only() {
        let (_, ev) = counting();
        let seen = Arc::new(Mutex::new(Vec::<CacheEntry>::new()));
        let s2 = seen.clone();
        let cache = CachedEvaluator::new(ev).with_sink(move |e, _| {
            s2.lock().unwrap().extend_from_slice(e);
        });
        let t = tree("sequence { stop }");
        cache.evaluate(&[Job { tree: &t, seed: 1 }, Job { tree: &t, seed: 1 }]);
        cache.evaluate(&[Job { tree: &t, seed: 1 }, Job { tree: &t, seed: 2 }]);
        let seen = seen.lock().unwrap();
        assert_eq!(seen.len(), 2);
        assert_eq!(seen[0].seed, 1);
        assert_eq!(seen[1].seed, 2);
    }

    #[test]
    fn concurrent_callers_agree_with_sequential() {
        let (calls, ev) = counting();
        let cache = CachedEvaluator::new(ev);
        let t = tree("sequence { stop }");
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| {
                    let jobs: Vec<Job> = (0..50).map(|x| Job { tree: &t, seed: x }).collect();
                    cache.evaluate(&jobs)
                });
            }
        });
        assert_eq!(calls.load(Ordering::SeqCst), 50);
        assert_eq!(cache.stats().simulations_run, 50);
        assert_eq!(cache.stats().evaluations_requested, 200);
    }
}
