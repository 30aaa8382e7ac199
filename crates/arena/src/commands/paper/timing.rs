//! Wall time of each replicate of a `paper` run, kept across interrupted and resumed
//! invocations: every invocation that trains or reports a replicate appends one session to
//! `<replicate dir>/timing.json`, so a replicate finished over several sessions still has its
//! total, and one finished in a single uninterrupted session is marked as such (that is the
//! time of a one-seed paper run).

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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
        matches!((c.next(), c.next()), (Some(s), None) if !s.resumed)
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

/// Append `session` to the replicate's stored timing and return the whole record.
pub fn record(dir: &Path, session: Session) -> Result<ReplicateTiming> {
    let mut t = load(dir);
    t.sessions.push(session);
    let p = path(dir);
    std::fs::write(&p, serde_json::to_string_pretty(&t)?)
        .with_context(|| format!("cannot write {}", p.display()))?;
    Ok(t)
}

/// Files under the replicate's run directories that training and best responses write
/// (`<method>/models/*`, `<method>/exploit/*`): compared before and after a session to tell
/// whether it trained anything.
pub fn trained_files(dir: &Path, methods: &[&str]) -> usize {
    methods
        .iter()
        .flat_map(|m| ["models", "exploit"].map(|sub| dir.join(m).join(sub)))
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
    }

    #[test]
    fn sessions_accumulate_on_disk() {
        let dir = std::env::temp_dir().join(format!("windarena-timing-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        record(&dir, s(5.0, false, false)).unwrap();
        let t = record(&dir, s(7.0, true, false)).unwrap();
        assert_eq!(t.sessions.len(), 2);
        assert_eq!(load(&dir), t);
        std::fs::write(path(&dir), "not json").unwrap();
        assert_eq!(load(&dir), ReplicateTiming::default());
        std::fs::remove_dir_all(&dir).ok();
    }
}
