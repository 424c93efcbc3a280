//! Issue 8 probe: how sensitive is pure exploration on MARKER AGGREGATION to the turn
//! itself? `explore_turn_probe SCALE FLIP runs [JITTER]` multiplies the wheel speeds of every
//! turning tick (left = −right) by SCALE (the spin rate; 1 = 26°/tick) and, with FLIP = 1,
//! turns the other way (towards the obstacle side); JITTER scales each whole turn by a
//! factor drawn from U(1 − JITTER, 1 + JITTER) (a more uniform final heading). Prints tau 10 and tau 35 means.
//! With the environment variable ROBOTS = n, runs n robots and scales the scores to 20.
//! Diagnostic only; the world's wheel noise stays on.
use bt_runtime::{Actuators, Interpreter, Profile, Program, RawSensors};
use swarm_sim::{simulate, Controller, MissionKind, RunConfig, TreeController};

struct Probe<'a> {
    inner: TreeController<'a, Interpreter>,
    scale: f64,
    flip: bool,
    /// Per-turn spin factor U(1 − jitter, 1 + jitter), drawn at each turn's first tick.
    jitter: f64,
    rng: rand_chacha::ChaCha8Rng,
    turning: Vec<(bool, f64)>,
}

impl Controller for Probe<'_> {
    fn control(&mut self, robot: usize, tick: u32, sensors: &RawSensors) -> Actuators {
        let mut a = self.inner.control(robot, tick, sensors);
        let turning = a.left_cm_s == -a.right_cm_s && a.left_cm_s != 0.0;
        if turning && !self.turning[robot].0 {
            let u: f64 = rand::Rng::random(&mut self.rng);
            self.turning[robot].1 = 1.0 + self.jitter * (2.0 * u - 1.0);
        }
        self.turning[robot].0 = turning;
        if turning {
            let s = self.scale * self.turning[robot].1;
            let k = if self.flip { -s } else { s };
            a.left_cm_s *= k;
            a.right_cm_s *= k;
        }
        a
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let scale: f64 = a.get(1).and_then(|s| s.parse().ok()).unwrap_or(1.0);
    let flip = a.get(2).is_some_and(|s| s == "1");
    let runs: u64 = a.get(3).and_then(|s| s.parse().ok()).unwrap_or(100);
    let jitter: f64 = a.get(4).and_then(|s| s.parse().ok()).unwrap_or(0.0);
    let profile = Profile::automode();
    let mut line = format!("spin x{scale} flip {flip} jitter {jitter}:");
    for tau in [10, 35] {
        let text = format!("selector {{ exploration(tau = {tau}) }}");
        let Ok(tree) = bt_grammar::parse_and_check(&text) else {
            return;
        };
        let program = Program::new(&tree, profile);
        let mut scores = Vec::new();
        for seed in 1..=runs {
            let mut cfg = RunConfig::new(MissionKind::MarkerAggregation, seed);
            cfg.profile = profile;
            if let Some(n) = std::env::var("ROBOTS").ok().and_then(|s| s.parse().ok()) {
                cfg.robots = n;
            }
            let mut c = Probe {
                inner: TreeController::new(&program, &Interpreter, seed, cfg.robots),
                scale,
                flip,
                jitter,
                rng: swarm_sim::rng::stream(seed, swarm_sim::rng::Purpose::Control, 99),
                turning: vec![(false, 1.0); cfg.robots],
            };
            match simulate(&cfg, &mut c, &mut ()) {
                Ok(r) => scores.push(r.objective),
                Err(e) => eprintln!("seed {seed}: {e:?}"),
            }
        }
        let k = scores.len() as f64;
        // Scaled to 20 robots, so that other swarm sizes compare per robot.
        let n: f64 = std::env::var("ROBOTS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(20.0);
        scores.iter_mut().for_each(|s| *s *= 20.0 / n);
        let mean = scores.iter().sum::<f64>() / k;
        let sd = (scores.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
        line += &format!("  tau {tau}: {mean:7.1} ± {:5.1} (se)", sd / k.sqrt());
    }
    println!("{line}");
}
