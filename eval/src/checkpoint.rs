//! Checkpoints: a killed design run loses no finished simulation.
//!
//! A checkpoint is a directory with two files:
//! - `cache.jsonl`, a journal of the evaluation cache: one line per simulation run, appended
//!   and synced to disk after every batch (a race step, a generation's evaluations). A kill
//!   in the middle of a write leaves at most one torn last line, which is dropped on resume.
//! - `log.json`, the design log so far, rewritten atomically (temporary file, fsync, rename)
//!   after every iteration, so it is always a complete log of some prefix of the run.
//!
//! Resuming does not restore the method's internal state. It replays the deterministic
//! method from its seed with the journal preloaded into the cache: every simulation finished
//! before the kill is a cache hit, charged to the budget as it was then, so the replay takes
//! the same decisions and continues where the run stopped. This is sound for any method that
//! is a pure function of its seed and of the objectives it receives — which every btc
//! method is — and needs no per-method serialisation.

use crate::cache::CacheEntry;
use crate::log::{DesignLog, DesignSettings};
use serde::{Deserialize, Serialize};
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

const JOURNAL: &str = "cache.jsonl";
const LOG: &str = "log.json";

/// One journal line. The objective is stored as its bit pattern as well, so that reading it
/// back is exact whatever the JSON float parser does.
#[derive(Serialize, Deserialize)]
struct Line {
    tree: String,
    seed: u64,
    objective: f64,
    bits: String,
}

impl Line {
    fn from_entry(e: &CacheEntry) -> Line {
        Line {
            tree: e.tree.clone(),
            seed: e.seed,
            objective: e.objective,
            bits: format!("{:016x}", e.objective.to_bits()),
        }
    }
    fn into_entry(self) -> Option<CacheEntry> {
        let bits = u64::from_str_radix(&self.bits, 16).ok()?;
        Some(CacheEntry {
            tree: self.tree,
            seed: self.seed,
            objective: f64::from_bits(bits),
        })
    }
}

/// Writes `bytes` to `path` atomically: a reader sees the old file or the new one, never a
/// mixture, even if the process is killed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = match dir {
        Some(d) => d.join(&tmp_name),
        None => PathBuf::from(&tmp_name),
    };
    {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)?;
    if let Some(d) = dir {
        // Make the rename itself durable; not every platform can open a directory.
        if let Ok(d) = File::open(d) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// Why a checkpoint cannot be resumed.
#[derive(Debug)]
pub enum ResumeError {
    /// The directory or its log is missing or unreadable.
    Io(PathBuf, io::Error),
    /// The log is not a design log.
    Corrupt(PathBuf, String),
    /// The checkpoint belongs to a run with other settings.
    Mismatch {
        saved: Box<DesignSettings>,
        asked: Box<DesignSettings>,
    },
}

impl std::fmt::Display for ResumeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ResumeError::Io(p, e) => write!(f, "cannot read checkpoint {}: {e}", p.display()),
            ResumeError::Corrupt(p, e) => write!(f, "checkpoint {} is corrupt: {e}", p.display()),
            ResumeError::Mismatch { saved, asked } => write!(
                f,
                "the checkpoint is of another run: it has {} and this run asks for {}",
                describe(saved),
                describe(asked)
            ),
        }
    }
}

impl std::error::Error for ResumeError {}

fn describe(s: &DesignSettings) -> String {
    let mut d = format!(
        "--method {} --mission {} --seed {} --budget {} --noise {} --profile {}",
        s.method, s.mission, s.seed, s.budget, s.noise, s.profile
    );
    if let Some(t) = s.ticks {
        d.push_str(&format!(" --ticks {t}"));
    }
    if let Some(r) = s.robots {
        d.push_str(&format!(" --robots {r}"));
    }
    for (k, v) in &s.options {
        d.push_str(&format!(" --{} {v}", k.replace('_', "-")));
    }
    d
}

/// An open checkpoint directory.
pub struct Checkpoint {
    dir: PathBuf,
    journal: Mutex<File>,
    /// The first write error, reported by [`Checkpoint::take_error`]; a failing disk must
    /// stop the run, not silently lose its recovery data.
    error: Mutex<Option<io::Error>>,
}

impl Checkpoint {
    /// Starts a fresh checkpoint in `dir` (created if needed; an old journal is discarded).
    pub fn create(dir: &Path, settings: &DesignSettings) -> io::Result<Checkpoint> {
        fs::create_dir_all(dir)?;
        let journal = File::create(dir.join(JOURNAL))?;
        journal.sync_all()?;
        let cp = Checkpoint {
            dir: dir.to_path_buf(),
            journal: Mutex::new(journal),
            error: Mutex::new(None),
        };
        cp.write_log(&DesignLog::new(settings.clone()))?;
        Ok(cp)
    }

    /// Opens the checkpoint in `dir` for a run with `settings`: returns it, the log saved so
    /// far and the journal's entries (a torn last line is dropped and the journal rewritten
    /// without it, so new lines append cleanly).
    pub fn resume(
        dir: &Path,
        settings: &DesignSettings,
    ) -> Result<(Checkpoint, DesignLog, Vec<CacheEntry>), ResumeError> {
        let log_path = dir.join(LOG);
        let text =
            fs::read_to_string(&log_path).map_err(|e| ResumeError::Io(log_path.clone(), e))?;
        let log = DesignLog::from_json(&text).map_err(|e| ResumeError::Corrupt(log_path, e))?;
        if &log.settings != settings {
            return Err(ResumeError::Mismatch {
                saved: Box::new(log.settings),
                asked: Box::new(settings.clone()),
            });
        }
        let jpath = dir.join(JOURNAL);
        let entries = match File::open(&jpath) {
            Ok(f) => read_journal(f),
            Err(e) if e.kind() == io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(ResumeError::Io(jpath, e)),
        };
        let mut clean = String::new();
        for e in &entries {
            clean.push_str(&journal_line(e));
        }
        write_atomic(&jpath, clean.as_bytes()).map_err(|e| ResumeError::Io(jpath.clone(), e))?;
        let journal = OpenOptions::new()
            .append(true)
            .open(&jpath)
            .map_err(|e| ResumeError::Io(jpath, e))?;
        Ok((
            Checkpoint {
                dir: dir.to_path_buf(),
                journal: Mutex::new(journal),
                error: Mutex::new(None),
            },
            log,
            entries,
        ))
    }

