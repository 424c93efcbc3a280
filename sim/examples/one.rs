//! Diagnostics for one tree on one mission: `one 'TREE' mission profile runs`; prints the
//! mean objective and motion statistics (share of robot-ticks with |Δx|,|Δy| < 5 mm).
//! `one 'TREE' mission profile runs first mask` computes only the sensors the tree reads.
#![allow(clippy::needless_range_loop)]
use bt_runtime::{Actuators, Interpreter, Profile, Program, TickEngine};
use swarm_sim::{simulate, MissionKind, Observer, RunConfig, Sensing, TreeController, World};

#[derive(Default)]
struct Motion {
    prev: Vec<(f64, f64)>,
    still: u64,
    total: u64,
    wheels_zero: u64,
    /// Robot-ticks by max(|Δx|, |Δy|) in mm: [0, 1), [1, 2), … [11, ∞).
    hist: [u64; 12],
    /// Overlapping pairs (robot–robot) over ticks, their summed and largest depth (m).
    overlaps: u64,
    depth: f64,
    deepest: f64,
}
impl Observer for Motion {
    fn start(&mut self, w: &World) {
        self.prev = (0..w.len()).map(|i| (w.truth.x[i], w.truth.y[i])).collect();
    }
    fn tick(&mut self, _: u32, w: &World, d: &[Actuators], _: f64) {
        for i in 0..w.len() {
            let (dx, dy) = (
                (w.truth.x[i] - self.prev[i].0).abs(),
                (w.truth.y[i] - self.prev[i].1).abs(),
            );
            if dx < 0.005 && dy < 0.005 {
                self.still += 1;
            }
            self.hist[((1000.0 * dx.max(dy)) as usize).min(11)] += 1;
            for j in i + 1..w.len() {
                let o = 0.07
                    - ((w.truth.x[j] - w.truth.x[i]).powi(2)
                        + (w.truth.y[j] - w.truth.y[i]).powi(2))
                    .sqrt();
                if o > 1e-9 {
                    self.overlaps += 1;
                    self.depth += o;
                    self.deepest = self.deepest.max(o);
                }
            }
            if d[i].left_cm_s == 0.0 && d[i].right_cm_s == 0.0 {
                self.wheels_zero += 1;
            }
            self.total += 1;
            self.prev[i] = (w.truth.x[i], w.truth.y[i]);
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
    let engine = Interpreter::new(Program::new(&tree, profile));
    let masked = a.get(6).is_some_and(|m| m == "mask");
    let mut scores = Vec::new();
    let mut m = Motion::default();
    for s in first..first + runs {
        let mut cfg = RunConfig::new(mission, s);
        cfg.profile = profile;
        if masked {
            cfg.sensing = Sensing::of_program(engine.program());
        }
        let mut c = TreeController::new(&engine, s, cfg.robots);
        scores.push(simulate(&cfg, &mut c, &mut m).unwrap().objective);
    }
    let k = scores.len() as f64;
    let mean = scores.iter().sum::<f64>() / k;
    let sd = (scores.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
    let ticks = m.total as f64 / 20.0;
    println!(
        "sd {sd:.1}  overlapping pairs/tick {:.3}  mean depth {:.2} mm  deepest {:.2} mm",
        m.overlaps as f64 / ticks,
        1000.0 * m.depth / m.overlaps.max(1) as f64,
        1000.0 * m.deepest
    );
    let share: Vec<String> = m
        .hist
        .iter()
        .map(|&h| format!("{:.3}", h as f64 / m.total as f64))
        .collect();
    println!("max(|dx|,|dy|) per mm bin 0..11+: {}", share.join(" "));
    println!(
        "mean {:.1}  still {:.3}  wheels-zero {:.3}  reverts {}",
        mean,
        m.still as f64 / m.total as f64,
        m.wheels_zero as f64 / m.total as f64,
        swarm_sim::world::REVERTS.load(std::sync::atomic::Ordering::Relaxed)
    );
}
