//! How far the best-response searches had come before their end: each protagonist's lowest
//! gain over its best responses at the checkpoints of their training
//! (`eval::exploit::CURVE_FRACTIONS`) against the same at the end, which the worst case found
//! counts (since 2026-12-23 each search keeps its strongest adversary, so a point is its lowest
//! gain so far: `eval::exploit::BestResponses::minimum_curve`). A search whose minimum no
//! longer moves after a fraction of its steps would have found the same worst case with that
//! fraction, which is what a smaller best-response budget must show (issue "Safe under attack
//! for real": 1 M steps by default, fewer only where the minimum over seeds has converged; five
//! seeds of the robust observation showed it at 752 640 steps, the default since 2026-12-23).
//!
//! It reads the replicates' headline rows themselves, not the `Replicates` of `replicates`,
//! which calls it: so the two modules do not import each other.

use crate::headline::Headline;
use eval::csv_table::CsvTable;
use std::fmt::Write as _;

/// Points (percentage points of gain) within which a checkpoint's minimum counts as the end's.
pub const TOLERANCE_POINTS: f64 = 0.5;

/// One checkpoint over every row of every replicate.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// Its steps (of the first row that has it; a run's best responses share them).
    pub steps: u64,
    /// The lowest and highest (minimum then − minimum at the end), in points.
    pub range: (f64, f64),
    /// Where the largest difference in magnitude is: (role, replicate).
    pub largest_at: (String, usize),
}

/// A row's role, its replicate and its minimum curve ((steps, gain), the end last).
type RowCurve<'a> = (&'a str, usize, &'a [(u64, f64)]);

/// Each row's curve, for the rows (per replicate) that have one.
fn curves(replicates: &[Vec<Headline>]) -> Vec<RowCurve<'_>> {
    let mut out = vec![];
    for (k, rows) in replicates.iter().enumerate() {
        for h in rows {
            if let Some(c) = &h.best_response_curve {
                out.push((h.role.as_str(), k, c.as_slice()));
            }
        }
    }
    out
}

/// The checkpoints before the end, in order, over the rows (per replicate) whose curves have
/// as many points as the first one's.
pub fn checkpoints(replicates: &[Vec<Headline>]) -> Vec<Checkpoint> {
    let all = curves(replicates);
    let Some(n) = all.first().map(|c| c.2.len()) else {
        return vec![];
    };
    (0..n - 1)
        .map(|j| {
            let mut cp = Checkpoint {
                steps: all[0].2[j].0,
                range: (f64::INFINITY, f64::NEG_INFINITY),
                largest_at: (String::new(), 0),
            };
            let mut largest = -1.0;
            for (role, k, c) in all.iter().filter(|c| c.2.len() == n) {
                let d = 100.0 * (c[j].1 - c[n - 1].1);
                cp.range = (cp.range.0.min(d), cp.range.1.max(d));
                if d.abs() > largest {
                    largest = d.abs();
                    cp.largest_at = (role.to_string(), *k);
                }
            }
            cp
        })
        .collect()
}

/// `exploit_convergence.csv`: one row per replicate, protagonist and checkpoint (the end
/// included) with the lowest gain over its best responses then and at the end; `seeds` are
/// the replicates' training seeds, `replicates` their rows.
pub fn csv(seeds: &[u64], replicates: &[Vec<Headline>]) -> String {
    let mut t = CsvTable::new();
    t.fields([
        "replicate",
        "seed",
        "protagonist",
        "steps",
        "min_gain",
        "min_gain_at_end",
    ])
    .end_row();
    for (role, k, c) in curves(replicates) {
        let end = c[c.len() - 1].1;
        for &(steps, g) in c {
            t.field(k).field(seeds[k]).field(role).field(steps);
            t.number(g).number(end);
            t.end_row();
        }
    }
    t.into_string()
}

/// The summary's paragraph over the replicates' rows (empty without learning curves).
pub fn markdown(replicates: &[Vec<Headline>]) -> String {
    let cps = checkpoints(replicates);
    if cps.is_empty() {
        return String::new();
    }
    let k = replicates.len();
    let each = if k == 1 {
        "every row"
    } else {
        "every row of every seed"
    };
    let parts: Vec<String> = cps
        .iter()
        .map(|c| {
            let seed = if k == 1 {
                String::new()
            } else {
                format!(", seed {}", c.largest_at.1)
            };
            format!(
                "after {} steps {:+.1} … {:+.1} (largest: {}{seed})",
                c.steps, c.range.0, c.range.1, c.largest_at.0
            )
        })
        .collect();
    let settled = (0..cps.len())
        .find(|&j| {
            cps[j..]
                .iter()
                .all(|c| c.range.0.abs().max(c.range.1.abs()) <= TOLERANCE_POINTS)
        })
        .map(|j| cps[j].steps);
    let mut md = String::new();
    let _ = writeln!(
        md,
        "**How far the best responses had converged** (`exploit_convergence.csv`): the lowest gain over a protagonist's best responses partway through their training, minus the same at the end, in points over {each}: {}.",
        parts.join("; ")
    );
    let _ = writeln!(
        md,
        "{}\n",
        match settled {
            Some(s) => format!(
                "From {s} steps on the minimum is within {TOLERANCE_POINTS} points of the end's for {each}: on this evidence a search of {s} steps finds the same worst cases to {TOLERANCE_POINTS} points."
            ),
            None => format!(
                "The minimum moves by more than {TOLERANCE_POINTS} points after the last checkpoint for some row: the searches had not converged, and fewer steps would have found less."
            ),
        }
    );
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(role: &str, curve: Option<Vec<(u64, f64)>>) -> Headline {
        Headline {
            role: role.into(),
            model: "P1".into(),
            clean: 0.4,
            procedural: 0.3,
            zoo_worst: 0.3,
            scripted_worst: 0.3,
            white_box_worst: 0.3,
            best_response: 0.3,
            worst_without_white_box: 0.3,
            worst: 0.3,
            best_response_curve: curve,
        }
    }

    #[test]
    fn checkpoints_span_every_row_and_say_when_the_minimum_settled() {
        let net = vec![(125, 0.401), (250, 0.400), (1000, 0.400)];
        let expert = vec![(125, 0.007), (250, -0.031), (1000, -0.037)];
        let seeds = [0, 7];
        let r = vec![
            vec![
                row("arms-race", Some(net.clone())),
                row("PyWake", Some(expert)),
            ],
            vec![row("arms-race", Some(net)), row("PyWake", None)],
        ];
        let cps = checkpoints(&r);
        assert_eq!(cps.len(), 2);
        assert_eq!(cps[0].steps, 125);
        assert!((cps[0].range.1 - 4.4).abs() < 1e-9, "{:?}", cps[0]);
        assert_eq!(cps[0].largest_at, ("PyWake".to_string(), 0));
        assert!((cps[1].range.1 - 0.6).abs() < 1e-9);
        let md = markdown(&r);
        assert!(md.contains("had not converged"), "{md}");
        let csv = csv(&seeds, &r);
        assert_eq!(csv.lines().count(), 1 + 3 * 3, "{csv}");
        assert!(csv
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("0,0,arms-race,125,"));
        // Settled from the second checkpoint on once the expert's is within 0.5 points.
        let mut r2 = r.clone();
        r2[0][1].best_response_curve = Some(vec![(125, 0.007), (250, -0.034), (1000, -0.037)]);
        let md = markdown(&r2);
        assert!(md.contains("From 250 steps on"), "{md}");
        assert_eq!(markdown(&[vec![row("x", None)]]), "");
    }
}
