//! Simulator benchmark (`cargo bench -p swarm-sim`): robot-ticks per second on one core, the
//! wall time of one 2500-tick 20-robot MARKER AGGREGATION run, runs per second on all
//! cores, the share of time per phase, and scaling at constant density (20, 100, 1000
//! robots in arenas scaled by √(n/20), so the robots per m² stay those of the paper).

use bt_runtime::{Interpreter, Profile, Program};
use std::time::{Duration, Instant};
use swarm_sim::{run, run_batch, simulate_timed, MissionKind, RunConfig, Sensing, TreeController};

/// The marker-aggregation reference design (examples/marker-aggregation.bt).
const TREE: &str = "selector { sequence { black_floor(beta = 1.0) emit_signal(s = 1) } \
    sequence { receiving_signal(s = 1) meeting(s = 1, dmin = 10.0, alpha = 3.0) } exploration(tau = 50) }";

/// Time this thread spent on a CPU (Linux `schedstat`): on a loaded machine wall time
/// also counts the time other processes held the core.
fn thread_cpu() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// The system's load average, as `/proc/loadavg` gives it (or "unknown").
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|| "unknown".into())
}

/// A tree without communication (black_floor, stop, exploration): it reads ground and
/// proximity, never messages or the neighbour count.
const SILENT: &str = "selector { sequence { black_floor(beta = 1.0) stop } exploration(tau = 50) }";

/// Median CPU time (or wall time where schedstat is missing) of one run over seeds 1..=9.
fn one_run(program: &Program, cfg: &RunConfig) -> Duration {
    let _ = run(program, &Interpreter, cfg);
    median(
        (1..=9)
            .map(|s| {
                let c0 = thread_cpu();
                let t = Instant::now();
                std::hint::black_box(run(program, &Interpreter, &cfg.with_seed(s)).expect("run"));
                match (c0, thread_cpu()) {
                    (Some(a), Some(b)) => b - a,
                    _ => t.elapsed(),
                }
            })
            .collect(),
    )
}

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let tree = bt_grammar::parse_and_check(TREE).expect("reference tree");
    let program = Program::new(&tree, Profile::paper());
    let cfg = RunConfig::new(MissionKind::MarkerAggregation, 1);

    // One run, single-threaded: median of 15.
    let _ = run(&program, &Interpreter, &cfg);
    let mut cpu = Vec::new();
    let times: Vec<Duration> = (1..=15)
        .map(|s| {
            let c0 = thread_cpu();
            let t = Instant::now();
            let r = run(&program, &Interpreter, &cfg.with_seed(s)).expect("run");
            std::hint::black_box(r);
            let el = t.elapsed();
            if let (Some(a), Some(b)) = (c0, thread_cpu()) {
                cpu.push(b - a);
            }
            el
        })
        .collect();
    let one = median(times);
    println!("load average (1, 5, 15 min): {}", load_average());
    let cpu_one = (!cpu.is_empty()).then(|| median(cpu));
    if let Some(c) = cpu_one {
        println!(
            "one run, CPU time of the thread: {:.2} ms (median of 15)",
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
        let mut c = TreeController::new(&program, &Interpreter, s, cfg.robots);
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
    let r = run_batch(&program, &Interpreter, &cfg, &seeds);
    let el = t.elapsed().as_secs_f64();
    assert!(r.iter().all(|r| r.is_ok()));
    println!(
        "runs per second on {threads} threads: {:.1}",
        seeds.len() as f64 / el
    );

    // Sensing proportional to need: a tree without communication, every sensor computed
    // and only those its modules read.
    let silent = Program::new(
        &bt_grammar::parse_and_check(SILENT).expect("silent tree"),
        Profile::paper(),
    );
    let all = one_run(&silent, &cfg);
    let masked = one_run(
        &silent,
        &RunConfig {
            sensing: Sensing::of_program(&silent),
            ..cfg
        },
    );
    println!(
        "tree without communication, one run (CPU, median of 9): all sensors {:.2} ms, \
         only proximity and ground {:.2} ms ({:.1}× faster)",
        all.as_secs_f64() * 1e3,
        masked.as_secs_f64() * 1e3,
        all.as_secs_f64() / masked.as_secs_f64()
    );

    // Constant density.
    println!("constant density (500 ticks, arena apothem × √(n/20), CPU time):");
    for n in [20usize, 100, 1000] {
        let mut c = cfg;
        c.robots = n;
        c.ticks = 500;
        c.arena_scale = (n as f64 / 20.0).sqrt();
        let mut ctl = TreeController::new(&program, &Interpreter, 1, n);
        let c0 = thread_cpu();
        let t = Instant::now();
        let (_, ph) = simulate_timed(&c, &mut ctl).expect("placement at constant density");
        let wall = t.elapsed().as_secs_f64();
        // The phases are timed by the wall clock; scaled to the run's CPU time when known,
        // so that time other processes held the core is not counted.
        let el = match (c0, thread_cpu()) {
            (Some(a), Some(b)) => (b - a).as_secs_f64(),
            _ => wall,
        };
        let k = el / wall;
        let rt = (n * c.ticks as usize) as f64;
        println!(
            "  {n:>5} robots: {:>8.1} ns per robot-tick (sense {:.1}, control {:.1}, physics {:.1})",
            el / rt * 1e9,
            k * ph.sense.as_secs_f64() / rt * 1e9,
            k * ph.control.as_secs_f64() / rt * 1e9,
            k * ph.physics.as_secs_f64() / rt * 1e9
        );
    }
    println!("load average at the end: {}", load_average());
}
