//! The Cedrata parameter file is a committed golden file: `btc design --emit-parameters`
//! and R irace see exactly these bytes, and btc's irace reads them back to the space the
//! crate builds directly.

const GOLDEN: &str = include_str!("data/parameters.txt");

#[test]
fn the_parameter_file_is_the_golden_file() {
    let text = bt_cedrata::parameter_file();
    if text != GOLDEN {
        let line = text
            .lines()
            .zip(GOLDEN.lines())
            .position(|(a, b)| a != b)
            .map_or(text.lines().count().min(GOLDEN.lines().count()), |i| i);
        panic!(
            "the parameter file differs from tests/data/parameters.txt at line {}:\n  now:    {:?}\n  golden: {:?}",
            line + 1,
            text.lines().nth(line),
            GOLDEN.lines().nth(line)
        );
    }
}

#[test]
fn the_golden_file_reads_back_to_the_space() {
    let parsed = irace::ParameterSpace::parse(GOLDEN).expect("irace reads the golden file");
    assert!(parsed == *bt_cedrata::space());
    assert_eq!(parsed.params(), bt_cedrata::space().params());
}
