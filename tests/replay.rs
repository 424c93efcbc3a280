//! `btc simulate --replay`: a self-contained page, small, with the run's frames.

use std::process::Command;

#[test]
fn replay_is_self_contained_and_small() {
    let dir = std::env::temp_dir().join(format!("btc-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("run.html");
    let out = Command::new(env!("CARGO_BIN_EXE_btc"))
        .args([
            "simulate",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/examples/marker-aggregation.bt"
            ),
        ])
        .args(["--mission", "marker-aggregation", "--seed", "2", "--replay"])
        .arg(&page)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.len() < 2_000_000, "{} bytes", html.len());
    assert!(
        html.contains(r#""frames":2501"#),
        "2500 ticks plus the start"
    );
    assert!(html.contains(r#""robots":20"#));
    // No network: no external scripts, styles or images.
    for needle in ["http://", "https://", "src=\"//"] {
        assert!(!html.contains(needle), "external reference {needle}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
