//! Regression fixture for optimisations: the objectives of every `examples/**/*.bt` ×
//! 2 missions × 2 profiles × 2 noise models × seeds 1..=5, one JSON object per line with
//! the objective's exact bits. `cargo run -p swarm-sim --release --example objectives -- DIR`
//! (a second argument `nomask`/`mask` selects the sensing mask derived from the tree).
use bt_runtime::{Interpreter, Profile, Program};
use rayon::prelude::*;
use swarm_sim::{run, MissionKind, NoiseModel, RunConfig, Sensing};

fn collect(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            collect(&p, out);
        } else if p.extension().is_some_and(|x| x == "bt") {
            out.push(p);
        }
    }
}

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "examples".into());
    let masked = std::env::args().nth(2).is_some_and(|a| a == "mask");
    let mut files = Vec::new();
    collect(std::path::Path::new(&dir), &mut files);
    files.sort();
    let mut jobs = Vec::new();
    for f in &files {
        let src = std::fs::read_to_string(f).expect("readable example");
        let tree = bt_grammar::parse_and_check(&src).expect("valid example");
        for mission in [MissionKind::MarkerAggregation, MissionKind::Stop] {
            for profile in [Profile::paper(), Profile::automode()] {
                for noise in [NoiseModel::design(), NoiseModel::pseudo_reality()] {
                    for seed in 1..=5u64 {
                        jobs.push((
                            f.display().to_string(),
                            tree.clone(),
                            mission,
                            profile,
                            noise,
                            seed,
                        ));
                    }
                }
            }
        }
    }
    let lines: Vec<String> = jobs
        .par_iter()
        .map(|(f, tree, mission, profile, noise, seed)| {
            let program = Program::new(tree, *profile);
            let mut cfg = RunConfig::new(*mission, *seed);
            cfg.profile = *profile;
            cfg.noise = *noise;
            if masked {
                cfg.sensing = Sensing::of_program(&program);
            }
            let r = run(&program, &Interpreter, &cfg).expect("run");
            format!(
                "{{\"file\":\"{f}\",\"mission\":\"{mission:?}\",\"profile\":\"{}\",\"noise\":\"{}\",\"seed\":{seed},\"objective\":{},\"bits\":\"{:016x}\"}}",
                profile.name, noise.name, r.objective, r.objective.to_bits()
            )
        })
        .collect();
    for l in lines {
        println!("{l}");
    }
}
