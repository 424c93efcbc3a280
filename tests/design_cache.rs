//! The evaluation cache with btc's real pruning (`bt_compiler::prune`): trees that differ
//! only in never-ticked nodes are simulated once, and pruning does not change the objective
//! the simulator gives (so keying by the pruned tree is sound).

use bt_eval::{CachedEvaluator, Evaluator, FnEvaluator, Job, ParEvaluator};
use bt_grammar::{parse_and_check, Tree};
use bt_runtime::{Interpreter, Profile, Program};
use std::sync::atomic::{AtomicU64, Ordering};
use swarm_sim::{MissionKind, RunConfig};

fn prune(t: &Tree) -> Tree {
    bt_compiler::prune::prune(t, &Profile::paper()).map_or_else(|_| t.clone(), |p| p.tree)
}

#[test]
fn a_tree_and_its_pruned_version_are_one_simulation() {
    let calls = AtomicU64::new(0);
    let cache = CachedEvaluator::new(FnEvaluator(|_: &Tree, s: u64| {
        calls.fetch_add(1, Ordering::SeqCst);
        s as f64
    }))
    .with_pruner(prune);
    // exploration always runs, so nothing after it in the selector is ever ticked.
    let full = parse_and_check("selector { exploration(tau = 5) stop grouping }").unwrap();
    let dead_elsewhere =
        parse_and_check("selector { exploration(tau = 5) isolation(nmin = 1, nmax = 2) }").unwrap();
    let pruned = prune(&full);
    assert!(pruned.root.size() < full.root.size(), "nothing was pruned");
    let jobs = [
        Job {
            tree: &full,
            seed: 1,
        },
        Job {
            tree: &pruned,
            seed: 1,
        },
        Job {
            tree: &dead_elsewhere,
            seed: 1,
        },
    ];
    let r = cache.evaluate(&jobs);
    assert_eq!(r, vec![1.0, 1.0, 1.0]);
    assert_eq!(calls.load(Ordering::SeqCst), 1);
    assert_eq!(cache.stats().simulations_run, 1);
    assert_eq!(cache.stats().evaluations_requested, 3);
}

#[test]
fn pruning_does_not_change_the_simulated_objective() {
    let base = RunConfig {
        robots: 8,
        ticks: 200,
        ..RunConfig::new(MissionKind::MarkerAggregation, 0)
    };
    let sim = ParEvaluator(move |t: &Tree, seed: u64| {
        let engine = Interpreter::new(Program::new(t, Profile::paper()));
        swarm_sim::run(&engine, &base.with_seed(seed)).map_or(f64::NAN, |r| r.objective)
    });
    let mut differ = 0;
    for t in bt_cedrata::random_trees(3, 60) {
        let p = prune(&t);
        if !p.same(&t) {
            differ += 1;
        }
        let jobs = [Job { tree: &t, seed: 9 }, Job { tree: &p, seed: 9 }];
        let r = sim.evaluate(&jobs);
        assert_eq!(r[0].to_bits(), r[1].to_bits(), "{}", bt_grammar::print(&t));
    }
    assert!(
        differ > 5,
        "only {differ} of 60 random trees had dead nodes"
    );
}
