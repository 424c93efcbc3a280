//! Interpreter throughput: control steps per second of a MARKER AGGREGATION
//! reference-style tree on synthetic sensor readings: 20 robots, each of the 19 others heard
//! with probability 0.075 per tick (the design noise's 15 % delivery × about half the swarm
//! in range and line of sight; ~15 messages in the 11-tick buffer), 20 % of them with
//! signal 1 (so meeting runs most ticks), a black patch now and then, walls now and then.
//!
//! Run with `cargo bench -p bt-runtime --bench tick`. Wall times are best of 5; on a loaded
//! machine count instructions instead: `BTC_BENCH_STEPS=100000 valgrind --tool=callgrind …`.

use bt_runtime::{Interpreter, Profile, Program, RabPacket, RawSensors, Robot, TickEngine};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;

const TREE: &str = "selector {
    sequence { black_floor(beta = 1.0) emit_signal(s = 1) }
    sequence { receiving_signal(s = 1) meeting(s = 1, dmin = 10.0, alpha = 3.0) }
    exploration(tau = 50)
}";

const ROBOTS: u16 = 20;
const FRAMES: usize = 4096;

fn frames(seed: u64) -> Vec<RawSensors> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut on_black = false;
    (0..FRAMES)
        .map(|_| {
            let mut s = RawSensors::default();
            if rng.random_bool(0.1) {
                for p in &mut s.proximity {
                    *p = rng.random::<f64>();
                }
            }
            if rng.random_bool(0.02) {
                on_black = !on_black;
            }
            let g = if on_black { 0.0 } else { 0.5 };
            for v in &mut s.ground {
                *v = (g + rng.random_range(-0.05..0.05f64)).clamp(0.0, 1.0);
            }
            for sender in 1..ROBOTS {
                if rng.random_bool(0.15 * 0.5) {
                    s.packets.push(RabPacket {
                        sender,
                        range_cm: rng.random_range(0.0..63.0),
                        bearing: rng.random_range(-3.1..3.1),
                        signal: if rng.random_bool(0.2) { 1 } else { 0 },
                    });
                }
            }
            s
        })
        .collect()
}

fn bench<F: FnMut(usize)>(name: &str, steps: usize, mut f: F) {
    // Warm-up.
    for i in 0..steps / 10 {
        f(i);
    }
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for i in 0..steps {
            f(i);
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!(
        "{name:<34} {:>8.1} ns/step  {:>6.2} M steps/s  (best of 5 × {steps})",
        best * 1e9 / steps as f64,
        steps as f64 / best / 1e6
    );
}

fn main() {
    let tree = match bt_grammar::parse_and_check(TREE) {
        Ok(t) => t,
        Err(p) => {
            eprintln!("bench tree rejected: {p:?}");
            std::process::exit(1);
        }
    };
    let frames = frames(1);
    for profile in [Profile::paper(), Profile::automode()] {
        let engine = Interpreter::new(Program::new(&tree, profile));
        let program = engine.program();
        let mut robots: Vec<Robot> = (0..ROBOTS)
            .map(|id| Robot::new(program, id, 1000 + id as u64))
            .collect();
        // BTC_BENCH_STEPS shortens the run (e.g. under valgrind for instruction counts).
        let steps = std::env::var("BTC_BENCH_STEPS")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(2_000_000usize);
        println!("profile {}", profile.name);
        // BTC_BENCH_ONLY=control runs only the first section (for instruction counts).
        let only_control = std::env::var("BTC_BENCH_ONLY").is_ok_and(|v| v == "control");
        bench("control_step (view + tick)", steps, |i| {
            let r = &mut robots[i % ROBOTS as usize];
            let a = r.control_step(&engine, &frames[i % FRAMES]);
            black_box(a);
        });
        if only_control {
            continue;
        }
        bench("view update only", steps, |i| {
            let r = &mut robots[i % ROBOTS as usize];
            let id = r.id();
            r.view_mut().update(id, &frames[i % FRAMES]);
        });
        bench("tick only", steps, |i| {
            let r = &mut robots[i % ROBOTS as usize];
            black_box(engine.tick(r));
        });
        // One MARKER AGGREGATION run's worth of control: 20 robots × 2500 ticks.
        let t = Instant::now();
        for tick in 0..2500 {
            for r in robots.iter_mut() {
                black_box(r.control_step(&engine, &frames[(tick * 7 + r.id() as usize) % FRAMES]));
            }
        }
        println!(
            "20 robots × 2500 ticks (one run)   {:>8.3} ms",
            t.elapsed().as_secs_f64() * 1e3
        );
    }
}
