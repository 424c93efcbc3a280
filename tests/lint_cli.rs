//! End-to-end: `btc lint` as a process. Hand-built trees with known dead nodes — after a
//! running action in a sequence or a selector, after an always-succeeding node in a
//! selector, after an always-failing node in a sequence, inside memory nodes, whole dead
//! subtrees, profile-dependent cases, trees with none — must report `dead-node` exactly at
//! the expected nodes (the topmost dead node of each dead subtree, never its descendants),
//! at the right line:column. A `^` in a case marks where a dead node starts (it is removed
//! before the file is written).

use std::path::PathBuf;
use std::process::{Command, Output};

/// (profile, source with `^` before each expected dead node).
const CASES: &[(&str, &str)] = &[
    // 1. After a running action in a sequence.
    ("paper", "sequence {\n    exploration(tau = 5)\n    ^stop\n}\n"),
    // 2. After a running action in a selector.
    ("paper", "selector {\n    stop\n    ^exploration(tau = 5)\n}\n"),
    // 3. Every later sibling is dead, each reported.
    ("paper", "sequence {\n    stop\n    ^exploration(tau = 5)\n    ^emit_signal(s = 1)\n}\n"),
    // 4. After an always-succeeding condition in a selector.
    ("paper", "selector {\n    fixed_probability(beta = 1.0)\n    ^stop\n}\n"),
    // 5. After emit_signal (always succeeds) in a selector.
    ("paper", "selector {\n    emit_signal(s = 2)\n    ^stop\n}\n"),
    // 6. After a never-succeeding floor condition in a sequence.
    ("paper", "sequence {\n    black_floor(beta = 0.0)\n    ^stop\n}\n"),
    // 7. After an always-failing condition in a sequence.
    ("paper", "sequence {\n    fixed_probability(beta = 0.0)\n    ^exploration(tau = 9)\n}\n"),
    // 8. grouping with nmin = 0 never fails: a selector stops at it.
    ("paper", "selector {\n    grouping(nmin = 0, nmax = 4, alpha = 2.0)\n    ^stop\n}\n"),
    // 9. isolation with nmin = 0 never succeeds: a sequence stops at it.
    ("paper", "sequence {\n    isolation(nmin = 0, nmax = 4, alpha = 2.0)\n    ^stop\n}\n"),
    // 10. sequence* behind a running action.
    ("paper", "sequence* {\n    exploration(tau = 5)\n    ^stop\n}\n"),
    // 11. selector* behind a running action.
    ("paper", "selector* {\n    stop\n    ^exploration(tau = 5)\n}\n"),
    // 12. A whole dead subtree: only its top is reported.
    ("paper", "sequence {\n    exploration(tau = 5)\n    ^selector {\n        black_floor(beta = 0.5)\n        stop\n    }\n}\n"),
    // 13. Dead inside a live subtree.
    ("paper", "selector {\n    sequence {\n        fixed_probability(beta = 0.0)\n        ^exploration(tau = 1)\n    }\n    stop\n}\n"),
    // 14. Inside nested memory nodes, and behind them.
    ("paper", "sequence* {\n    selector* {\n        stop\n        ^black_floor(beta = 0.5)\n    }\n    ^exploration(tau = 3)\n}\n"),
    // 15. A subtree that always runs blocks the rest.
    ("paper", "selector {\n    sequence {\n        emit_signal(s = 1)\n        stop\n    }\n    ^exploration(tau = 5)\n}\n"),
    // 16. A subtree that always succeeds blocks a selector.
    ("paper", "selector {\n    sequence {\n        emit_signal(s = 1)\n        fixed_probability(beta = 1.0)\n    }\n    ^stop\n}\n"),
    // 17. Dead in a subtree, but the subtree itself succeeds and the sequence goes on.
    ("paper", "sequence {\n    selector {\n        fixed_probability(beta = 1.0)\n        ^stop\n    }\n    exploration(tau = 5)\n}\n"),
    // 18. automode: selector* succeeds when all fail, so it never fails: stop is dead...
    ("automode", "selector {\n    selector* {\n        black_floor(beta = 0.5)\n    }\n    ^stop\n}\n"),
    // 19. ...and in the paper profile it is live.
    ("paper", "selector {\n    selector* {\n        black_floor(beta = 0.5)\n    }\n    stop\n}\n"),
    // 20. paper: selector* of an always-failing child fails, the sequence stops...
    ("paper", "sequence {\n    selector* {\n        fixed_probability(beta = 0.0)\n    }\n    ^exploration(tau = 5)\n}\n"),
    // 21. ...automode: it succeeds, exploration is live.
    ("automode", "sequence {\n    selector* {\n        fixed_probability(beta = 0.0)\n    }\n    exploration(tau = 5)\n}\n"),
    // 22. None: the marker-aggregation design.
    ("paper", "selector {\n    sequence {\n        black_floor(beta = 1.0)\n        emit_signal(s = 1)\n    }\n    sequence {\n        receiving_signal(s = 1)\n        meeting(s = 1, dmin = 10.0, alpha = 3.0)\n    }\n    exploration(tau = 50)\n}\n"),
    // 23. None: always-failing conditions in a selector do not block it.
    ("paper", "selector {\n    black_floor(beta = 0.0)\n    fixed_probability(beta = 0.0)\n    stop\n}\n"),
    // 24. None: actions that can succeed, fail and run.
    ("paper", "sequence {\n    acknowledgement(s = 1, tmax = 5)\n    meeting(s = any, dmin = 5.0, alpha = 1.0)\n    stop\n}\n"),
    // 25. None: grouping with nmin > 0 can fail, a selector goes on.
    ("automode", "selector {\n    grouping(nmin = 2, nmax = 4, alpha = 2.0)\n    exploration(tau = 5)\n}\n"),
    // 26. Memory never lets a node reach past a child that never succeeds.
    ("paper", "sequence* {\n    grouping(nmin = 1, nmax = 3, alpha = 1.0)\n    exploration(tau = 4)\n    ^stop\n}\n"),
];

