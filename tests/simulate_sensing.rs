//! Sensing proportional to need (issue 3, point 6): the simulator skips the sensors no
//! reachable module of the tree reads, and this changes no result. Random trees × seeds ×
//! both missions × both profiles × both noise models give the same objectives bit for bit
//! with the compiler's mask and with every sensor computed; for some trees, whole traces.

use bt_compiler::analysis::{sensor_needs, Analysis};
use bt_grammar::Tree;
use bt_runtime::{Interpreter, Profile, Program};
use swarm_sim::rng::{stream, Purpose};
use swarm_sim::{run_batch, run_traced, MissionKind, NoiseModel, RunConfig, Sensing};

fn mask(tree: &Tree, profile: &Profile) -> Sensing {
    let n = sensor_needs(tree, &Analysis::new(tree, profile));
    Sensing::new(n.proximity, n.ground, n.messages, n.neighbour_count)
}

fn trees(n: u64) -> Vec<Tree> {
    let mut fixed: Vec<Tree> = [
        "selector { sequence { black_floor(beta = 1.0) stop } exploration(tau = 50) }",
        "selector { exploration(tau = 5) }",
        "sequence { white_floor(beta = 1.0) emit_signal(s = 1) }",
        "selector { sequence { neighborhood_count(eta = 5.0, xi = 3) stop } exploration(tau = 9) }",
        "selector { exploration(tau = 50) sequence { receiving_signal(s = 1) stop } }",
    ]
    .iter()
    .map(|s| bt_grammar::parse_and_check(s).expect("valid tree"))
    .collect();
    for i in 0..n {
        let mut rng = stream(i, Purpose::Control, 77);
        fixed.push(if i % 2 == 0 {
            bt_grammar::random::random_tree(&mut rng)
        } else {
            bt_runtime::testing::random_tree(&mut rng)
        });
    }
    fixed
}

#[test]
fn the_mask_changes_no_objective() {
    let seeds = [1u64, 2, 3];
    let mut skipped = [0usize; 3];
    let mut runs = 0usize;
    for (t, tree) in trees(60).iter().enumerate() {
        for profile in [Profile::paper(), Profile::automode()] {
            let engine = Interpreter::new(Program::new(tree, profile));
            let m = mask(tree, &profile);
            skipped[0] += usize::from(!m.proximity);
            skipped[1] += usize::from(!m.ground);
            skipped[2] += usize::from(!m.messages);
            for mission in [MissionKind::MarkerAggregation, MissionKind::Stop] {
                let mut cfg = RunConfig::new(mission, 1);
                cfg.profile = profile;
                cfg.ticks = 300;
                cfg.noise = if t % 2 == 0 {
                    NoiseModel::design()
                } else {
                    NoiseModel::pseudo_reality()
                };
                let all = run_batch(&engine, &cfg, &seeds);
                cfg.sensing = m;
                let masked = run_batch(&engine, &cfg, &seeds);
                for (a, b) in all.iter().zip(&masked) {
                    let (a, b) = (a.as_ref().expect("run"), b.as_ref().expect("run"));
                    assert_eq!(
                        a.objective.to_bits(),
                        b.objective.to_bits(),
                        "tree {t} `{}` {mission:?} {} seed {} mask {m:?}",
                        bt_grammar::printer::print_one_line(tree),
                        profile.name,
                        a.seed
                    );
                    runs += 1;
                }
            }
        }
    }
    assert_eq!(runs, 65 * 2 * 2 * 3);
    // The random trees exercise every kind of skip.
    assert!(skipped.iter().all(|&k| k >= 10), "skips {skipped:?}");
}

#[test]
fn the_mask_changes_no_trace() {
    for (t, tree) in trees(10).iter().enumerate() {
        let profile = Profile::paper();
        let engine = Interpreter::new(Program::new(tree, profile));
        let mut cfg = RunConfig::new(MissionKind::Stop, t as u64 + 11);
        cfg.ticks = 400;
        let (_, all) = run_traced(&engine, &cfg).expect("run");
        cfg.sensing = mask(tree, &profile);
        let (_, masked) = run_traced(&engine, &cfg).expect("run");
        assert!(all.rows == masked.rows, "tree {t}: traces differ");
        // Skipping everything is wrong for any tree that reads a sensor: the test can fail.
        if mask(tree, &profile) != Sensing::NONE && t == 0 {
            cfg.sensing = Sensing::NONE;
            let (_, blind) = run_traced(&engine, &cfg).expect("run");
            assert!(all.rows != blind.rows, "a blind swarm behaves the same?");
        }
    }
}
