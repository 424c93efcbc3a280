//! The JIT against the interpreter (the reference), tick by tick.
//!
//! Random valid Cedrata trees (`bt_grammar::random`, both profiles) are driven by random
//! synthetic sensor streams (`bt_runtime::testing::random_sensors`: proximity, one floor
//! colour, ~15 % of 19 senders heard with random signals) for 2 500 ticks, once through
//! the interpreter and once through the JIT, from the same seed. Every tick must give the
//! same root status, the same wheels and signal (bit for bit), the same memory slots and
//! the same state of every module; at the end both RNGs must have consumed the same draws.
//!
//! `BTC_DIFF_TREES` sets the number of trees (default 10 000, i.e. 20 000 compiled
//! programs and 100 million control steps); `BTC_DIFF_TICKS` the ticks per tree.

use bt_compiler::jit;
use bt_runtime::testing::random_sensors;
use bt_runtime::{Interpreter, Profile, Program, Robot, TickEngine};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn env(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Drives one program through both engines; `Err` says where they first differ.
fn differ(program: &Program, seed: u64, ticks: usize) -> Result<(), String> {
    let interpreter = Interpreter::new(program.clone());
    let engine = jit::compile(program.clone()).map_err(|e| e.to_string())?;
    let id = (seed % 20) as u16;
    let mut a = Robot::new(program, id, seed);
    let mut b = Robot::new(engine.program(), id, seed);
    let mut world = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let leaves = program.leaves().len() as u32;
    for t in 0..ticks {
        let s = random_sensors(&mut world, id);
        let oa = a.control_step(&interpreter, &s);
        let ob = b.control_step(&engine, &s);
        let bits =
            |o: bt_runtime::Actuators| (o.left_cm_s.to_bits(), o.right_cm_s.to_bits(), o.signal);
        if bits(oa) != bits(ob) {
            return Err(format!("tick {t}: actuators {oa:?} vs {ob:?}"));
        }
        if a.last_status() != b.last_status() {
            return Err(format!(
                "tick {t}: status {:?} vs {:?}",
                a.last_status(),
                b.last_status()
            ));
        }
        if a.memory_slots() != b.memory_slots() {
            return Err(format!(
                "tick {t}: memory {:?} vs {:?}",
                a.memory_slots(),
                b.memory_slots()
            ));
        }
        for l in 0..leaves {
            if a.leaf_state(l) != b.leaf_state(l) {
                return Err(format!("tick {t}: state of leaf {l}"));
            }
        }
    }
    if a.rng_mut().get_word_pos() != b.rng_mut().get_word_pos() {
        return Err("different number of random draws".into());
    }
    Ok(())
}

#[test]
fn jit_agrees_with_the_interpreter_on_random_trees() {
    let trees = env("BTC_DIFF_TREES", 10_000);
    let ticks = env("BTC_DIFF_TICKS", 2_500);
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let failures: Vec<String> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                scope.spawn(move || {
                    let mut out = Vec::new();
                    for i in (w..trees).step_by(workers) {
                        let mut gen = ChaCha8Rng::seed_from_u64(i as u64);
                        let tree = bt_grammar::random::random_tree(&mut gen);
                        for profile in [Profile::paper(), Profile::automode()] {
                            let program = Program::new(&tree, profile);
                            if let Err(e) = differ(&program, i as u64, ticks) {
                                out.push(format!(
                                    "tree {i} ({}): {e}\n  {}",
                                    profile.name,
                                    bt_grammar::print_one_line(&tree)
                                ));
                            }
                        }
                    }
                    out
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|_| vec!["worker panicked".into()]))
            .collect()
    });
    assert!(
        failures.is_empty(),
        "{} of {} programs differ:\n{}",
        failures.len(),
        2 * trees,
        failures
            .iter()
            .take(10)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
}

/// Hand-picked corner cases: memory resumption at every index, the automode `selector*`,
/// constant conditions in every position, every inlined leaf.
#[test]
fn jit_agrees_on_corner_cases() {
    let trees = [
        "selector* { sequence* { fixed_probability(beta = 0.5) grouping(nmin = 1, nmax = 2, alpha = 3.0) exploration(tau = 3) } black_floor(beta = 0.9) acknowledgement(s = 2, tmax = 3) }",
        "sequence* { selector* { black_floor(beta = 0.0) white_floor(beta = 1.0) grey_floor(beta = 0.5) } selector { receiving_signal(s = any) stop } meeting(s = 2, dmin = 5.0, alpha = 2.0) }",
        "selector* { fixed_probability(beta = 0.0) fixed_probability(beta = 0.0) fixed_probability(beta = 0.0) }",
        "sequence* { fixed_probability(beta = 1.0) fixed_probability(beta = 1.0) stop }",
        "selector { neighborhood_count(eta = 20.0, xi = 0) inverted_neighborhood_count(eta = 0.0, xi = 10) isolation(nmin = 3, nmax = 5, alpha = 5.0) }",
        "sequence { emit_signal(s = 6) selector* { receiving_signal(s = 6) emit_signal(s = 3) } exploration(tau = 100) }",
    ];
    for (i, src) in trees.iter().enumerate() {
        let tree = bt_grammar::parse_and_check(src).expect("valid corner case");
        for profile in [Profile::paper(), Profile::automode()] {
            let program = Program::new(&tree, profile);
            if let Err(e) = differ(&program, 1000 + i as u64, 5000) {
                panic!("{src} ({}): {e}", profile.name);
            }
        }
    }
}
