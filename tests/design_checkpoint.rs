//! End-to-end: the checkpoint directory of `btc design` as a user meets it. Two runs on one
//! checkpoint: the second is refused at once (exit 2) and the first finishes unharmed; a
//! killed run leaves its lock released and is resumed; a run killed before its first
//! iteration is still an unfinished run; the "resuming" note reaches a stderr that is not
//! a terminal and the summary and log say "resumed"; a finished run removes its checkpoint
//! unless asked to keep it, a failed or interrupted one keeps it.
//!
//! Runs are tiny (GP, 4 robots, 60 ticks, 2 seeds per evaluation).

mod common;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const KILL_HOOK: &str = "BTC_DESIGN_KILL_AFTER_ITERATIONS";

/// A GP run of `budget` simulation runs (at most 50 per generation) with its log in `c.json`, hence
/// its checkpoint in `c.json.ckpt`; no `--quiet`, so notes are printed.
fn args(budget: &str) -> Vec<String> {
    [
        "design",
        "--method",
        "gp",
        "--mission",
        "marker-aggregation",
        "--seed",
        "1",
        "--budget",
        budget,
        "--seeds-per-evaluation",
        "2",
        "--ticks",
        "60",
        "--robots",
        "4",
        "--log",
        "c.json",
        "--out",
        "c.bt",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn command(dir: &Path, args: &[String], env: &[(&str, &str)]) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_btc"));
    cmd.current_dir(dir)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd
}

fn btc(dir: &Path, args: &[String], env: &[(&str, &str)]) -> Output {
    command(dir, args, env).output().expect("spawn btc")
}

fn spawn(dir: &Path, args: &[String]) -> Child {
    command(dir, args, &[]).spawn().expect("spawn btc")
}

fn with(mut args: Vec<String>, more: &[&str]) -> Vec<String> {
    args.extend(more.iter().map(|s| s.to_string()));
    args
}

fn temp_dir(tag: &str) -> PathBuf {
    common::temp_dir(&format!("btc-ckpt-{tag}"))
}

use common::text;

fn json(path: &Path) -> serde_json::Value {
    let s = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&s).expect("JSON")
}

/// The log without the fields that say how the run was split into processes.
fn search(path: &Path) -> serde_json::Value {
    let mut v = json(path);
    let o = v.as_object_mut().expect("log is an object");
    for k in ["wall_time_s", "simulations_replayed", "resumed"] {
        o.remove(k);
    }
    v
}

