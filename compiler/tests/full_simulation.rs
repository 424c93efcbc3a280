//! Whole runs of the simulator (20 e-pucks, 2 500 ticks, design noise), bit for bit:
//!
//! - the JIT gives the same objective as the interpreter on random trees, on both missions
//!   (the profile alternates between trees);
//! - the pruned tree gives the same objective as the original for the same seed.
//!
//! `BTC_SIM_TREES` sets the number of random trees (default 200 for the JIT test, a quarter
//! of it for the prune test, which only keeps trees that pruning changes).

use bt_compiler::{jit, prune};
use bt_runtime::{Interpreter, Profile, Program};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use swarm_sim::{run, MissionKind, RunConfig};

fn trees() -> usize {
    std::env::var("BTC_SIM_TREES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200)
}

fn config(mission: MissionKind, profile: Profile, seed: u64) -> RunConfig {
    let mut cfg = RunConfig::new(mission, seed);
    cfg.profile = profile;
    cfg
}

const MISSIONS: [MissionKind; 2] = [MissionKind::MarkerAggregation, MissionKind::Stop];

/// Runs `f(i)` for i in 0..n on all cores; the results in order of i.
fn par_map<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let f = &f;
    let mut out: Vec<(usize, T)> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..workers)
            .map(|w| {
                s.spawn(move || {
                    (w..n)
                        .step_by(workers)
                        .map(|i| (i, f(i)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        hs.into_iter()
            .flat_map(|h| h.join().expect("worker"))
            .collect()
    });
    out.sort_by_key(|(i, _)| *i);
    out.into_iter().map(|(_, t)| t).collect()
}

#[test]
fn jit_and_interpreter_give_the_same_objectives() {
    let n = trees();
    let failures: Vec<String> = par_map(n, |i| {
        let mut gen = ChaCha8Rng::seed_from_u64(10_000 + i as u64);
        let tree = bt_grammar::random::random_tree(&mut gen);
        let profile = if i % 2 == 0 {
            Profile::paper()
        } else {
            Profile::automode()
        };
        let program = Program::new(&tree, profile);
        let interpreter = Interpreter::new(program.clone());
        let engine = jit::compile(program).expect("compiles");
        let mut bad = Vec::new();
        for mission in MISSIONS {
            let cfg = config(mission, profile, i as u64);
            let a = run(&interpreter, &cfg).expect("runs");
            let b = run(&engine, &cfg).expect("runs");
            if a.objective.to_bits() != b.objective.to_bits() {
                bad.push(format!(
                    "tree {i} {} ({}): interpreter {} jit {}\n  {}",
                    mission.name(),
                    profile.name,
                    a.objective,
                    b.objective,
                    bt_grammar::print_one_line(&tree)
                ));
            }
        }
        bad
    })
    .into_iter()
    .flatten()
    .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn pruning_does_not_change_any_objective() {
    let n = trees() / 4;
    let mut gen = ChaCha8Rng::seed_from_u64(77);
    // Trees that pruning changes, half of them for each profile.
    let mut cases = Vec::new();
    while cases.len() < n {
        let tree = bt_runtime::testing::random_tree(&mut gen);
        // The runtime's generator favours probabilities of 0 and 1 (so pruning has work)
        // but not the action/condition limits: keep the trees the checker accepts.
        if bt_grammar::parse_and_check(&bt_grammar::print(&tree)).is_err() {
            continue;
        }
        let profile = if cases.len() % 2 == 0 {
            Profile::paper()
        } else {
            Profile::automode()
        };
        let p = prune::prune(&tree, &profile).expect("prunes");
        if p.removed + p.unwrapped > 0 {
            cases.push((tree, p.tree, profile));
        }
    }
    let failures: Vec<String> = par_map(cases.len(), |i| {
        let (tree, pruned, profile) = &cases[i];
        let original = Interpreter::new(Program::new(tree, *profile));
        let small = Interpreter::new(Program::new(pruned, *profile));
        let mut bad = Vec::new();
        for mission in MISSIONS {
            for seed in [i as u64, 1000 + i as u64] {
                let cfg = config(mission, *profile, seed);
                let a = run(&original, &cfg).expect("runs");
                let b = run(&small, &cfg).expect("runs");
                if a.objective.to_bits() != b.objective.to_bits() {
                    bad.push(format!(
                        "{} seed {seed} ({}): {} vs pruned {}\n  {}\n  {}",
                        mission.name(),
                        profile.name,
                        a.objective,
                        b.objective,
                        bt_grammar::print_one_line(tree),
                        bt_grammar::print_one_line(pruned)
                    ));
                }
            }
        }
        bad
    })
    .into_iter()
    .flatten()
    .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
