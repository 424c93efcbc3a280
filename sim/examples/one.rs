//! Diagnostics for one tree on one mission: `one 'TREE' mission profile runs`; prints the
//! mean objective and motion statistics (share of robot-ticks with |Δx|,|Δy| < 5 mm).
//! `one 'TREE' mission profile runs first mask` computes only the sensors the tree reads.
#![allow(clippy::needless_range_loop)]
use bt_runtime::{Actuators, Interpreter, Profile, Program};
use swarm_sim::{simulate, MissionKind, Observer, RunConfig, Sensing, TreeController, World};

#[derive(Default)]
struct Motion {
    prev: Vec<(f64, f64)>,
    still: u64,
    total: u64,
    wheels_zero: u64,
}
impl Observer for Motion {
    fn start(&mut self, w: &World) {
        self.prev = (0..w.len()).map(|i| (w.x[i], w.y[i])).collect();
    }
    fn tick(&mut self, _: u32, w: &World, d: &[Actuators], _: f64) {
        for i in 0..w.len() {
            let (dx, dy) = (
                (w.x[i] - self.prev[i].0).abs(),
                (w.y[i] - self.prev[i].1).abs(),
            );
            if dx < 0.005 && dy < 0.005 {
                self.still += 1;
            }
            if d[i].left_cm_s == 0.0 && d[i].right_cm_s == 0.0 {
                self.wheels_zero += 1;
            }
            self.total += 1;
            self.prev[i] = (w.x[i], w.y[i]);
        }
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let tree = bt_grammar::parse_and_check(&a[1]).expect("tree");
    let mission = MissionKind::from_name(&a[2]).expect("mission");
    let profile = Profile::from_name(&a[3]).expect("profile");
    let runs: u64 = a[4].parse().unwrap();
    let first: u64 = a.get(5).map_or(1, |s| s.parse().unwrap());
    let program = Program::new(&tree, profile);
    let masked = a.get(6).is_some_and(|m| m == "mask");
    let mut sum = 0.0;
    let mut m = Motion::default();
    for s in first..first + runs {
        let mut cfg = RunConfig::new(mission, s);
        cfg.profile = profile;
        if masked {
            cfg.sensing = Sensing::of_program(&program);
        }
        let mut c = TreeController::new(&program, &Interpreter, s, cfg.robots);
        sum += simulate(&cfg, &mut c, &mut m).unwrap().objective;
    }
    println!(
        "mean {:.1}  still {:.3}  wheels-zero {:.3}  reverts {}",
        sum / runs as f64,
        m.still as f64 / m.total as f64,
        m.wheels_zero as f64 / m.total as f64,
        swarm_sim::world::REVERTS.load(std::sync::atomic::Ordering::Relaxed)
    );
}
