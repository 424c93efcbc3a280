//! The contract every generational design method keeps, as tests it can instantiate.
//!
//! Cedrata-GP and Cedrata-GE differ in their operators but share one run
//! ([`crate::generational::Run`]) and must agree on what it promises its caller: the same
//! seed gives the same log and tree, whatever the number of threads; the evaluator's budget
//! of simulation runs is never exceeded and nearly spent, and a cache hit is free; a
//! checkpoint resumes bit for bit; the generation hook can stop the run; without a budget
//! the generation limit ends it; a budget below one evaluation is an error, as is a bad
//! shared setting; a NaN objective is the worst fitness, not a crash. Two more checks take
//! method-specific numbers and are called by the methods' own tests:
//! [`improves_over_generations`] and [`fixed_seeds_never_pay_twice_for_a_tree`]. [`run_contract_tests!`](crate::run_contract_tests)
//! writes those tests once for both, on the synthetic objective [`distinct_modules`].

use crate::generational::{
    run, CheckpointOf, Control, Method, Run, RunError, RunResult, SeedSchedule, Settings,
};
use crate::{CachedEvaluator, Evaluator, FnEvaluator, ParEvaluator};
use bt_grammar::Tree;
use std::sync::atomic::{AtomicU64, Ordering};

/// A cheap synthetic objective: the number of distinct modules of the tree (at most 8),
/// plus a little seed-dependent noise so that the seeds matter.
pub fn distinct_modules(t: &Tree, seed: u64) -> f64 {
    let m: std::collections::HashSet<_> = t.leaves().iter().map(|l| l.module).collect();
    m.len() as f64 + (seed % 7) as f64 * 0.01
}

/// The objective function type of [`budgeted`].
pub type Objective = fn(&Tree, u64) -> f64;

/// [`distinct_modules`] behind a cache with a budget of `budget` simulation runs.
pub fn budgeted(budget: u64) -> CachedEvaluator<FnEvaluator<Objective>> {
    CachedEvaluator::new(FnEvaluator(distinct_modules as Objective)).with_budget(budget)
}

fn with_seeds<M: Method>(cfg: &M::Config, seeds: usize) -> M::Config {
    let mut cfg = cfg.clone();
    M::settings_mut(&mut cfg).seeds_per_evaluation = seeds;
    cfg
}

pub fn same_seed_same_log<M: Method>(small: &M::Config) {
    let go = |seed| run::<M>(small, &budgeted(2000), seed, |_| Control::Continue).unwrap();
    let (a, b, c) = (go(11), go(11), go(12));
    assert_eq!(a.log, b.log);
    assert_eq!(a.best_text, b.best_text);
    assert_ne!(a.log, c.log);
}

pub fn same_best_tree_with_one_and_two_threads<M: Method>(small: &M::Config) {
    // The evaluator runs the batch on a rayon pool; the run must not notice.
    let on = |threads: usize| {
        let ev = CachedEvaluator::new(ParEvaluator(distinct_modules)).with_budget(2000);
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run::<M>(small, &ev, 21, |_| Control::Continue).unwrap())
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.best_text, two.best_text);
    assert_eq!(one.log, two.log);
}

