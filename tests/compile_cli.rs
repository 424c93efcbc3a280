//! End-to-end: `btc compile` checks, prunes and JIT-compiles a tree, reporting compile time
//! and code size; `--emit clif` prints the Cranelift IR.

use std::process::Command;

fn btc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_btc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run btc")
}

#[test]
fn reports_time_and_size() {
    let out = btc(&["compile", "examples/marker-aggregation.bt"]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("bytes of machine code"), "{s}");
    assert!(s.contains("compiled in"), "{s}");
    assert!(s.contains("paper profile"), "{s}");
    assert!(
        s.contains("reads: proximity, ground, messages, random draws"),
        "{s}"
    );
}

#[test]
fn emits_clif() {
    let out = btc(&[
        "compile",
        "examples/stop.bt",
        "--emit",
        "clif",
        "--profile",
        "automode",
    ]);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let ir = String::from_utf8_lossy(&out.stdout);
    assert!(ir.contains("function "), "{ir}");
    assert!(ir.contains("; fn0 = btc_"), "{ir}");
    assert!(ir.contains("return"), "{ir}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bytes of machine code"), "{err}");
}

#[test]
fn prunes_first_and_rejects_invalid_trees() {
    let dir = std::env::temp_dir().join(format!("btc-compile-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let dead = dir.join("dead.bt");
    std::fs::write(
        &dead,
        "sequence { stop exploration(tau = 3) emit_signal(s = 1) }\n",
    )
    .expect("write");
    let out = btc(&["compile", dead.to_str().expect("utf-8")]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("4 nodes (2 after pruning)"));
    let out = btc(&["compile", dead.to_str().expect("utf-8"), "--no-prune"]);
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(report.contains("4 nodes, "), "{report}");
    assert!(
        !report.contains("after pruning"),
        "--no-prune did not prune: {report}"
    );

    let bad = dir.join("bad.bt");
    std::fs::write(&bad, "selector { }\n").expect("write");
    assert_eq!(
        btc(&["compile", bad.to_str().expect("utf-8")])
            .status
            .code(),
        Some(1)
    );
}
