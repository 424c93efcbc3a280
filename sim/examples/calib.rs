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
    let failures = calibration::calibration_table_over(seeds);
    println!("{} pair(s) disagree: {failures:?}", failures.len());
}
