//! The same seed gives the same run as before the compact genome: these digests were
//! recorded with the `bt_grammar::Tree` individuals (before the compact genome) and hold every
//! generation's log, the final population (texts and fitnesses) and the memo, so any change
//! in an operator's draws, their order or their effect shows up here.
//!
//! A digest is taken over the search state, not over the checkpoint's layout: keys sorted,
//! and without the `budget` fields (the budget has since moved from the configuration into
//! the evaluator, and the loop into `bt_eval::generational`). The search digests were
//! recorded on the code whose full-JSON digests were the ones recorded with the `Tree`
//! individuals (commit "gp same_draws: also digest the search state").

use bt_eval::contract::distinct_modules;
use bt_eval::{CachedEvaluator, Evaluator, FnEvaluator};
use bt_gp::{GpConfig, GpRun, MutationRates, SeedSchedule};
use bt_grammar::Tree;

/// FNV-1a over the bytes: stable across platforms and Rust versions.
fn fnv(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The JSON of `v` with the keys of every object sorted and the `budget` fields left out.
fn search_state(v: &serde_json::Value, out: &mut String) {
    use serde_json::Value;
    match v {
        Value::Object(m) => {
            let mut keys: Vec<&String> = m.keys().filter(|k| *k != "budget").collect();
            keys.sort();
            out.push('{');
            for (i, k) in keys.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String(k.clone()).to_string());
                out.push(':');
                search_state(&m[k], out);
            }
            out.push('}');
        }
        Value::Array(a) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                search_state(x, out);
            }
            out.push(']');
        }
        other => out.push_str(&other.to_string()),
    }
}

/// The digest of the checkpoint's search state after `cfg` has run from `seed` to its end,
/// on an evaluator with `budget` (none: the generation limit ends the run).
fn digest(
    cfg: &GpConfig,
    budget: Option<u64>,
    seed: u64,
    fit: fn(&Tree, u64) -> f64,
) -> (u64, String) {
    let plain = FnEvaluator(fit);
    let cached = CachedEvaluator::new(FnEvaluator(fit)).with_budget(budget.unwrap_or(0));
    let ev: &dyn Evaluator = if budget.is_some() { &cached } else { &plain };
    let mut r = GpRun::new(cfg, seed).unwrap();
    while r.step(ev).is_some() {}
    let json = serde_json::to_string(&r.checkpoint()).unwrap();
    let mut state = String::new();
    search_state(&serde_json::from_str(&json).unwrap(), &mut state);
    (fnv(&state), r.result().unwrap().best_text)
}

fn text_length(t: &Tree, _: u64) -> f64 {
    bt_grammar::print_one_line(t).len() as f64
}

#[test]
fn the_bench_run_is_unchanged() {
    let mut cfg = GpConfig::default();
    cfg.run.seeds_per_evaluation = 1;
    cfg.run.max_generations = Some(500);
    let got = digest(&cfg, None, 0, text_length);
    println!("{got:?}");
    assert_eq!(got.0, 14200386716333682501);
}

#[test]
fn a_run_with_every_mutation_often_is_unchanged() {
    let mut cfg = GpConfig {
        p_subtree: 0.3,
        p_crossover: 0.6,
        mutation: MutationRates {
            uniform: 0.5,
            shrink: 0.5,
            node_replacement: 0.7,
            ephemeral: 0.9,
        },
        ..GpConfig::default()
    };
    cfg.run.seeds_per_evaluation = 3;
    let got = digest(&cfg, Some(30_000), 17, distinct_modules);
    println!("{got:?}");
    assert_eq!(got.0, 16414074841459628839);
}

#[test]
fn a_run_with_fixed_seeds_and_its_memo_is_unchanged() {
    let mut cfg = GpConfig::default();
    cfg.run.seeds_per_evaluation = 2;
    cfg.run.seed_schedule = SeedSchedule::Fixed;
    cfg.run.max_generations = Some(300);
    let got = digest(&cfg, Some(4_000), 5, distinct_modules);
    println!("{got:?}");
    assert_eq!(got.0, 9281366789412893458);
}

/// Each operator applied 20 000 times to a drifting population from one seed: the digest
/// of every result's text and of whether it changed.
fn operator_digest(op: usize) -> u64 {
    use bt_gp::gen::half_and_half;
    use bt_gp::{ops, Genome, TreeShape};
    use rand::{Rng, SeedableRng};
    const SHAPE: TreeShape = TreeShape { p_subtree: 0.5 };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(40 + op as u64);
    let mut pop: Vec<Genome> = (0..30).map(|_| half_and_half(&mut rng, SHAPE)).collect();
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for i in 0..20_000 {
        let x = rng.random_range(0..pop.len());
        let y = (x + 1 + rng.random_range(0..pop.len() - 1)) % pop.len();
        let (mut a, mut b) = (pop[x], pop[y]);
        let changed = match op {
            0 => ops::crossover(&mut rng, &mut a, &mut b),
            1 => ops::uniform(&mut rng, &mut a, SHAPE),
            2 => ops::shrink(&mut rng, &mut a),
            3 => ops::node_replacement(&mut rng, &mut a),
            _ => ops::ephemeral(&mut rng, &mut a),
        };
        let text = format!(
            "{changed} {} {}",
            bt_grammar::print_one_line(&a.to_tree()),
            bt_grammar::print_one_line(&b.to_tree())
        );
        h = fnv(&format!("{h}{text}"));
        pop[x] = a;
        pop[y] = b;
        if i % 7 == 0 {
            let k = rng.random_range(0..pop.len());
            pop[k] = half_and_half(&mut rng, SHAPE);
        }
    }
    h
}

#[test]
fn every_operator_makes_the_same_draws() {
    let got: Vec<u64> = (0..5).map(operator_digest).collect();
    println!("{got:?}");
    assert_eq!(
        got,
        [
            6164825952480223309,
            3994403061560557378,
            8577578521832904363,
            10213871761117572983,
            17818967500583966010
        ]
    );
}