    /// The log of an unfinished run checkpointed in `dir`, if there is one: starting a
    /// fresh run there would throw its work away.
    ///
    /// A run that stopped before it finished any work (no iteration logged, an empty
    /// journal: e.g. refused for its settings) holds nothing to lose, and does not count.
    pub fn unfinished(dir: &Path) -> Option<DesignLog> {
        let text = fs::read_to_string(dir.join(LOG)).ok()?;
        let log = DesignLog::from_json(&text).ok().filter(|l| !l.finished)?;
        let journal_empty = fs::metadata(dir.join(JOURNAL)).map_or(true, |m| m.len() == 0);
        if log.iterations.is_empty() && journal_empty {
            return None;
        }
        Some(log)
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Appends entries to the journal and syncs it. Errors are kept for
    /// [`Checkpoint::take_error`] (this is called from inside the evaluator).
    pub fn append(&self, entries: &[CacheEntry]) {
        let mut text = String::new();
        for e in entries {
            text.push_str(&journal_line(e));
        }
        let mut f = self.journal.lock().unwrap_or_else(|p| p.into_inner());
        let res = f.write_all(text.as_bytes()).and_then(|_| f.sync_data());
        if let Err(e) = res {
            let mut err = self.error.lock().unwrap_or_else(|p| p.into_inner());
            err.get_or_insert(e);
        }
    }

    /// Writes the log atomically.
    pub fn write_log(&self, log: &DesignLog) -> io::Result<()> {
        write_atomic(&self.dir.join(LOG), log.to_json().as_bytes())
    }

    /// The first journal write error, if any.
    pub fn take_error(&self) -> Option<io::Error> {
        self.error.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

fn journal_line(e: &CacheEntry) -> String {
    let mut s = serde_json::to_string(&Line::from_entry(e)).unwrap_or_default();
    s.push('\n');
    s
}

/// Reads journal lines up to the first one that is incomplete or unreadable (a torn write).
fn read_journal(f: File) -> Vec<CacheEntry> {
    let mut out = Vec::new();
    let mut reader = BufReader::new(f);
    let mut line = String::new();
    loop {
        line.clear();
        match reader.read_line(&mut line) {
            Ok(0) | Err(_) => break,
            Ok(_) => {}
        }
        if !line.ends_with('\n') {
            break;
        }
        match serde_json::from_str::<Line>(line.trim_end())
            .ok()
            .and_then(Line::into_entry)
        {
            Some(e) => out.push(e),
            None => break,
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(seed: u64) -> DesignSettings {
        DesignSettings {
            method: "ge".into(),
            mission: "marker-aggregation".into(),
            seed,
            budget: 100,
            noise: "design".into(),
            profile: "paper".into(),
            ticks: None,
            robots: None,
            options: Default::default(),
        }
    }

    fn tmpdir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("bt-eval-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn journal_survives_and_torn_line_is_dropped() {
        let dir = tmpdir("torn");
        let cp = Checkpoint::create(&dir, &settings(1)).unwrap();
        let e1 = CacheEntry {
            tree: "sequence { stop }".into(),
            seed: 3,
            objective: 0.1 + 0.2,
        };
        let e2 = CacheEntry {
            seed: 4,
            objective: -1.0e-300,
            ..e1.clone()
        };
        cp.append(&[e1.clone(), e2.clone()]);
        assert!(cp.take_error().is_none());
        drop(cp);
        // A kill in the middle of the next append.
        let mut f = OpenOptions::new()
            .append(true)
            .open(dir.join(JOURNAL))
            .unwrap();
        f.write_all(b"{\"tree\":\"sequ").unwrap();
        drop(f);
        let (cp, log, entries) = Checkpoint::resume(&dir, &settings(1)).unwrap();
        assert_eq!(entries, vec![e1.clone(), e2.clone()]);
        assert_eq!(entries[0].objective.to_bits(), (0.1f64 + 0.2).to_bits());
        assert!(!log.finished);
        let e3 = CacheEntry { seed: 5, ..e1 };
        cp.append(std::slice::from_ref(&e3));
        drop(cp);
        let (_, _, entries) = Checkpoint::resume(&dir, &settings(1)).unwrap();
        assert_eq!(entries.len(), 3);
        assert_eq!(entries[2], e3);
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn other_settings_are_refused() {
        let dir = tmpdir("mismatch");
        Checkpoint::create(&dir, &settings(1)).unwrap();
        match Checkpoint::resume(&dir, &settings(2)) {
            Err(ResumeError::Mismatch { .. }) => {}
            other => panic!("expected a mismatch, got {:?}", other.map(|_| ())),
        }
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn missing_checkpoint_is_an_error_not_a_panic() {
        let dir = tmpdir("missing");
        let err = Checkpoint::resume(&dir, &settings(1)).err().unwrap();
        assert!(err.to_string().contains("cannot read checkpoint"), "{err}");
    }

    #[test]
    fn atomic_write_replaces() {
        let dir = tmpdir("atomic");
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "two");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        let _ = fs::remove_dir_all(&dir);
    }
}
