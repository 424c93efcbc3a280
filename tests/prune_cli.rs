//! End-to-end: `btc prune` prints the canonical tree without its never-ticked nodes, with
//! the comments of the nodes it keeps; the output is a valid tree and a fixpoint (pruning
//! it again changes nothing).

mod common;
use common::btc;

const DEAD: &str = "// explores forever: the rest is never ticked\nsequence {\n    exploration(tau = 5)\n    selector {\n        black_floor(beta = 0.5)\n        stop\n    }\n    emit_signal(s = 1)\n}\n";

#[test]
fn removes_dead_nodes_and_is_a_fixpoint() {
    let out = btc(&["prune", "-"], DEAD.as_bytes());
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let pruned = String::from_utf8(out.stdout).expect("utf-8");
    assert_eq!(
        pruned,
        "// explores forever: the rest is never ticked\nsequence {\n    exploration(tau = 5)\n}\n"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("removed 4 never-ticked nodes"), "{err}");

    // Prune again: nothing changes.
    let again = btc(&["prune", "-"], pruned.as_bytes());
    assert_eq!(String::from_utf8_lossy(&again.stdout), pruned);
    assert!(String::from_utf8_lossy(&again.stderr).contains("removed 0 never-ticked nodes"));

    // The result is a valid Cedrata tree.
    let check = btc(&["check", "-"], pruned.as_bytes());
    assert_eq!(check.status.code(), Some(0), "{check:?}");
}

/// `prune -o FILE` used to print without any comment, erasing the user's notes.
#[test]
fn keeps_the_comments_of_the_nodes_it_keeps() {
    let src = "\
// MARKER: stop on black, explore elsewhere.
selector { // root
    // on the marker
    sequence* { // unwrapped: only one child is ever ticked
        black_floor(beta = 0.5) // the condition
        // closing note
    }
    // the default
    exploration(tau = 5) // never ends
    // below is never ticked
    stop // dead
    // last words
} // end

// footer
";
    let out = btc(&["prune", "-", "--quiet"], src.as_bytes());
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let pruned = String::from_utf8(out.stdout).expect("utf-8");
    assert_eq!(
        pruned,
        "\
// MARKER: stop on black, explore elsewhere.
selector { // root
    // on the marker
    // unwrapped: only one child is ever ticked
    black_floor(beta = 0.5) // the condition
    // closing note
    // the default
    exploration(tau = 5) // never ends
    // last words
} // end

// footer
"
    );
    // Pruning again, and formatting, change nothing.
    let again = btc(&["prune", "-", "--quiet"], pruned.as_bytes());
    assert_eq!(String::from_utf8_lossy(&again.stdout), pruned);
    let fmt = btc(&["fmt", "-"], pruned.as_bytes());
    assert_eq!(String::from_utf8_lossy(&fmt.stdout), pruned);
}

#[test]
fn the_profile_decides_what_is_dead() {
    let src = "selector {\n    selector* {\n        black_floor(beta = 0.5)\n    }\n    stop\n}\n";
    let paper = btc(&["prune", "-", "--quiet"], src.as_bytes());
    assert_eq!(
        String::from_utf8_lossy(&paper.stdout),
        "selector {\n    black_floor(beta = 0.5)\n    stop\n}\n"
    );
    // automode: selector* never fails (quirk 1), so stop is dead; the root selector is left
    // with one child and is replaced by it, but that single-child selector* is kept: its
    // child can fail, which it turns into success.
    let automode = btc(
        &["prune", "-", "--quiet", "--profile", "automode"],
        src.as_bytes(),
    );
    assert_eq!(
        String::from_utf8_lossy(&automode.stdout),
        "selector* {\n    black_floor(beta = 0.5)\n}\n"
    );
    assert!(automode.stderr.is_empty());
}

#[test]
fn writes_a_file_and_rejects_invalid_trees() {
    let dir = std::env::temp_dir().join(format!("btc-prune-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out_path = dir.join("pruned.bt");
    let out = btc(
        &["prune", "-", "-o", out_path.to_str().expect("utf-8 path")],
        DEAD.as_bytes(),
    );
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stdout.is_empty());
    assert_eq!(
        std::fs::read_to_string(&out_path).expect("written"),
        "// explores forever: the rest is never ticked\nsequence {\n    exploration(tau = 5)\n}\n"
    );

    let bad = btc(&["prune", "-"], b"sequence { exploration(tau = 0) }");
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("error"));
    assert_eq!(
        btc(&["prune", "-", "--profile", "x"], DEAD.as_bytes())
            .status
            .code(),
        Some(2)
    );
}

#[test]
fn examples_are_already_pruned_or_shrink() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    for entry in std::fs::read_dir(dir).expect("examples") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|e| e != "bt") {
            continue;
        }
        let p = path.to_str().expect("utf-8 path");
        let out = btc(&["prune", p, "--quiet"], b"");
        assert_eq!(out.status.code(), Some(0), "{p}: {out:?}");
        let pruned = String::from_utf8(out.stdout).expect("utf-8");
        let again = btc(&["prune", "-", "--quiet"], pruned.as_bytes());
        assert_eq!(String::from_utf8_lossy(&again.stdout), pruned, "{p}");
    }
}
