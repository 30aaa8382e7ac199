//! Wall time of each replicate of a `paper` run, kept across interrupted and resumed
//! invocations: every invocation that trains or reports a replicate appends one session to
//! `<replicate dir>/timing.json`, so a replicate finished over several sessions still has its
//! total, and one finished in a single uninterrupted session is marked as such (that is the
//! time of a one-seed paper run). While a session runs, a [`Clock`] rewrites its entry every
//! half minute, so an invocation that is killed still leaves its time (marked unfinished).

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How often a running session's entry is rewritten.
const HEARTBEAT: Duration = Duration::from_secs(30);

/// One invocation's work on one replicate.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Session {
    /// Wall time of the co-training (s).
    pub train_wall_s: f64,
    /// Wall time of the gauntlets, best responses and comparison (s).
    pub report_wall_s: f64,
    /// The replicate had trained models or best responses when this session started.
    pub resumed: bool,
    /// Nothing new was trained (every model and best response was reused): a re-report,
    /// left out of the totals.
    pub reused_all: bool,
    /// The session ran to its end; false when the invocation was stopped (the times are
    /// then those of its last heartbeat, up to half a minute short).
    #[serde(default = "finished_default")]
    pub finished: bool,
    /// Free text kept with the entry (say, where the times of an entry made by hand came from).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// Entries written before sessions were marked were all finished ones.
fn finished_default() -> bool {
    true
}

/// Every session of one replicate, and their totals.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
pub struct ReplicateTiming {
    /// Sessions in the order they ran.
    pub sessions: Vec<Session>,
}

impl ReplicateTiming {
    /// Training wall time summed over the sessions that trained something (s).
    pub fn train_wall_s(&self) -> f64 {
        self.counted().map(|s| s.train_wall_s).sum()
    }

    /// Report wall time summed over the sessions that trained something (s).
    pub fn report_wall_s(&self) -> f64 {
        self.counted().map(|s| s.report_wall_s).sum()
    }

    /// Whether the whole replicate ran in one session from nothing.
    pub fn uninterrupted(&self) -> bool {
        let mut c = self.counted();
        matches!((c.next(), c.next()), (Some(s), None) if !s.resumed && s.finished)
    }

    fn counted(&self) -> impl Iterator<Item = &Session> {
        self.sessions.iter().filter(|s| !s.reused_all)
    }
}

fn path(dir: &Path) -> PathBuf {
    dir.join("timing.json")
}

/// The stored timing of the replicate in `dir` (empty when there is none or it is unreadable:
/// timing is a record, never a reason to stop a run).
pub fn load(dir: &Path) -> ReplicateTiming {
    std::fs::read_to_string(path(dir))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default()
}

/// Write `t` as the replicate's timing, through a temporary file and a rename so that a kill
/// mid-write never leaves a truncated record (which would lose the earlier sessions).
fn store(dir: &Path, t: &ReplicateTiming) -> Result<()> {
    let p = path(dir);
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    eval::run_dir::write_atomic(&p, serde_json::to_string_pretty(t)?)
}

/// The running session of one replicate, as [`Clock`] sees it.
struct Live {
    dir: PathBuf,
    methods: Vec<String>,
    /// The stored sessions before this one.
    earlier: ReplicateTiming,
    files_before: usize,
    started: Instant,
    report_started: Option<Instant>,
}

impl Live {
    fn session(&self, finished: bool) -> Session {
        let now = Instant::now();
        Session {
            train_wall_s: (self.report_started.unwrap_or(now) - self.started).as_secs_f64(),
            report_wall_s: self.report_started.map_or(0.0, |r| (now - r).as_secs_f64()),
            resumed: self.files_before > 0,
            reused_all: trained_files(&self.dir, &self.methods) == self.files_before,
            finished,
            note: None,
        }
    }

