//! The calibration table of `tests/calibration.rs`, without building the whole CLI:
//! `cargo run -p swarm-sim --release --example calib`.
#[allow(dead_code)]
#[path = "../../tests/calibration.rs"]
mod calibration;

fn main() {
    let failures = calibration::calibration_table();
    println!("{} pair(s) disagree: {failures:?}", failures.len());
}
