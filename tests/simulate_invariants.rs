//! Invariant test over many seeds and trees: no two robots overlap and no robot leaves
//! the arena, at any tick, in either mission and either noise model.

use bt_runtime::{Actuators, Interpreter, Profile, Program};
use swarm_sim::{simulate, MissionKind, NoiseModel, Observer, RunConfig, TreeController, World};

struct Check {
    ticks: u32,
}

impl Observer for Check {
    fn start(&mut self, w: &World) {
        assert!(w.valid(), "invalid initial placement");
    }
    fn tick(&mut self, t: u32, w: &World, _: &[Actuators], _: f64) {
        assert!(w.valid(), "overlap or robot outside the arena at tick {t}");
        self.ticks += 1;
    }
}

const TREES: [&str; 6] = [
    include_str!("../examples/marker-aggregation.bt"),
    include_str!("../examples/stop.bt"),
    "selector { exploration(tau = 5) }",
    "selector { sequence* { fixed_probability(beta = 0.5) grouping(nmin = 0, nmax = 10, alpha = 5.0) } exploration(tau = 20) }",
    "selector { isolation(nmin = 0, nmax = 2, alpha = 5.0) }",
    "selector { sequence { receiving_signal(s = any) meeting(s = any, dmin = 1.0, alpha = 5.0) } sequence { fixed_probability(beta = 0.1) emit_signal(s = 2) } exploration(tau = 100) }",
];

#[test]
fn no_overlap_and_no_escape_ever() {
    let mut runs = 0;
    for (k, src) in TREES.iter().enumerate() {
        let tree = bt_grammar::parse_and_check(src).expect("tree");
        for profile in [Profile::paper(), Profile::automode()] {
            let engine = Interpreter::new(Program::new(&tree, profile));
            for mission in [MissionKind::MarkerAggregation, MissionKind::Stop] {
                for noise in [NoiseModel::design(), NoiseModel::pseudo_reality()] {
                    for seed in 0..3u64 {
                        let seed = seed + 10 * k as u64;
                        let mut cfg = RunConfig::new(mission, seed);
                        cfg.noise = noise;
                        cfg.profile = profile;
                        cfg.ticks = 600;
                        let mut c = TreeController::new(&engine, seed, cfg.robots);
                        let mut check = Check { ticks: 0 };
                        simulate(&cfg, &mut c, &mut check).expect("placement");
                        assert_eq!(check.ticks, 600);
                        runs += 1;
                    }
                }
            }
        }
    }
    assert_eq!(runs, 6 * 2 * 2 * 2 * 3);
}
