//! The replay page in a real browser: headless Chromium opens a replay of a real run with
//! `#play` (which presses the play button), lets virtual time run, and the test reads the
//! page's own report from the DOM (tick shown, pixels painted, script errors) and checks the
//! screenshot is not blank.
//!
//! Needs Debian's `chromium` (`/usr/bin/chromium`, installed by `.ci/run`). Without it the
//! test fails under CI (`CI` set); elsewhere `viz/build.rs` marks it ignored, so
//! `cargo test` lists it as "ignored, chromium not installed (apt-get install chromium)".

use std::path::{Path, PathBuf};
use std::process::Command;

fn chromium() -> Option<PathBuf> {
    let candidates = [
        std::env::var("CHROMIUM").unwrap_or_default(),
        "/usr/bin/chromium".into(),
        "/usr/bin/chromium-browser".into(),
    ];
    candidates
        .into_iter()
        .filter(|c| !c.is_empty())
        .map(PathBuf::from)
        .find(|p| p.exists())
}

fn replay_file(dir: &Path, ticks: u32) -> PathBuf {
    let tree = bt_grammar::parse_and_check(
        "selector { sequence { black_floor(beta = 1.0) emit_signal(s = 1) } \
         sequence { receiving_signal(s = 1) meeting(s = 1, dmin = 10.0, alpha = 3.0) } \
         exploration(tau = 50) }",
    )
    .expect("valid tree");
    let profile = bt_runtime::Profile::paper();
    let engine = bt_runtime::Interpreter::new(bt_runtime::Program::new(&tree, profile));
    let mut cfg = swarm_sim::RunConfig::new(swarm_sim::MissionKind::MarkerAggregation, 7);
    cfg.ticks = ticks;
    let (_, trace) = swarm_sim::run_traced(&engine, &cfg).expect("run");
    let scene = bt_viz::replay::Scene {
        title: "marker-aggregation seed 7",
        mission: cfg.mission.mission(),
        arena: cfg.arena(),
        robot_radius: swarm_sim::arena::ROBOT_RADIUS,
    };
    let html = bt_viz::replay::html(&scene, &trace);
    let path = dir.join("replay.html");
    std::fs::write(&path, html).expect("write replay");
    path
}

fn browser_args(profile_dir: &Path) -> Vec<String> {
    [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--window-size=960,720",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain(std::iter::once(format!(
        "--user-data-dir={}",
        profile_dir.display()
    )))
    .collect()
}

fn attr(dom: &str, name: &str) -> Option<String> {
    let key = format!("{name}=\"");
    let start = dom.find(&key)? + key.len();
    let end = dom[start..].find('"')? + start;
    Some(dom[start..end].to_string())
}

#[test]
#[cfg_attr(
    no_chromium,
    ignore = "chromium not installed (apt-get install chromium)"
)]
fn replay_plays_in_headless_chromium() {
    let Some(chrome) = chromium() else {
        panic!(
            "chromium not found (set CHROMIUM, or apt-get install chromium; .ci/run installs it)"
        );
    };
    let dir = std::env::temp_dir().join(format!("btc-browser-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let page = replay_file(&dir, 600);
    let size = std::fs::metadata(&page).expect("replay exists").len();
    assert!(size < 2_000_000, "replay too large: {size} bytes");
    let url = format!("file://{}#play", page.display());

    // The DOM after five virtual seconds of play: the tick counter must have advanced.
    let out = Command::new(&chrome)
        .args(browser_args(&dir.join("p1")))
        .args(["--virtual-time-budget=5000", "--dump-dom", &url])
        .output()
        .expect("run chromium");
    let dom = String::from_utf8_lossy(&out.stdout);
    let tick: u32 = attr(&dom, "data-tick")
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| {
            panic!(
                "no data-tick in DOM; stderr: {}",
                String::from_utf8_lossy(&out.stderr)
            )
        });
    let painted: u32 = attr(&dom, "data-painted")
        .and_then(|t| t.parse().ok())
        .unwrap_or(0);
    let error = attr(&dom, "data-error").unwrap_or_default();
    assert_eq!(error, "", "the page threw");
    // Five virtual seconds at the default 5x speed: 250 ticks (10 per second at 1x).
    assert!(
        tick >= 100,
        "tick counter did not advance after play: {tick}"
    );
    assert!(
        painted > 1000,
        "the arena was not drawn: {painted} painted samples"
    );

    // A screenshot that is not blank: a PNG with many distinct bytes is a drawn page.
    let shot = dir.join("shot.png");
    let status = Command::new(&chrome)
        .args(browser_args(&dir.join("p2")))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("run chromium");
    assert!(
        status.status.success() || shot.exists(),
        "screenshot failed"
    );
    let png = std::fs::read(&shot).expect("screenshot written");
    assert_eq!(&png[1..4], b"PNG");
    assert!(
        png.len() > 20_000,
        "screenshot looks blank ({} bytes)",
        png.len()
    );
    if let Ok(keep) = std::env::var("BTC_KEEP_SCREENSHOT") {
        let _ = std::fs::copy(&shot, keep);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