pub fn budget_is_never_exceeded_and_nearly_spent<M: Method>(
    small: &M::Config,
    budgets: &[(u64, usize)],
) {
    for &(budget, seeds) in budgets {
        let calls = AtomicU64::new(0);
        let ev = CachedEvaluator::new(FnEvaluator(|t: &Tree, s: u64| {
            calls.fetch_add(1, Ordering::Relaxed);
            distinct_modules(t, s)
        }))
        .with_budget(budget);
        let r = run::<M>(&with_seeds::<M>(small, seeds), &ev, 3, |_| {
            Control::Continue
        })
        .unwrap();
        let used = calls.load(Ordering::Relaxed);
        assert_eq!(used, ev.stats().simulations_run);
        // Fresh seeds every generation: no (tree, seed) is asked for twice, so every run
        // requested is simulated.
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

pub fn cache_hits_are_free<M: Method>(small: &M::Config) {
    let ev = budgeted(1500);
    let r = run::<M>(small, &ev, 5, |_| Control::Continue).unwrap();
    let st = ev.stats();
    assert!(st.simulations_run <= 1500);
    assert!(ev.remaining().unwrap() < 2);
    assert!(r.runs_used >= st.simulations_run);
}

pub fn checkpoint_resumes_bit_for_bit<M: Method>(small: &M::Config, resume_after: usize) {
    let full = run::<M>(small, &budgeted(2500), 8, |_| Control::Continue).unwrap();
    let ev = budgeted(2500);
    let mut r = Run::<M>::new(small, 8).unwrap();
    for _ in 0..resume_after {
        r.step(&ev);
    }
    let json = serde_json::to_string(&r.checkpoint()).unwrap();
    let ck: CheckpointOf<M> = serde_json::from_str(&json).unwrap();
    // After a restart: the budget is the evaluator's, so the new one gets what was left.
    let left = budgeted(2500 - ck.runs_used);
    let mut r2 = Run::<M>::resume(&ck).unwrap();
    while r2.step(&left).is_some() {}
    let resumed = r2.result().unwrap();
    assert_eq!(resumed.log, full.log);
    assert_eq!(resumed.best_text, full.best_text);
    assert_eq!(resumed.runs_used, full.runs_used);
}

pub fn a_checkpoint_without_population_ends_cleanly<M: Method>(small: &M::Config) {
    let ev = budgeted(1000);
    let mut r = Run::<M>::new(small, 3).unwrap();
    r.step(&ev);
    let mut ck = r.checkpoint();
    ck.population.clear();
    let mut r = Run::<M>::resume(&ck).unwrap();
    assert!(r.step(&ev).is_none());
    assert!(r.is_finished());
}

pub fn the_hook_can_stop_the_run_and_nan_is_the_worst_fitness<M: Method>(small: &M::Config) {
    // No budget at all: only the hook ends this run.
    let ev = FnEvaluator(distinct_modules);
    let mut seen = 0;
    let r = run::<M>(small, &ev, 1, |g| {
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
    let nan = CachedEvaluator::new(FnEvaluator(|_: &Tree, _: u64| f64::NAN)).with_budget(500);
    let r = run::<M>(small, &nan, 4, |_| Control::Continue).unwrap();
    assert_eq!(r.best_fitness, f64::NEG_INFINITY);
}

pub fn without_a_budget_the_generation_limit_ends_the_run<M: Method>(small: &M::Config) {
    let mut cfg = small.clone();
    M::settings_mut(&mut cfg).max_generations = Some(5);
    let r = run::<M>(&cfg, &FnEvaluator(distinct_modules), 2, |_| {
        Control::Continue
    })
    .unwrap();
    assert_eq!(r.generations, 5);
    assert_eq!(r.log.len(), 6);
}

pub fn a_budget_below_one_evaluation_is_an_error<M: Method>(small: &M::Config) {
    let cfg = with_seeds::<M>(small, 3);
    match run::<M>(&cfg, &budgeted(2), 1, |_| Control::Continue) {
        Err(RunError::Config(m)) => assert!(m.contains("cannot pay"), "{m}"),
        other => panic!(
            "expected a configuration error, got {:?}",
            other.map(|r| r.runs_used)
        ),
    }
}

pub fn fixed_seeds_never_pay_twice_for_a_tree<M: Method>(
    small: &M::Config,
    generations: usize,
) -> RunResult<M::Counts> {
    let calls = AtomicU64::new(0);
    let ev = FnEvaluator(|t: &Tree, s: u64| {
        calls.fetch_add(1, Ordering::Relaxed);
        distinct_modules(t, s)
    });
    let mut cfg = small.clone();
    let settings = M::settings_mut(&mut cfg);
    settings.seed_schedule = SeedSchedule::Fixed;
    settings.max_generations = Some(generations);
    let seeds = settings.seeds_per_evaluation;
    let r = run::<M>(&cfg, &ev, 2, |_| Control::Continue).unwrap();
    let evaluated: usize = r.log.iter().map(|g| g.evaluated).sum();
    let paid = calls.load(Ordering::Relaxed) as usize / seeds;
    assert!(
        paid < evaluated,
        "memo hits are free: {paid} vs {evaluated}"
    );
    assert_eq!(r.generations, generations);
    r
}

/// On [`distinct_modules`] with one seed per evaluation and `budget` runs, the search
/// improves: at least `min_generations`, a best and a mean well above generation 0's, a
/// best tree with at least 7 distinct modules, and a best fitness that never goes down
/// (elites survive). Returns the result for the method's own checks.
pub fn improves_over_generations<M: Method>(
    cfg: &M::Config,
    budget: u64,
    min_generations: usize,
) -> RunResult<M::Counts> {
    let cfg = with_seeds::<M>(cfg, 1);
    let r = run::<M>(&cfg, &budgeted(budget), 1, |_| Control::Continue).unwrap();
    let first = &r.log[0];
    let last = &r.log[r.log.len() - 1];
    assert!(r.generations >= min_generations, "{}", r.generations);
    assert!(
        r.best_fitness >= first.generation_best.unwrap() + 1.0,
        "{} vs {:?}",
        r.best_fitness,
        first.generation_best
    );
    assert!(last.generation_mean.unwrap() > first.generation_mean.unwrap() + 1.0);
    assert!(r.best_fitness.floor() >= 7.0, "{}", r.best_fitness);
    assert!(bt_grammar::parse_and_check(&r.best_text).is_ok());
    for w in r.log.windows(2) {
        assert!(w[1].best_fitness >= w[0].best_fitness);
    }
    r
}

pub fn bad_settings_are_errors<M: Method>(small: &M::Config) {
    let bad: [fn(&mut Settings); 3] = [
        |s| s.population = 1,
        |s| s.elites = s.population,
        |s| s.seeds_per_evaluation = 0,
    ];
    for spoil in bad {
        let mut cfg = small.clone();
        spoil(M::settings_mut(&mut cfg));
        assert!(
            matches!(Run::<M>::new(&cfg, 0), Err(RunError::Config(_))),
            "{cfg:?}"
        );
    }
}

/// Writes the run-contract tests into the calling test module.
///
/// `method` is the [`Method`] type, `small` an expression for a small configuration of it;
/// `budgets` are (budget, seeds per evaluation) pairs for the budget test; `resume_after`
/// is the number of generations run before the checkpoint is taken.
#[macro_export]
macro_rules! run_contract_tests {
    (
        method: $method:ty,
        small: $small:expr,
        budgets: [$(($budget:expr, $seeds:expr)),+ $(,)?],
        resume_after: $resume_after:expr $(,)?
    ) => {
        $crate::run_contract_tests!(@each $method, $small;
            same_seed_same_log,
            same_best_tree_with_one_and_two_threads,
            cache_hits_are_free,
            a_checkpoint_without_population_ends_cleanly,
            the_hook_can_stop_the_run_and_nan_is_the_worst_fitness,
            without_a_budget_the_generation_limit_ends_the_run,
            a_budget_below_one_evaluation_is_an_error,
            bad_settings_are_errors,
        );

        #[test]
        fn budget_is_never_exceeded_and_nearly_spent() {
            $crate::contract::budget_is_never_exceeded_and_nearly_spent::<$method>(
                &$small,
                &[$(($budget, $seeds)),+],
            );
        }

        #[test]
        fn checkpoint_resumes_bit_for_bit() {
            $crate::contract::checkpoint_resumes_bit_for_bit::<$method>(&$small, $resume_after);
        }
    };
    (@each $method:ty, $small:expr; $($check:ident),+ $(,)?) => {
        $(
            #[test]
            fn $check() {
                $crate::contract::$check::<$method>(&$small);
            }
        )+
    };
}