/// Waits until the checkpoint log exists and `ready` holds for it (a log being replaced is
/// skipped), or panics after a minute.
fn wait_for_log(path: &Path, child: &mut Child, ready: impl Fn(&serde_json::Value) -> bool) {
    let start = Instant::now();
    loop {
        if let Ok(s) = std::fs::read_to_string(path) {
            if let Ok(v) = serde_json::from_str::<serde_json::Value>(&s) {
                if ready(&v) {
                    return;
                }
            }
        }
        if let Ok(Some(status)) = child.try_wait() {
            panic!("the first run ended ({status}) before its checkpoint was ready");
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no checkpoint at {}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(ok.success(), "kill {sig}");
}

/// The log and tree of an uninterrupted, unshared run, made in `dir/reference`.
fn reference(dir: &Path, args: &[String]) -> (serde_json::Value, String) {
    let r = dir.join("reference");
    std::fs::create_dir_all(&r).expect("dir");
    let o = btc(&r, args, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let tree = std::fs::read_to_string(r.join("c.bt")).expect("c.bt");
    (search(&r.join("c.json")), tree)
}

/// Defect 1 of issue 22: a second run on a checkpoint in use destroyed the first's work.
#[test]
fn a_second_run_on_a_checkpoint_in_use_is_refused_and_the_first_finishes() {
    let d = temp_dir("concurrent");
    let first_args = args("600");
    let (want_log, want_tree) = reference(&d, &first_args);
    let mut first = spawn(&d, &first_args);
    let ckpt_log = d.join("c.json.ckpt").join("log.json");
    wait_for_log(&ckpt_log, &mut first, |_| true);
    // Hold the first run still, so it is surely running while the others try.
    signal(&first, "-STOP");
    let ckpt_dir = d.join("c.json.ckpt").display().to_string();
    for budget in ["900", "600"] {
        let second = btc(&d, &args(budget), &[]);
        assert_eq!(second.status.code(), Some(2), "{}", text(&second));
        let err = String::from_utf8_lossy(&second.stderr);
        assert!(err.contains("c.json.ckpt"), "{err}");
        assert!(err.contains("in use by another btc process"), "{err}");
        assert!(err.contains(&format!("(pid {})", first.id())), "{err}");
        assert!(err.contains("Wait for that run to end"), "{err}");
        assert!(
            err.contains("--checkpoint") && err.contains("--log"),
            "{err}"
        );
        assert!(second.stdout.is_empty(), "{}", text(&second));
        // Refused before touching anything: the first run's settings are still there.
        assert_eq!(json(&ckpt_log)["budget"], 600, "{ckpt_dir}");
    }
    // A resume of the same checkpoint is refused the same way.
    let resume = btc(&d, &with(args("600"), &["--resume"]), &[]);
    assert_eq!(resume.status.code(), Some(2), "{}", text(&resume));
    assert!(
        String::from_utf8_lossy(&resume.stderr).contains("in use by another btc process"),
        "{}",
        text(&resume)
    );
    signal(&first, "-CONT");
    let out = first.wait_with_output().expect("first run");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    // The first run ends as if it had been alone.
    assert_eq!(search(&d.join("c.json")), want_log);
    assert_eq!(
        std::fs::read_to_string(d.join("c.bt")).expect("c.bt"),
        want_tree
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// A run killed mid-run (SIGKILL) holds no lock any more: a fresh start is refused as an
/// unfinished run, `--resume` continues it and ends as an uninterrupted run. The note
/// "resuming from …" reaches a stderr that is a pipe (defect 10), and the summary and the
/// log say the run was resumed.
#[test]
fn a_killed_run_releases_its_lock_and_resumes() {
    let d = temp_dir("killed");
    let a = args("1200");
    let (want_log, want_tree) = reference(&d, &a);
    let mut first = spawn(&d, &a);
    let ckpt = d.join("c.json.ckpt");
    wait_for_log(&ckpt.join("log.json"), &mut first, |v| {
        v["iterations"].as_array().is_some_and(|i| !i.is_empty())
    });
    first.kill().expect("SIGKILL");
    let status = first.wait().expect("wait");
    assert_eq!(status.code(), None, "the run ended before it was killed");
    assert!(ckpt.join("lock").exists());
    let fresh = btc(&d, &a, &[]);
    assert_eq!(fresh.status.code(), Some(2), "{}", text(&fresh));
    let err = String::from_utf8_lossy(&fresh.stderr);
    assert!(
        err.contains("unfinished run") && err.contains("--resume"),
        "{err}"
    );
    let resumed = btc(&d, &with(a.clone(), &["--resume", "--json"]), &[]);
    assert_eq!(resumed.status.code(), Some(0), "{}", text(&resumed));
    let err = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        err.contains("resuming from c.json.ckpt ("),
        "the note is lost when stderr is not a terminal: {}",
        text(&resumed)
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&resumed.stdout).expect("one JSON line");
    assert_eq!(summary["resumed"], true, "{summary}");
    assert_eq!(json(&d.join("c.json"))["resumed"], true);
    assert_eq!(search(&d.join("c.json")), want_log);
    assert_eq!(
        std::fs::read_to_string(d.join("c.bt")).expect("c.bt"),
        want_tree
    );
    // An uninterrupted run says it was not resumed.
    assert_eq!(json(&d.join("reference").join("c.json"))["resumed"], false);
    let _ = std::fs::remove_dir_all(&d);
}

/// The "unfinished run" guard used to fire only once an iteration was logged: a run
/// killed before that was silently overwritten by the next fresh start.
#[test]
fn a_run_killed_before_its_first_iteration_is_an_unfinished_run() {
    let d = temp_dir("early");
    let a = args("150");
    let (want_log, want_tree) = reference(&d, &a);
    let killed = btc(&d, &a, &[(KILL_HOOK, "0")]);
    assert_eq!(killed.status.code(), Some(137), "{}", text(&killed));
    let ckpt_log = json(&d.join("c.json.ckpt").join("log.json"));
    assert_eq!(ckpt_log["iterations"].as_array().map(Vec::len), Some(0));
    let fresh = btc(&d, &a, &[]);
    assert_eq!(fresh.status.code(), Some(2), "{}", text(&fresh));
    let err = String::from_utf8_lossy(&fresh.stderr);
    assert!(
        err.contains("c.json.ckpt holds an unfinished run (0 iterations"),
        "{err}"
    );
    let resumed = btc(&d, &with(a, &["--resume"]), &[]);
    assert_eq!(resumed.status.code(), Some(0), "{}", text(&resumed));
    let err = String::from_utf8_lossy(&resumed.stderr);
    assert!(
        err.contains("resuming from c.json.ckpt (0 iterations checkpointed)"),
        "{}",
        text(&resumed)
    );
    let out = String::from_utf8_lossy(&resumed.stdout);
    assert!(
        out.lines().next().is_some_and(
            |l| l.ends_with("resumed (0 simulation runs replayed from the checkpoint)")
        ),
        "{out}"
    );
    assert_eq!(search(&d.join("c.json")), want_log);
    assert_eq!(
        std::fs::read_to_string(d.join("c.bt")).expect("c.bt"),
        want_tree
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Defect 12 of issue 22 (part): finished runs left their checkpoint folder behind.
#[test]
fn a_finished_run_removes_its_checkpoint_unless_asked_to_keep_it() {
    let d = temp_dir("cleanup");
    let a = args("100");
    let o = btc(&d, &a, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(
        !String::from_utf8_lossy(&o.stdout).contains("resumed"),
        "{}",
        text(&o)
    );
    let mut left: Vec<String> = std::fs::read_dir(&d)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["c.bt", "c.json"], "{}", text(&o));
    // Kept when asked.
    let kept = btc(&d, &with(a.clone(), &["--keep-checkpoint"]), &[]);
    assert_eq!(kept.status.code(), Some(0), "{}", text(&kept));
    let log = json(&d.join("c.json.ckpt").join("log.json"));
    assert_eq!(log["finished"], true);
    // An explicit --checkpoint is removed too; a directory holding other files is kept
    // with them.
    std::fs::create_dir_all(d.join("mine")).expect("dir");
    std::fs::write(d.join("mine").join("notes.txt"), "mine").expect("write");
    let o = btc(&d, &with(a.clone(), &["--checkpoint", "mine"]), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let mine: Vec<_> = std::fs::read_dir(d.join("mine"))
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(mine, ["notes.txt"]);
    // --keep-checkpoint with --no-checkpoint is a usage error.
    let o = btc(&d, &with(a, &["--keep-checkpoint", "--no-checkpoint"]), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let _ = std::fs::remove_dir_all(&d);
}

/// A run that fails or is interrupted keeps its checkpoint: a killed run (hook), and a
/// finished run whose --out cannot be written (its checkpoint holds the finished log).
#[test]
fn a_failed_or_interrupted_run_keeps_its_checkpoint() {
    let d = temp_dir("keep");
    let a = args("150");
    let killed = btc(&d, &a, &[(KILL_HOOK, "1")]);
    assert_eq!(killed.status.code(), Some(137), "{}", text(&killed));
    assert!(d.join("c.json.ckpt").join("log.json").exists());
    assert!(d.join("c.json.ckpt").join("cache.jsonl").exists());
    let resumed = btc(&d, &with(a.clone(), &["--resume"]), &[]);
    assert_eq!(resumed.status.code(), Some(0), "{}", text(&resumed));
    assert!(!d.join("c.json.ckpt").exists(), "{}", text(&resumed));
    // --out in a missing directory: the run fails to deliver, the checkpoint stays.
    let mut bad = a;
    let i = bad.iter().position(|s| s == "c.bt").expect("--out");
    bad[i] = "missing/c.bt".into();
    let o = btc(&d, &bad, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("note: the checkpoint c.json.ckpt is kept"),
        "{err}"
    );
    assert_eq!(
        json(&d.join("c.json.ckpt").join("log.json"))["finished"],
        true
    );
    let _ = std::fs::remove_dir_all(&d);
}
