//! Simulator benchmark (`cargo bench -p swarm-sim`): robot-ticks per second on one core, the
//! wall time of one 2500-tick 20-robot MARKER AGGREGATION run, runs per second on all
//! cores, the share of time per phase, and scaling at constant density (20, 100, 1000
//! robots in arenas scaled by √(n/20), so the robots per m² stay those of the paper).

use bt_eval::cpu_time::{load_average, thread_cpu};
use bt_runtime::{Interpreter, Profile, Program, TickEngine};
use std::time::{Duration, Instant};
use swarm_sim::{run, run_batch, simulate_timed, MissionKind, RunConfig, Sensing, TreeController};

/// The marker-aggregation reference design (examples/marker-aggregation.bt).
const TREE: &str = "selector { sequence { black_floor(beta = 1.0) emit_signal(s = 1) } \
    sequence { receiving_signal(s = 1) meeting(s = 1, dmin = 10.0, alpha = 3.0) } exploration(tau = 50) }";

/// A tree without communication (black_floor, stop, exploration): it reads ground and
/// proximity, never messages or the neighbour count.
const SILENT: &str = "selector { sequence { black_floor(beta = 1.0) stop } exploration(tau = 50) }";

/// Mean CPU time (or wall time where schedstat is missing) of one run over seeds 1..=9:
/// the total over the 9 runs, since schedstat advances in scheduler ticks (4 ms here),
/// too coarse for a single run.
fn one_run(engine: &Interpreter, cfg: &RunConfig) -> Duration {
    let _ = run(engine, cfg);
    let c0 = thread_cpu();
    let t = Instant::now();
    for s in 1..=9 {
        std::hint::black_box(run(engine, &cfg.with_seed(s)).expect("run"));
    }
    match (c0, thread_cpu()) {
        (Some(a), Some(b)) => (b - a) / 9,
        _ => t.elapsed() / 9,
    }
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let tree = bt_grammar::parse_and_check(TREE).expect("reference tree");
    let engine = Interpreter::new(Program::new(&tree, Profile::paper()));
    let cfg = RunConfig::new(MissionKind::MarkerAggregation, 1);

    // One run, single-threaded: wall time, median of 15; CPU time, mean of the 15 (the
    // total over the runs: schedstat advances in scheduler ticks, too coarse for one run).
    let _ = run(&engine, &cfg);
    let c0 = thread_cpu();
    let times: Vec<Duration> = (1..=15)
        .map(|s| {
            let t = Instant::now();
            let r = run(&engine, &cfg.with_seed(s)).expect("run");
            std::hint::black_box(r);
            t.elapsed()
        })
        .collect();
    let cpu_one = match (c0, thread_cpu()) {
        (Some(a), Some(b)) => Some((b - a) / 15),
        _ => None,
    };
    let one = median(times);
    println!("load average (1, 5, 15 min): {}", load_average());
    if let Some(c) = cpu_one {
        println!(
            "one run, CPU time of the thread: {:.2} ms (mean of 15)",
            c.as_secs_f64() * 1e3
        );
    }
    let robot_ticks = (cfg.robots as f64) * cfg.ticks as f64;
    println!(
        "one run (20 robots, 2500 ticks, marker-aggregation, 1 thread): {:.2} ms wall (median of 15)",
        one.as_secs_f64() * 1e3
    );
    // On a shared machine the CPU time is the figure that does not depend on the load.
    let per_run = cpu_one.unwrap_or(one);
    println!(
        "robot-ticks per second, 1 thread: {:.2} M (from the {} time)",
        robot_ticks / per_run.as_secs_f64() / 1e6,
        if cpu_one.is_some() { "CPU" } else { "wall" }
    );

    // Phase shares.
    let mut acc = swarm_sim::PhaseTimes::default();
    for s in 1..=5 {
        let mut c = TreeController::new(&engine, s, cfg.robots);
        let (_, t) = simulate_timed(&cfg.with_seed(s), &mut c).expect("run");
        acc.sense += t.sense;
        acc.control += t.control;
        acc.physics += t.physics;
        acc.score += t.score;
    }
    let total = (acc.sense + acc.control + acc.physics + acc.score).as_secs_f64();
    println!(
        "phase shares (wall clock per phase, 5 runs): sense {:.0} %, control {:.0} %, physics {:.0} %, score {:.0} %",
        100.0 * acc.sense.as_secs_f64() / total,
        100.0 * acc.control.as_secs_f64() / total,
        100.0 * acc.physics.as_secs_f64() / total,
        100.0 * acc.score.as_secs_f64() / total
    );

    // All cores.
    let threads = rayon::current_num_threads();
    let seeds: Vec<u64> = (1..=(8 * threads as u64)).collect();
    let t = Instant::now();
    let r = run_batch(&engine, &cfg, &seeds);
    let el = t.elapsed().as_secs_f64();
    assert!(r.iter().all(|r| r.is_ok()));
    println!(
        "runs per second on {threads} threads: {:.1}",
        seeds.len() as f64 / el
    );

    // Sensing proportional to need: a tree without communication, every sensor computed
    // and only those its modules read.
    let silent = Interpreter::new(Program::new(
        &bt_grammar::parse_and_check(SILENT).expect("silent tree"),
        Profile::paper(),
    ));
    let all = one_run(&silent, &cfg);
    let masked = one_run(
        &silent,
        &RunConfig {
            sensing: Sensing::of_program(silent.program()),
            ..cfg
        },
    );
    println!(
        "tree without communication, one run (CPU, mean of 9): all sensors {:.2} ms, \
         only proximity and ground {:.2} ms ({:.1}× faster)",
        all.as_secs_f64() * 1e3,
        masked.as_secs_f64() * 1e3,
        all.as_secs_f64() / masked.as_secs_f64()
    );

    // Constant density.
    // Each size runs enough seeds for 500 000 robot-ticks: schedstat's figure for the
    // running thread lags by up to a scheduler tick (a few ms), which would dominate a
    // single 20-robot run of 500 ticks.
    println!("constant density (500 ticks × seeds, arena apothem × √(n/20), CPU time):");
    for n in [20usize, 100, 1000] {
        let mut c = cfg;
        c.robots = n;
        c.ticks = 500;
        c.arena_scale = (n as f64 / 20.0).sqrt();
        let seeds = (500_000 / (n * c.ticks as usize)).max(1) as u64;
        let mut ph = swarm_sim::PhaseTimes::default();
        let c0 = thread_cpu();
        let t = Instant::now();
        for seed in 1..=seeds {
            let mut ctl = TreeController::new(&engine, seed, n);
            let (_, p) = simulate_timed(&c.with_seed(seed), &mut ctl)
                .expect("placement at constant density");
            ph.sense += p.sense;
            ph.control += p.control;
            ph.physics += p.physics;
        }
        let wall = t.elapsed().as_secs_f64();
        // The phases are timed by the wall clock; scaled to the CPU time when known, so
        // that time other processes held the core is not counted.
        let el = match (c0, thread_cpu()) {
            (Some(a), Some(b)) => (b - a).as_secs_f64(),
            _ => wall,
        };
        let k = el / wall;
        let rt = (n * c.ticks as usize) as f64 * seeds as f64;
        println!(
            "  {n:>5} robots ({seeds:>2} seeds): {:>7.1} ns per robot-tick (sense {:.1}, control {:.1}, physics {:.1})",
            el / rt * 1e9,
            k * ph.sense.as_secs_f64() / rt * 1e9,
            k * ph.control.as_secs_f64() / rt * 1e9,
            k * ph.physics.as_secs_f64() / rt * 1e9
        );
    }
    println!("load average at the end: {}", load_average());
}
