//! Quick look: `cargo run -p swarm-sim --release --example quick -- 'TREE' mission profile runs`
use bt_runtime::{Interpreter, Profile, Program};
use swarm_sim::{run_batch, MissionKind, RunConfig};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let tree = bt_grammar::parse_and_check(&a[1]).expect("tree");
    let mission = MissionKind::from_name(&a[2]).expect("mission");
    let profile = Profile::from_name(&a[3]).expect("profile");
    let runs: u64 = a[4].parse().unwrap();
    let engine = Interpreter::new(Program::new(&tree, profile));
    let mut cfg = RunConfig::new(mission, 1);
    cfg.profile = profile;
    let seeds: Vec<u64> = (1..=runs).collect();
    let t = std::time::Instant::now();
    let r = run_batch(&engine, &cfg, &seeds);
    let v: Vec<f64> = r.into_iter().map(|r| r.unwrap().objective).collect();
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() as f64 - 1.0)).sqrt();
    println!("mean {m:.1} sd {sd:.1}  ({:?})", t.elapsed());
}
