//! End-to-end: every Cedrata and parameter rule, one fixture each
//! (`tests/fixtures/check/`), checked through the `btc` process. Each rejected file must
//! exit 1 and report the rule's code at the line:column of the offending node or value.

use std::path::PathBuf;
use std::process::Command;

mod common;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/check")
        .join(name)
}

/// Runs `btc check --format json FIXTURE`: the exit code and (code, line, column) of
/// every diagnostic.
fn check_json(name: &str) -> (i32, Vec<(String, u64, u64)>) {
    let out = Command::new(env!("CARGO_BIN_EXE_btc"))
        .args(["check", "--format", "json"])
        .arg(fixture(name))
        .output()
        .expect("run btc");
    let stdout = String::from_utf8(out.stdout).expect("utf-8 JSON");
    let diags = stdout
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("one JSON object per line");
            for key in ["file", "severity", "message", "start", "end", "notes"] {
                assert!(v.get(key).is_some(), "missing `{key}` in {l}");
            }
            (
                v["code"].as_str().unwrap_or_default().to_string(),
                v["line"].as_u64().unwrap_or(0),
                v["column"].as_u64().unwrap_or(0),
            )
        })
        .collect();
    (out.status.code().unwrap_or(-1), diags)
}

/// Asserts that the fixture is rejected with exactly one error `code` at `line:column`.
fn rejects(name: &str, code: &str, line: u64, column: u64) {
    let (status, diags) = check_json(name);
    assert_eq!(status, 1, "{name}: exit code");
    assert_eq!(
        diags,
        vec![(code.to_string(), line, column)],
        "{name}: diagnostics"
    );
}

#[test]
fn depth_4_points_at_the_level_3_control_node() {
    rejects("depth-4.bt", "too-deep", 4, 9);
}

#[test]
fn four_children_points_at_the_fourth() {
    rejects("four-children.bt", "too-many-children", 6, 5);
}

#[test]
fn zero_children() {
    rejects("no-children.bt", "no-children", 3, 5);
}

#[test]
fn five_actions_points_at_the_fifth() {
    rejects("five-actions.bt", "too-many-actions", 10, 9);
}

#[test]
fn five_conditions_points_at_the_fifth() {
    rejects("five-conditions.bt", "too-many-conditions", 10, 9);
}

#[test]
fn leaf_at_the_root() {
    rejects("leaf-at-root.bt", "leaf-at-root", 2, 1);
}

#[test]
fn tau_zero_is_out_of_domain() {
    rejects("tau-zero.bt", "out-of-domain", 3, 23);
}

#[test]
fn beta_above_one_is_out_of_domain() {
    rejects("beta-1.5.bt", "out-of-domain", 3, 24);
}

#[test]
fn nmin_greater_than_nmax() {
    rejects("nmin-gt-nmax.bt", "nmin-greater-than-nmax", 3, 21);
}

#[test]
fn signal_seven_is_out_of_domain() {
    rejects("signal-7.bt", "out-of-domain", 3, 21);
}

#[test]
fn emit_signal_any_is_not_allowed() {
    rejects("emit-any.bt", "any-not-allowed", 4, 21);
}

#[test]
fn unknown_module_with_suggestion() {
    rejects("unknown-module.bt", "unknown-module", 3, 5);
    let out = Command::new(env!("CARGO_BIN_EXE_btc"))
        .arg("check")
        .arg(fixture("unknown-module.bt"))
        .output()
        .expect("run btc");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("did you mean `exploration`?"), "{stderr}");
}

#[test]
fn control_node_of_another_tool_with_suggestion() {
    // Used to be "expected end of file, found `{`" at the brace.
    rejects("other-tool-control.bt", "unknown-control-node", 2, 1);
    let out = Command::new(env!("CARGO_BIN_EXE_btc"))
        .arg("check")
        .arg(fixture("other-tool-control.bt"))
        .output()
        .expect("run btc");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("error[unknown-control-node]: unknown control node `Fallback`"),
        "{stderr}"
    );
    assert!(stderr.contains("did you mean `selector`?"), "{stderr}");
    assert!(!stderr.contains("found `{`"), "{stderr}");
    // Nested, in lower case: the same error at the inner name.
    let out = common::btc(&["check", "-"], b"selector { fallback { stop } }");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr.contains("unknown control node `fallback`"),
        "{stderr}"
    );
    assert!(stderr.contains("<stdin>:1:12"), "{stderr}");
    assert!(stderr.contains("did you mean `selector`?"), "{stderr}");
}

#[test]
fn unknown_parameter_with_suggestion() {
    rejects("unknown-parameter.bt", "unknown-parameter", 3, 17);
    let out = Command::new(env!("CARGO_BIN_EXE_btc"))
        .arg("check")
        .arg(fixture("unknown-parameter.bt"))
        .output()
        .expect("run btc");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("did you mean `tau`?"), "{stderr}");
}

#[test]
fn duplicate_parameter_points_at_the_second() {
    rejects("duplicate-parameter.bt", "duplicate-parameter", 3, 27);
}

#[test]
fn integer_parameter_rejects_a_real() {
    rejects("tau-2.5.bt", "expected-integer", 3, 23);
}

#[test]
fn missing_brace_points_at_the_unclosed_node() {
    rejects("missing-brace.bt", "syntax-error", 3, 5);
    let out = Command::new(env!("CARGO_BIN_EXE_btc"))
        .arg("check")
        .arg(fixture("missing-brace.bt"))
        .output()
        .expect("run btc");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("expected `}`"), "{stderr}");
    assert!(!stderr.contains("Rule::"), "no raw pest dump: {stderr}");
}

#[test]
fn thirty_digit_numbers_are_domain_errors() {
    let (status, diags) = check_json("thirty-digits.bt");
    assert_eq!(status, 1);
    let codes: Vec<_> = diags.iter().map(|d| d.0.as_str()).collect();
    assert_eq!(codes, ["out-of-domain"], "{diags:?}");
    // The 30-decimal beta is a valid real: only tau is out of range.
    assert_eq!((diags[0].1, diags[0].2), (3, 23));
}

#[test]
fn three_independent_errors_are_all_reported() {
    let (status, diags) = check_json("three-errors.bt");
    assert_eq!(status, 1);
    assert_eq!(
        diags,
        vec![
            ("out-of-domain".to_string(), 3, 23),
            ("unknown-module".to_string(), 5, 9),
            ("no-children".to_string(), 8, 5),
        ]
    );
}

#[test]
fn human_format_shows_file_line_column_source_and_caret() {
    let out = Command::new(env!("CARGO_BIN_EXE_btc"))
        .arg("check")
        .arg(fixture("tau-zero.bt"))
        .output()
        .expect("run btc");
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("error[out-of-domain]"), "{stderr}");
    assert!(stderr.contains("tau-zero.bt:3:23"), "{stderr}");
    assert!(stderr.contains("exploration(tau = 0)"), "{stderr}");
    assert!(stderr.contains('^'), "{stderr}");
    assert!(stderr.contains("an integer from 1 to 100"), "{stderr}");
    assert!(out.stdout.is_empty(), "human diagnostics go to stderr");
}
