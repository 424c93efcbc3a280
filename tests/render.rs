//! `btc render` on every example: valid SVG and dot, every node drawn.

use std::process::Command;

fn examples() -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut dirs = vec![std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples"
    ))];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).expect("examples/").flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "bt") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn renders_every_example() {
    let files = examples();
    assert!(files.len() >= 5, "expected the examples, found {files:?}");
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let tree = bt_grammar::parse_and_check(&text).expect("examples are valid");
        let nodes = tree.root.size();
        for (format, needle) in [("svg", "<rect x="), ("dot", "[label=")] {
            let out = Command::new(env!("CARGO_BIN_EXE_btc"))
                .args(["render", f.to_str().unwrap(), "--format", format])
                .output()
                .expect("run btc render");
            assert!(
                out.status.success(),
                "{}: {}",
                f.display(),
                String::from_utf8_lossy(&out.stderr)
            );
            let s = String::from_utf8(out.stdout).unwrap();
            assert_eq!(s.matches(needle).count(), nodes, "{} {format}", f.display());
        }
    }
}

#[test]
fn render_greys_out_dead_nodes() {
    let dir = std::env::temp_dir().join(format!("btc-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("dead.bt");
    std::fs::write(&f, "selector { exploration(tau = 5) stop }\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_btc"))
        .args(["render", f.to_str().unwrap(), "-o"])
        .arg(dir.join("t.svg"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let svg = std::fs::read_to_string(dir.join("t.svg")).unwrap();
    assert!(svg.contains("never ticked"));
    assert_eq!(
        svg.matches("never ticked").count(),
        1,
        "only `stop` is dead"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_rejects_invalid_tree() {
    let out = Command::new(env!("CARGO_BIN_EXE_btc"))
        .args(["render", "-"])
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}