    fn write(&self, finished: bool) -> Result<ReplicateTiming> {
        let mut t = self.earlier.clone();
        t.sessions.push(self.session(finished));
        store(&self.dir, &t)?;
        Ok(t)
    }
}

/// Times one invocation's work on one replicate: training from [`Clock::start`], the report
/// from [`Clock::reporting`], and [`Clock::finish`] appends the finished session. Meanwhile a
/// thread rewrites the session, unfinished, every [`HEARTBEAT`]; dropped without `finish`
/// (an error), the clock leaves the time so far, unfinished.
pub struct Clock {
    live: Arc<Mutex<Live>>,
    stop: Option<mpsc::Sender<()>>,
    beat: Option<JoinHandle<()>>,
}

impl Clock {
    /// Start timing the training of the replicate in `dir`, whose runs are `methods`.
    pub fn start(dir: &Path, methods: &[&str]) -> Clock {
        Clock::with_heartbeat(dir, methods, HEARTBEAT)
    }

    fn with_heartbeat(dir: &Path, methods: &[&str], every: Duration) -> Clock {
        let live = Arc::new(Mutex::new(Live {
            dir: dir.to_path_buf(),
            methods: methods.iter().map(|m| m.to_string()).collect(),
            earlier: load(dir),
            files_before: trained_files(dir, methods),
            started: Instant::now(),
            report_started: None,
        }));
        let (stop, rx) = mpsc::channel::<()>();
        let shared = Arc::clone(&live);
        let beat = std::thread::spawn(move || {
            while let Err(mpsc::RecvTimeoutError::Timeout) = rx.recv_timeout(every) {
                // A record, never a reason to stop the run: a failed write waits for the next.
                let _ = shared.lock().map(|l| l.write(false));
            }
        });
        Clock {
            live,
            stop: Some(stop),
            beat: Some(beat),
        }
    }

    /// The training is done; the report (gauntlets, best responses, comparison) starts.
    pub fn reporting(&self) {
        if let Ok(mut l) = self.live.lock() {
            l.report_started = Some(Instant::now());
        }
    }

    fn stop_heartbeat(&mut self) {
        drop(self.stop.take());
        if let Some(b) = self.beat.take() {
            let _ = b.join();
        }
    }

    /// Append the finished session to the replicate's `timing.json` and return the record.
    pub fn finish(mut self) -> Result<ReplicateTiming> {
        self.stop_heartbeat();
        // The heartbeat is gone, so `drop` writes nothing more.
        let live = self
            .live
            .lock()
            .map_err(|_| anyhow::anyhow!("replicate clock poisoned"))?;
        live.write(true)
    }
}

impl Drop for Clock {
    fn drop(&mut self) {
        if self.beat.is_some() {
            self.stop_heartbeat();
            if let Ok(l) = self.live.lock() {
                let _ = l.write(false);
            }
        }
    }
}

