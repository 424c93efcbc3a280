//! Marks the replay's browser test as ignored, with its reason, where Chromium is missing,
//! so `cargo test` shows "ignored, chromium not installed" instead of hiding a skip inside a
//! passing test. Under CI (`CI` set) the test always runs and fails without Chromium.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(no_chromium)");
    println!("cargo::rerun-if-env-changed=CHROMIUM");
    println!("cargo::rerun-if-env-changed=CI");
    let candidates = [
        std::env::var("CHROMIUM").unwrap_or_default(),
        "/usr/bin/chromium".into(),
        "/usr/bin/chromium-browser".into(),
    ];
    let mut found = false;
    for c in candidates.iter().filter(|c| !c.is_empty()) {
        // A path that does not exist makes cargo rerun this script on every build, so
        // installing Chromium later is noticed.
        println!("cargo::rerun-if-changed={c}");
        found |= std::path::Path::new(c).exists();
    }
    if !found && std::env::var_os("CI").is_none() {
        println!("cargo::rustc-cfg=no_chromium");
    }
}
