//! Per-seed objectives of one tree (issue 8: ARGoS's per-seed scores of different trees
//! correlate through the shared seed; do btc's?):
//! `seed_scores 'TREE' mission profile runs` prints one line `seed,score` per seed 1..=runs.
#[path = "common/args.rs"]
mod args;
use bt_runtime::{Interpreter, Program};
use swarm_sim::{run_batch, RunConfig};

fn main() {
    let Some((tree, mission, profile, runs)) =
        args::tree_mission_profile("seed_scores 'TREE' mission profile runs", 30)
    else {
        return;
    };
    let engine = Interpreter::new(Program::new(&tree, profile));
    let mut cfg = RunConfig::new(mission, 1);
    cfg.profile = profile;
    let seeds: Vec<u64> = (1..=runs).collect();
    for (s, r) in seeds.iter().zip(run_batch(&engine, &cfg, &seeds)) {
        match r {
            Ok(r) => println!("{s},{}", r.objective),
            Err(e) => eprintln!("seed {s}: {e:?}"),
        }
    }
}
