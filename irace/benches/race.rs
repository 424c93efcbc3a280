//! irace's own overhead per experiment (sampling, racing, tests,
//! bookkeeping) with a trivial evaluator, budget 20 000.
//!
//! `cargo bench -p irace --bench race`
//!
//! R irace 3.5 needs about 0.4–1.9 ms per experiment for this kind of task.

use irace::{Irace, Job, Parameter, ParameterSpace, Scenario};
use std::time::Instant;

fn bench(name: &str, space: &ParameterSpace, budget: u64, seeds: u64) {
    let sc = Scenario {
        instances: 100,
        ..Scenario::new(budget)
    };
    let mut total_exp = 0;
    let mut calls = 0usize;
    let t0 = Instant::now();
    for seed in 1..=seeds {
        // Trivial evaluator: a cheap function of the values and the seed.
        let mut f = |jobs: &[Job<'_>]| -> Vec<f64> {
            calls += 1;
            jobs.iter()
                .map(|j| {
                    let s: f64 = j
                        .configuration
                        .values
                        .iter()
                        .filter_map(|v| v.as_f64())
                        .sum();
                    (s * 0.01).sin() + (j.seed % 1000) as f64 * 1e-4
                })
                .collect()
        };
        let res = Irace::new(space, &sc).run(seed, &mut f).unwrap();
        assert!(res.log.experiments_used <= budget);
        total_exp += res.log.experiments_used;
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "{name:<28} budget {budget:>6}  {seeds} runs  {:>8.3} s  {:>7.2} µs per experiment  ({:.1} jobs per batch)",
        dt,
        dt * 1e6 / total_exp as f64,
        total_exp as f64 / calls as f64
    );
}

fn main() {
    let bench_space = ParameterSpace::parse(
        "algo \"--algo \" c (a, b, c)\nn \"--n \" i (1, 100)\nx \"--x \" r (-5.0, 5.0)\n\
         y \"--y \" r (0.0, 10.0) | algo == \"b\"\n",
    )
    .unwrap();
    bench("4 parameters (spec bench)", &bench_space, 20_000, 5);
    let mut params = Vec::new();
    for i in 0..10 {
        params.push(Parameter::categorical(
            &format!("c{i}"),
            "",
            &["a", "b", "c", "d"],
        ));
        params.push(
            Parameter::real(&format!("r{i}"), "", -10.0, 10.0)
                .when(&format!("c{i} %in% c(\"a\", \"b\")"))
                .unwrap(),
        );
        params.push(Parameter::integer_log(&format!("i{i}"), "", 1, 1000));
    }
    let big = ParameterSpace::new(params, vec![]).unwrap();
    bench("30 parameters, conditional", &big, 20_000, 3);
}
