//! End-to-end: every file under `examples/` passes `btc check` and `btc fmt --check`;
//! between them the hand-written examples use all 14 modules and all 4 control nodes; the
//! calibration trees are exactly those of the reference calibration set.

use bt_grammar::{ModuleId, NodeKind};
use std::path::{Path, PathBuf};
use std::process::Command;

fn bt_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("read examples")
        .map(|e| e.expect("entry").path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            bt_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "bt") {
            out.push(p);
        }
    }
}

fn examples() -> Vec<PathBuf> {
    let mut v = Vec::new();
    bt_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples"),
        &mut v,
    );
    assert!(v.len() >= 13, "{v:?}");
    v
}

#[test]
fn all_examples_check_and_are_formatted() {
    let files = examples();
    for sub in [&["check"][..], &["fmt", "--check"][..]] {
        let out = Command::new(env!("CARGO_BIN_EXE_btc"))
            .args(sub)
            .args(&files)
            .output()
            .expect("run btc");
        assert_eq!(
            out.status.code(),
            Some(0),
            "btc {sub:?}: {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read");
        assert!(
            text.starts_with("// "),
            "{} starts with a strategy comment",
            f.display()
        );
    }
}

#[test]
fn examples_cover_every_module_and_control_node() {
    let mut modules = std::collections::HashSet::new();
    let mut controls = std::collections::HashSet::new();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    for f in examples()
        .iter()
        .filter(|f| f.parent() == Some(dir.as_path()))
    {
        let t = bt_grammar::parse_and_check(&std::fs::read_to_string(f).expect("read"))
            .expect("valid example");
        t.root.walk(&mut |n| match &n.kind {
            NodeKind::Leaf(l) => {
                modules.insert(l.module);
            }
            NodeKind::Control { kind, .. } => {
                controls.insert(*kind);
            }
        });
    }
    for m in ModuleId::ALL {
        assert!(modules.contains(&m), "no example uses `{m}`");
    }
    assert_eq!(controls.len(), 4);
}

#[test]
fn calibration_trees_are_the_reference_set() {
    // The one-line forms of reference/argos-scores/trees.md.
    let want = [
        ("explore-t10", "selector { exploration(tau = 10) }"),
        ("black-latch", "sequence* { selector { black_floor(beta = 1.0) exploration(tau = 25) } stop }"),
        ("grey-walk", "sequence { grey_floor(beta = 1.0) exploration(tau = 30) }"),
        ("group-nc", "selector { sequence { black_floor(beta = 1.0) stop } sequence* { neighborhood_count(eta = 3.0, xi = 1) grouping(nmin = 0, nmax = 3, alpha = 5.0) } exploration(tau = 50) }"),
        ("isolate-inc", "selector* { sequence { black_floor(beta = 0.8) stop } sequence { inverted_neighborhood_count(eta = 2.0, xi = 2) exploration(tau = 40) } isolation(nmin = 1, nmax = 10, alpha = 3.0) }"),
        ("meeting-marker", "selector { sequence { black_floor(beta = 1.0) emit_signal(s = 1) } sequence { receiving_signal(s = 1) meeting(s = 1, dmin = 10.0, alpha = 3.0) } exploration(tau = 60) }"),
        ("stop-forward", "selector { sequence { white_floor(beta = 1.0) emit_signal(s = 2) } sequence { receiving_signal(s = 2) emit_signal(s = 2) } exploration(tau = 35) }"),
        ("ack-halo", "selector { sequence { black_floor(beta = 1.0) emit_signal(s = 3) } sequence* { receiving_signal(s = 3) acknowledgement(s = 4, tmax = 20) } exploration(tau = 70) }"),
    ];
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/calibration");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .expect("calibration dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut expected: Vec<_> = want.iter().map(|(n, _)| format!("{n}.bt")).collect();
    expected.sort();
    assert_eq!(names, expected, "exactly the eight calibration trees");
    for (name, one_line) in want {
        let text = std::fs::read_to_string(dir.join(format!("{name}.bt"))).expect("read");
        let t = bt_grammar::parse_and_check(&text).expect("valid");
        assert_eq!(bt_grammar::print_one_line(&t), one_line, "{name}");
    }
}
