//! The 240 elimination test vectors produced by R irace 3.5 itself
//! (`shared/reference/irace-testvectors/elim_tests.csv`, copied into
//! `tests/data/` so that the test never depends on `shared/`): each case is a
//! complete block (row-major, rows = instances) run through irace's F-test
//! (Friedman + Conover, Wilcoxon for two), t-test, t-test-holm and
//! t-test-bonferroni, with the alive vector after the test and the p-value.

use irace::elimination::{eliminate, Block, TestType};

struct Case {
    id: usize,
    test: TestType,
    n: usize,
    k: usize,
    data: Vec<f64>,
    alive: Vec<bool>,
    p_value: f64,
}

fn load() -> Vec<Case> {
    let local = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/elim_tests.csv");
    let shared = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/reference/irace-testvectors/elim_tests.csv"
    );
    let text = std::fs::read_to_string(local)
        .or_else(|_| std::fs::read_to_string(shared))
        .expect("elim_tests.csv not found");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(unquote).collect();
    assert_eq!(
        header,
        ["case", "test", "n", "k", "data", "alive_after", "p_value"]
    );
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<String> = l.split(',').map(unquote).collect();
            assert_eq!(f.len(), 7, "bad line {l}");
            let test = TestType::from_irace_name(&f[1]).expect("test name");
            Case {
                id: f[0].parse().unwrap(),
                test,
                n: f[2].parse().unwrap(),
                k: f[3].parse().unwrap(),
                data: f[4].split(';').map(|v| v.parse().unwrap()).collect(),
                alive: f[5].split(';').map(|v| v == "1").collect(),
                p_value: f[6].parse().unwrap(),
            }
        })
        .collect()
}

fn unquote(s: &str) -> String {
    s.trim().trim_matches('"').to_string()
}

#[test]
fn all_240_elimination_vectors() {
    let cases = load();
    assert_eq!(cases.len(), 240);
    let mut failures = Vec::new();
    for c in &cases {
        assert_eq!(c.data.len(), c.n * c.k);
        let out = eliminate(c.test, &Block::new(&c.data, c.n, c.k), 0.95);
        let p_ok = if c.p_value == 0.0 {
            out.p_value == 0.0
        } else {
            ((out.p_value - c.p_value) / c.p_value).abs() <= 1e-6
        };
        if out.alive != c.alive || !p_ok {
            failures.push(format!(
                "case {} {:?} n={} k={}: alive {:?} want {:?}; p {} want {}",
                c.id, c.test, c.n, c.k, out.alive, c.alive, out.p_value, c.p_value
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn every_test_type_is_covered() {
    let cases = load();
    for t in [
        TestType::FTest,
        TestType::TTest,
        TestType::TTestHolm,
        TestType::TTestBonferroni,
    ] {
        assert_eq!(cases.iter().filter(|c| c.test == t).count(), 60);
    }
}
