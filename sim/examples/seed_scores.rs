//! Per-seed objectives of one tree (issue 8: ARGoS's per-seed scores of different trees
//! correlate through the shared seed; do btc's?):
//! `seed_scores 'TREE' mission profile runs` prints one line `seed,score` per seed 1..=runs.
use bt_runtime::{Interpreter, Profile, Program};
use swarm_sim::{run_batch, MissionKind, RunConfig};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (Some(text), Some(mission), Some(profile)) = (a.get(1), a.get(2), a.get(3)) else {
        eprintln!("usage: seed_scores 'TREE' mission profile runs");
        return;
    };
    let Ok(tree) = bt_grammar::parse_and_check(text) else {
        eprintln!("bad tree");
        return;
    };
    let (Some(mission), Some(profile)) =
        (MissionKind::from_name(mission), Profile::from_name(profile))
    else {
        eprintln!("unknown mission or profile");
        return;
    };
    let runs: u64 = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(30);
    let program = Program::new(&tree, profile);
    let mut cfg = RunConfig::new(mission, 1);
    cfg.profile = profile;
    let seeds: Vec<u64> = (1..=runs).collect();
    for (s, r) in seeds
        .iter()
        .zip(run_batch(&program, &Interpreter, &cfg, &seeds))
    {
        match r {
            Ok(r) => println!("{s},{}", r.objective),
            Err(e) => eprintln!("seed {s}: {e:?}"),
        }
    }
}
