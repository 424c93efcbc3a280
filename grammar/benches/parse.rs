//! Parse + check time (`cargo bench -p bt-grammar --bench parse`).
//!
//! A Cedrata tree has at most 15 nodes, so a 1 MB `.bt` file is either mostly comments
//! (valid) or a huge invalid tree. Both are measured, plus a missing `}` at the end of 1 MB
//! (the failure path: pest, then the syntax diagnoser) and the small trees GE parses by
//! the million. Target: under 100 ms per 1 MB.

use bt_grammar::random::random_tree;
use rand::SeedableRng;
use std::time::{Duration, Instant};

const MB: usize = 1 << 20;

/// On-CPU time of this thread (Linux `schedstat`), so that figures taken on a busy machine
/// still mean something; `None` elsewhere.
fn cpu_time() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}

/// Runs `f` `n` times; the minimum and median wall time and the median on-CPU time.
fn time(n: usize, mut f: impl FnMut()) -> (Duration, Duration, Option<Duration>) {
    let mut wall = Vec::with_capacity(n);
    let mut cpu = Vec::with_capacity(n);
    for _ in 0..n {
        let (t, c) = (Instant::now(), cpu_time());
        f();
        wall.push(t.elapsed());
        if let (Some(a), Some(b)) = (c, cpu_time()) {
            cpu.push(b.saturating_sub(a));
        }
    }
    wall.sort();
    cpu.sort();
    (wall[0], wall[n / 2], cpu.get(n / 2).copied())
}

fn report(name: &str, bytes: usize, n: usize, f: impl FnMut()) {
    let (min, median, cpu) = time(n, f);
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "{name:<40} {:>7.1} KB  wall min {:>8.2} ms  median {:>8.2} ms  cpu median {:>8.2} ms",
        bytes as f64 / 1024.0,
        ms(min),
        ms(median),
        cpu.map_or(f64::NAN, ms),
    );
}

fn main() {
    // 1 MB, valid: the marker-aggregation tree with a comment block before every node.
    let block =
        "// A long explanation of the strategy, repeated to make a large file.\n".repeat(40);
    let nodes = [
        "selector {",
        "sequence {",
        "black_floor(beta = 1.0)",
        "emit_signal(s = 1)",
        "}",
        "sequence {",
        "receiving_signal(s = 1)",
        "meeting(s = 1, dmin = 10.0, alpha = 3.0)",
        "}",
        "exploration(tau = 50)",
        "}",
    ];
    let reps = MB / (block.len() * nodes.len()) + 1;
    let mut commented = String::new();
    for n in nodes {
        for _ in 0..reps {
            commented.push_str(&block);
        }
        commented.push_str(n);
        commented.push('\n');
    }
    assert!(bt_grammar::parse_and_check(&commented).is_ok());
    report("valid, comment-heavy (1 MB)", commented.len(), 21, || {
        let _ = bt_grammar::parse_and_check(&commented);
    });

    // 1 MB, invalid: one control node with ~48 000 leaves, each out of domain.
    let mut invalid = String::from("selector {\n");
    while invalid.len() < MB {
        invalid.push_str("    exploration(tau = 0)\n");
    }
    invalid.push_str("}\n");
    let n_errors = bt_grammar::parse_and_check(&invalid)
        .err()
        .map_or(0, |p| p.len());
    assert!(n_errors > 40_000, "{n_errors}");
    report(
        &format!("invalid, {n_errors} errors (1 MB)"),
        invalid.len(),
        11,
        || {
            let _ = bt_grammar::parse_and_check(&invalid);
        },
    );

    report("  of which parse only (1 MB)", invalid.len(), 11, || {
        let _ = bt_grammar::parse(&invalid);
    });
    let syntax = bt_grammar::parse(&invalid).expect("parses");
    report("  of which check only (1 MB)", invalid.len(), 11, || {
        let _ = bt_grammar::check(&syntax);
    });

    // Half the size, half the errors: the time must halve too (error collection and
    // parsing are linear, not quadratic).
    let mut half = String::from("selector {\n");
    while half.len() < MB / 2 {
        half.push_str("    exploration(tau = 0)\n");
    }
    half.push_str("}\n");
    let half_errors = bt_grammar::parse_and_check(&half)
        .err()
        .map_or(0, |p| p.len());
    assert!(half_errors * 2 >= n_errors - 2, "{half_errors} {n_errors}");
    report(
        &format!("invalid, {half_errors} errors (0.5 MB)"),
        half.len(),
        11,
        || {
            let _ = bt_grammar::parse_and_check(&half);
        },
    );

    // 1 MB with the last `}` missing: pest fails at the end, then the diagnoser runs.
    let unclosed = &invalid[..invalid.len() - 2];
    assert!(bt_grammar::parse(unclosed).is_err());
    report("syntax error at the end (1 MB)", unclosed.len(), 11, || {
        let _ = bt_grammar::parse(unclosed);
    });

    // Small trees, as GE and the irace encoding produce them.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let texts: Vec<String> = (0..1000)
        .map(|_| bt_grammar::print_one_line(&random_tree(&mut rng)))
        .collect();
    let total: usize = texts.iter().map(String::len).sum();
    let (_, median, cpu) = time(11, || {
        for t in &texts {
            let _ = bt_grammar::parse_and_check(t);
        }
    });
    println!(
        "{:<40} {:>7.1} B   wall median {:>6.2} µs per tree, cpu median {:>6.2} µs per tree",
        "1000 random trees, one line each",
        total as f64 / 1000.0,
        median.as_secs_f64() * 1e6 / 1000.0,
        cpu.map_or(f64::NAN, |c| c.as_secs_f64() * 1e6 / 1000.0)
    );
}