fn write_case(i: usize, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("btc-lint-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("case{i}.bt"));
    std::fs::write(&path, text).expect("write case");
    path
}

fn btc(args: &[&str], file: &PathBuf) -> Output {
    Command::new(env!("CARGO_BIN_EXE_btc"))
        .args(args)
        .arg(file)
        .output()
        .expect("run btc")
}

/// 1-based line and column of a byte offset.
fn line_col(text: &str, at: usize) -> (u64, u64) {
    let before = &text[..at];
    let line = before.matches('\n').count() as u64 + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() as u64 + 1)
}

/// The (line, column) of every `dead-node` in `btc lint --format json` output.
fn dead_nodes(stdout: &[u8]) -> Vec<(u64, u64)> {
    String::from_utf8_lossy(stdout)
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).expect("JSON line"))
        .filter(|v| v["code"] == "dead-node")
        .map(|v| {
            assert_eq!(v["severity"], "warning");
            (
                v["line"].as_u64().unwrap_or(0),
                v["column"].as_u64().unwrap_or(0),
            )
        })
        .collect()
}

#[test]
fn dead_nodes_are_reported_exactly() {
    for (i, (profile, marked)) in CASES.iter().enumerate() {
        let text = marked.replace('^', "");
        let mut expected = Vec::new();
        for (removed, (at, _)) in marked.match_indices('^').enumerate() {
            expected.push(line_col(&text, at - removed));
        }
        let path = write_case(i, &text);
        let out = btc(&["lint", "--format", "json", "--profile", profile], &path);
        assert_eq!(out.status.code(), Some(0), "case {}: {:?}", i + 1, out);
        assert_eq!(
            dead_nodes(&out.stdout),
            expected,
            "case {} ({profile}):\n{text}\n{}",
            i + 1,
            String::from_utf8_lossy(&out.stdout)
        );
    }
}

#[test]
fn human_output_names_the_cause_and_deny_warnings_fails() {
    let text = "sequence {\n    exploration(tau = 5)\n    stop\n}\n";
    let path = write_case(100, text);
    let out = btc(&["lint"], &path);
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("warning[dead-node]"), "{err}");
    assert!(
        err.contains("never ticked: `exploration` at 2:5 always returns running, so this `sequence` never reaches its next child"),
        "{err}"
    );
    assert!(err.contains(":3:5"), "label at 3:5: {err}");
    assert!(err.contains("1 warning in 1 file"), "{err}");

    let out = btc(&["lint", "--deny", "warnings"], &path);
    assert_eq!(out.status.code(), Some(1));

    // A clean tree passes --deny warnings.
    let clean = write_case(
        101,
        "selector {\n    black_floor(beta = 0.5)\n    exploration(tau = 5)\n}\n",
    );
    let out = btc(&["lint", "--deny", "warnings"], &clean);
    assert_eq!(out.status.code(), Some(0), "{:?}", out);
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn other_findings_have_their_own_codes() {
    let text = "sequence* {\n    fixed_probability(beta = 1.0)\n    emit_signal(s = 1)\n    grey_floor(beta = 0.5)\n}\n";
    let path = write_case(102, text);
    let out = btc(&["lint", "--format", "json"], &path);
    let codes: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).expect("JSON");
            format!(
                "{}@{}:{}",
                v["code"].as_str().unwrap_or(""),
                v["line"],
                v["column"]
            )
        })
        .collect();
    assert_eq!(
        codes,
        [
            "robot-never-moves@1:1",
            "memory-unused@1:1",
            "constant-condition@2:5",
            "condition-outcome-irrelevant@4:5"
        ]
    );
}

#[test]
fn invalid_trees_exit_1_and_unreadable_files_exit_2() {
    let bad = write_case(103, "sequence {\n    exploration(tau = 0)\n}\n");
    let out = btc(&["lint", "--format", "json"], &bad);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("\"severity\":\"error\""));
    let missing = PathBuf::from("/nonexistent/btc-lint.bt");
    assert_eq!(btc(&["lint"], &missing).status.code(), Some(2));
    let out = btc(&["lint", "--profile", "nope"], &bad);
    assert_eq!(out.status.code(), Some(2));
}
