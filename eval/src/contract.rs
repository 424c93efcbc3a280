//! The contract every generational design method keeps, as tests it can instantiate.
//!
//! Cedrata-GP and Cedrata-GE differ in their operators but must agree on what a run
//! promises its caller: the same seed gives the same log and tree, whatever the number of
//! threads; the budget of simulation runs is never exceeded and nearly spent; a cache in
//! front of the evaluator (with its own budget) governs; a checkpoint resumes bit for bit;
//! the generation hook can stop the run; a NaN objective is the worst fitness, not a crash.
//! [`run_contract_tests!`](crate::run_contract_tests) writes those tests once for both, on
//! the synthetic objective [`distinct_modules`].

use bt_grammar::Tree;

/// A cheap synthetic objective: the number of distinct modules of the tree (at most 8),
/// plus a little seed-dependent noise so that the seeds matter.
pub fn distinct_modules(t: &Tree, seed: u64) -> f64 {
    let m: std::collections::HashSet<_> = t.leaves().iter().map(|l| l.module).collect();
    m.len() as f64 + (seed % 7) as f64 * 0.01
}

/// Writes the run-contract tests into the calling test module.
///
/// The module must have in scope: `run(&cfg, &dyn Evaluator, seed, hook)` returning a
/// result with `log`, `best_text`, `best_fitness`, `runs_used` and `generations`; the
/// run-state type (`new(&cfg, seed)`, `step(&ev)`, `checkpoint()`, `resume(&ck)`,
/// `result()`, `is_finished()`), its checkpoint type (serde, with a `population` vector),
/// a `Control` enum with `Continue` and `Stop`, and `small(budget)`, a small configuration
/// whose `seeds_per_evaluation` can be overridden by struct update.
///
/// `budgets` are (budget, seeds per evaluation) pairs for the budget test; `resume_after`
/// is the number of generations run before the checkpoint is taken.
#[macro_export]
macro_rules! run_contract_tests {
    (
        config: $config:ident,
        state: $state:ident,
        checkpoint: $checkpoint:ty,
        budgets: [$(($budget:expr, $seeds:expr)),+ $(,)?],
        resume_after: $resume_after:expr $(,)?
    ) => {
        #[test]
        fn same_seed_same_log_other_seed_other_log() {
            let ev = $crate::FnEvaluator($crate::contract::distinct_modules);
            let a = run(&small(2000), &ev, 11, |_| Control::Continue).unwrap();
            let b = run(&small(2000), &ev, 11, |_| Control::Continue).unwrap();
            let c = run(&small(2000), &ev, 12, |_| Control::Continue).unwrap();
            assert_eq!(a.log, b.log);
            assert_eq!(a.best_text, b.best_text);
            assert_ne!(a.log, c.log);
        }

        #[test]
        fn same_best_tree_with_one_and_two_threads() {
            // The evaluator runs the batch on a rayon pool; the run must not notice.
            let ev = $crate::ParEvaluator($crate::contract::distinct_modules);
            let on = |threads: usize| {
                ::rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| run(&small(2000), &ev, 21, |_| Control::Continue).unwrap())
            };
            let (one, two) = (on(1), on(2));
            assert_eq!(one.best_text, two.best_text);
            assert_eq!(one.log, two.log);
        }

        #[test]
        fn budget_is_never_exceeded_and_nearly_spent() {
            for (budget, seeds) in [$(($budget, $seeds)),+] {
                let calls = ::std::sync::atomic::AtomicU64::new(0);
                let ev = $crate::FnEvaluator(|t: &::bt_grammar::Tree, s: u64| {
                    calls.fetch_add(1, ::std::sync::atomic::Ordering::Relaxed);
                    $crate::contract::distinct_modules(t, s)
                });
                let cfg = $config {
                    seeds_per_evaluation: seeds,
                    ..small(budget)
                };
                let r = run(&cfg, &ev, 3, |_| Control::Continue).unwrap();
                let used = calls.load(::std::sync::atomic::Ordering::Relaxed);
                assert_eq!(used, r.runs_used, "runs are counted as they are requested");
                assert!(used <= budget, "{used} > {budget}");
                assert!(
                    budget - used < seeds as u64,
                    "budget {budget} left {}",
                    budget - used
                );
                let total: u64 = r.log.iter().map(|g| g.runs).sum();
                assert_eq!(total, used);
            }
        }

        #[test]
        fn the_evaluators_own_budget_governs_and_cache_hits_are_free() {
            let ev = $crate::CachedEvaluator::new($crate::FnEvaluator(
                $crate::contract::distinct_modules,
            ))
            .with_budget(1500);
            let r = run(&small(1500), &ev, 5, |_| Control::Continue).unwrap();
            let st = ev.stats();
            assert!(st.simulations_run <= 1500);
            assert!(ev.remaining().unwrap() < 2);
            assert!(r.runs_used >= st.simulations_run);
        }

        #[test]
        fn checkpoint_resumes_bit_for_bit() {
            let ev = $crate::FnEvaluator($crate::contract::distinct_modules);
            let cfg = small(2500);
            let full = run(&cfg, &ev, 8, |_| Control::Continue).unwrap();
            let mut r = $state::new(&cfg, 8).unwrap();
            for _ in 0..$resume_after {
                r.step(&ev);
            }
            let json = ::serde_json::to_string(&r.checkpoint()).unwrap();
            let ck: $checkpoint = ::serde_json::from_str(&json).unwrap();
            let mut r2 = $state::resume(&ck).unwrap();
            while r2.step(&ev).is_some() {}
            let resumed = r2.result().unwrap();
            assert_eq!(resumed.log, full.log);
            assert_eq!(resumed.best_text, full.best_text);
        }

        #[test]
        fn a_checkpoint_without_population_ends_cleanly() {
            let ev = $crate::FnEvaluator($crate::contract::distinct_modules);
            let mut r = $state::new(&small(1000), 3).unwrap();
            r.step(&ev);
            let mut ck = r.checkpoint();
            ck.population.clear();
            let mut r = $state::resume(&ck).unwrap();
            assert!(r.step(&ev).is_none());
            assert!(r.is_finished());
        }

        #[test]
        fn the_hook_can_stop_the_run_and_nan_is_the_worst_fitness() {
            let ev = $crate::FnEvaluator($crate::contract::distinct_modules);
            let mut seen = 0;
            let r = run(&small(1_000_000), &ev, 1, |g| {
                seen += 1;
                if g.generation == 3 {
                    Control::Stop
                } else {
                    Control::Continue
                }
            })
            .unwrap();
            assert_eq!(seen, 4, "generations 0 to 3 are reported");
            assert_eq!(r.generations, 3);
            // An evaluator that answers NaN gives the worst fitness, no crash.
            let nan = $crate::FnEvaluator(|_: &::bt_grammar::Tree, _: u64| f64::NAN);
            let r = run(&small(500), &nan, 4, |_| Control::Continue).unwrap();
            assert_eq!(r.best_fitness, f64::NEG_INFINITY);
        }
    };
}
