//! Behavioural tests of the simulator over 20 seeds (issue 8 acceptance), paper profile,
//! design noise, 20 robots × 2500 ticks.

use bt_runtime::{Interpreter, Profile, Program};
use swarm_sim::{run_batch, MissionKind, RunConfig};

const SEEDS: u64 = 20;

fn objectives(src: &str, mission: MissionKind) -> Vec<f64> {
    objectives_over(src, mission, SEEDS)
}

fn objectives_over(src: &str, mission: MissionKind, n: u64) -> Vec<f64> {
    let tree = bt_grammar::parse_and_check(src).expect("test tree must check");
    let engine = Interpreter::new(Program::new(&tree, Profile::paper()));
    let seeds: Vec<u64> = (1..=n).collect();
    run_batch(&engine, &RunConfig::new(mission, 1), &seeds)
        .into_iter()
        .map(|r| r.expect("placement").objective)
        .collect()
}

fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    (m, sd / n.sqrt())
}

/// `a` clearly above `b`, seed by seed: runs with the same seed start from the same
/// placement (the placement stream does not depend on the tree), so the comparison is
/// paired. Clearly = the mean paired difference is positive, at least 4 of its standard
/// errors, and at least 10 % of |mean b|.
fn assert_clearly_above(a: &[f64], b: &[f64], what: &str) {
    assert_above(a, b, 4.0, what)
}

/// `a` above `b` by `k` standard errors of the paired difference and 10 % of |mean b|.
fn assert_above(a: &[f64], b: &[f64], k: f64, what: &str) {
    let d: Vec<f64> = a.iter().zip(b).map(|(a, b)| a - b).collect();
    let (md, sd) = mean_se(&d);
    let (ma, _) = mean_se(a);
    let (mb, _) = mean_se(b);
    assert!(
        md > k * sd && md > 0.1 * mb.abs(),
        "{what}: {ma:.1} vs {mb:.1}, paired difference {md:.1} ± {sd:.1} (se)"
    );
}

#[test]
fn marker_aggregation_stop_on_black_beats_exploring_and_stopping() {
    let m = MissionKind::MarkerAggregation;
    let latch = objectives(
        "selector { sequence { black_floor(beta = 1.0) stop } exploration(tau = 50) }",
        m,
    );
    let explore = objectives("selector { exploration(tau = 50) }", m);
    let stop = objectives("selector { stop }", m);
    assert_clearly_above(&latch, &explore, "stop-on-black vs exploration");
    // Against `stop`, 20 seeds show the order but cannot show it clearly: with noisy
    // ground sensors the filtered reading drops from black to grey in ~16 % of ticks (each
    // value is < 0.03 with p = 0.8 and 11 of 15 are needed), the robot then explores a
    // step, and explorers push stopped robots off the marker (the contact solver lets a
    // 1.5 N drive shove a standing e-puck), while `stop` keeps the ~11 % of robots that
    // start in the area there for the whole run; `stop`'s score varies a lot with the
    // placement. ARGoS shows the same world: `grey-walk`, the same stand-on-black logic,
    // scores 8514 there against 5228 for exploration. So: above on the 20 seeds (by 10 %
    // of stop's mean), and clearly above (4 standard errors) on 100.
    assert_above(&latch, &stop, 0.0, "stop-on-black vs stop, 20 seeds");
    let latch_100 = objectives_over(
        "selector { sequence { black_floor(beta = 1.0) stop } exploration(tau = 50) }",
        m,
        100,
    );
    let stop_100 = objectives_over("selector { stop }", m, 100);
    assert_clearly_above(&latch_100, &stop_100, "stop-on-black vs stop, 100 seeds");
    assert!(latch.iter().all(|&f| (0.0..=50_000.0).contains(&f)));
}

#[test]
fn stop_mission_standing_still_scores_exactly_zero() {
    for f in objectives("selector { stop }", MissionKind::Stop) {
        assert_eq!(f, 0.0);
    }
}

#[test]
fn stop_reference_design_beats_exploration() {
    let reference = objectives(include_str!("../examples/stop.bt"), MissionKind::Stop);
    let explore = objectives("selector { exploration(tau = 50) }", MissionKind::Stop);
    assert_clearly_above(&reference, &explore, "examples/stop.bt vs exploration");
}
