//! Issue 8 probe: would wheel noise with memory explain why ARGoS's `exploration(tau = 35)`
//! scores higher on MARKER AGGREGATION, while tau = 10 agrees, and why ARGoS's per-seed
//! scores of the two correlate (r = 0.54) when btc's do not?
//!
//! `wheel_noise_memory MODE runs` with MODE `tick` (a fresh N(0, 0.05) factor per wheel
//! per tick: ARGoS's epuck_wheels actuator, and btc), `change` (a fresh factor only when
//! the commanded speeds change, e.g. a controller that sets the wheels only on change) or
//! `fixed` (one factor per wheel per run). The noise is applied here, with the world's
//! own wheel noise off; its stream depends on (seed, robot) only, so a seed shares the
//! placement and the noise between the two trees, as in ARGoS. Diagnostic only.
use bt_runtime::{Actuators, Interpreter, Profile, Program, RawSensors};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use swarm_sim::rng::{stream, Purpose};
use swarm_sim::{simulate, Controller, MissionKind, RunConfig, TreeController};

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Tick,
    Change,
    Fixed,
}

struct Noisy<'a> {
    inner: TreeController<'a, Interpreter>,
    mode: Mode,
    rng: Vec<ChaCha8Rng>,
    /// Per robot: the last command and the factors applied to it.
    last: Vec<(f64, f64, f64, f64)>,
}

impl Controller for Noisy<'_> {
    fn control(&mut self, robot: usize, tick: u32, sensors: &RawSensors) -> Actuators {
        let mut a = self.inner.control(robot, tick, sensors);
        let (l0, r0, fl, fr) = self.last[robot];
        let redraw = match self.mode {
            Mode::Tick => true,
            Mode::Change => l0 != a.left_cm_s || r0 != a.right_cm_s,
            Mode::Fixed => tick == 1,
        };
        let (fl, fr) = if redraw {
            let rng = &mut self.rng[robot];
            let nl: f64 = StandardNormal.sample(rng);
            let nr: f64 = StandardNormal.sample(rng);
            (1.0 + 0.05 * nl, 1.0 + 0.05 * nr)
        } else {
            (fl, fr)
        };
        self.last[robot] = (a.left_cm_s, a.right_cm_s, fl, fr);
        a.left_cm_s *= fl;
        a.right_cm_s *= fr;
        a
    }
}

fn corr(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let c: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    c / (va * vb).sqrt()
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let mode = match a.get(1).map(String::as_str) {
        Some("change") => Mode::Change,
        Some("fixed") => Mode::Fixed,
        _ => Mode::Tick,
    };
    let runs: u64 = a.get(2).and_then(|s| s.parse().ok()).unwrap_or(100);
    let profile = Profile::automode();
    let mut all = Vec::new();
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
            cfg.noise.wheels = 0.0;
            let mut c = Noisy {
                inner: TreeController::new(&program, &Interpreter, seed, cfg.robots),
                mode,
                rng: (0..cfg.robots as u64)
                    .map(|r| stream(seed, Purpose::WheelNoise, r))
                    .collect(),
                last: vec![(f64::NAN, f64::NAN, 1.0, 1.0); cfg.robots],
            };
            match simulate(&cfg, &mut c, &mut ()) {
                Ok(r) => scores.push(r.objective),
                Err(e) => eprintln!("seed {seed}: {e:?}"),
            }
        }
        let k = scores.len() as f64;
        let mean = scores.iter().sum::<f64>() / k;
        let sd = (scores.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt();
        println!(
            "tau {tau:2}: mean {mean:7.1} sd {sd:6.1} se {:5.1}",
            sd / k.sqrt()
        );
        all.push(scores);
    }
    if all.len() == 2 && all[0].len() == all[1].len() {
        println!(
            "per-seed correlation tau 10 vs 35: {:.3}",
            corr(&all[0], &all[1])
        );
    }
}
