//! The calibration table of `tests/calibration.rs`, without building the whole CLI:
//! `cargo run -p swarm-sim --release --example calib [SEEDS]` (btc over seeds 1..=SEEDS,
//! default 30 as in the test; ARGoS's side is always its 30 seeds).
#[allow(dead_code)]
#[path = "../../tests/calibration.rs"]
mod calibration;

fn main() {
    let seeds = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(30);
    let verdict = calibration::calibration_table_over(seeds);
    let rows = &verdict.disagreeing;
    let pairs = if rows.len() == 1 { "pair" } else { "pairs" };
    println!("{} {pairs} disagree row by row: {rows:?}", rows.len());
    println!("family-wise (Holm, 5 %): {:?}", verdict.family_wise);
}