/// Files under the replicate's run directories that training and best responses write
/// (`<method>/models/*`, `<method>/exploit/*`): compared before and after a session to tell
/// whether it trained anything.
fn trained_files<S: AsRef<str>>(dir: &Path, methods: &[S]) -> usize {
    methods
        .iter()
        .flat_map(|m| ["models", "exploit"].map(|sub| dir.join(m.as_ref()).join(sub)))
        .filter_map(|d| std::fs::read_dir(d).ok())
        .map(|d| d.count())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(train: f64, resumed: bool, reused_all: bool) -> Session {
        Session {
            train_wall_s: train,
            report_wall_s: 10.0,
            resumed,
            reused_all,
            finished: true,
            note: None,
        }
    }

    #[test]
    fn totals_skip_re_reports_and_know_an_uninterrupted_replicate() {
        let one = ReplicateTiming {
            sessions: vec![s(100.0, false, false), s(0.5, true, true)],
        };
        assert_eq!(one.train_wall_s(), 100.0);
        assert_eq!(one.report_wall_s(), 10.0);
        assert!(one.uninterrupted());
        let split = ReplicateTiming {
            sessions: vec![s(60.0, false, false), s(40.0, true, false)],
        };
        assert_eq!(split.train_wall_s(), 100.0);
        assert_eq!(split.report_wall_s(), 20.0);
        assert!(!split.uninterrupted());
        assert!(!ReplicateTiming::default().uninterrupted());
        let killed = ReplicateTiming {
            sessions: vec![Session {
                finished: false,
                ..s(100.0, false, false)
            }],
        };
        assert_eq!(killed.train_wall_s(), 100.0);
        assert!(!killed.uninterrupted());
        // Records written before sessions were marked read as finished.
        let old: Session = serde_json::from_str(
            r#"{"train_wall_s": 1.0, "report_wall_s": 2.0, "resumed": false, "reused_all": false}"#,
        )
        .unwrap();
        assert!(old.finished && old.note.is_none());
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("windarena-{name}-{}", std::process::id()));
        std::fs::remove_dir_all(&dir).ok();
        std::fs::create_dir_all(dir.join("arms-race").join("models")).unwrap();
        dir
    }

    #[test]
    fn a_running_clock_leaves_its_time_and_finish_replaces_it() {
        let dir = scratch("clock");
        let earlier = ReplicateTiming {
            sessions: vec![s(5.0, false, false)],
        };
        store(&dir, &earlier).unwrap();
        let clock = Clock::with_heartbeat(&dir, &["arms-race"], Duration::from_millis(5));
        std::fs::write(dir.join("arms-race/models/P0.safetensors"), b"x").unwrap();
        // Wait (however loaded the machine) for a heartbeat that has seen the new model.
        let t0 = Instant::now();
        let running = loop {
            let t = load(&dir);
            if t.sessions.len() == 2 && !t.sessions[1].reused_all {
                break t;
            }
            assert!(
                t0.elapsed() < Duration::from_secs(60),
                "no heartbeat: {t:?}"
            );
            std::thread::sleep(Duration::from_millis(5));
        };
        assert_eq!(
            running.sessions[0], earlier.sessions[0],
            "the earlier session is kept"
        );
        let live = &running.sessions[1];
        assert!(!live.finished && !live.resumed);
        assert!(live.train_wall_s > 0.0 && live.report_wall_s == 0.0);
        clock.reporting();
        std::thread::sleep(Duration::from_millis(20));
        let t = clock.finish().unwrap();
        assert_eq!(t.sessions.len(), 2);
        assert!(t.sessions[1].finished && t.sessions[1].report_wall_s > 0.0);
        std::thread::sleep(Duration::from_millis(20));
        assert_eq!(load(&dir), t, "nothing is written after finish");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_clock_dropped_by_an_error_records_an_unfinished_session() {
        let dir = scratch("clock-drop");
        std::fs::write(dir.join("arms-race/models/P0.safetensors"), b"x").unwrap();
        drop(Clock::with_heartbeat(&dir, &["arms-race"], HEARTBEAT));
        let t = load(&dir);
        assert_eq!(t.sessions.len(), 1);
        let s = &t.sessions[0];
        assert!(!s.finished && s.resumed && s.reused_all);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn sessions_accumulate_on_disk() {
        let dir = scratch("timing");
        let first = Clock::start(&dir, &["arms-race"]).finish().unwrap();
        let t = Clock::start(&dir, &["arms-race"]).finish().unwrap();
        assert_eq!(t.sessions.len(), 2);
        assert_eq!(t.sessions[0], first.sessions[0]);
        assert_eq!(load(&dir), t);
        // No temporary file is left beside it.
        let tmp = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with("timing.json."))
            .count();
        assert_eq!(tmp, 0);
        std::fs::write(path(&dir), "not json").unwrap();
        assert_eq!(load(&dir), ReplicateTiming::default());
        std::fs::remove_dir_all(&dir).ok();
    }
}
