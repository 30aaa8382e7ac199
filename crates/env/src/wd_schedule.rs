//! Wind-direction schedules of an episode (`inflow.wd_series`; docs/physics.md#dwm-a-turning-wind):
//! how the wind turns from the episode's drawn direction, sampled every DWM step from the
//! farm's construction into a [`WindDirectionSeries`] with WindGym's rate limit; random ramps
//! for training, and the named held-out set of turning winds evaluation uses
//! ([`turning_evaluation_set`]; docs/decisions.md#a-turning-wind).

use crate::config_error::ConfigError;
use crate::episode::STANDARD_INFLOWS;
use physics::dwm::{WdTable, WindDirectionSeries};
use physics::Layout;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Real excerpts (tools/wd_excerpts.py: five 40-minute windows of PyWake's bundled year of
/// 10-minute means at 5–8 m/s; provenance in the file's first line).
const EXCERPTS_CSV: &str = include_str!("../data/wd_excerpts.csv");

/// How the wind direction moves within an episode; times from the farm's construction (s),
/// angles in degrees relative to the episode's drawn direction (a file gives absolute ones).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum WdSchedule {
    /// The wind never turns (the paper; the default).
    #[default]
    Constant,
    /// From `start_s` on, turn at `rate_deg_s` (signed) until `excursion_deg` away, then hold.
    Ramp {
        #[serde(default)]
        start_s: f64,
        rate_deg_s: f64,
        excursion_deg: f64,
    },
    /// wd + amplitude · sin(2π t / period).
    Sine { amplitude_deg: f64, period_s: f64 },
    /// wd until `at_s`, then wd + `by_deg`.
    Step { at_s: f64, by_deg: f64 },
    /// A CSV file with columns `time_s,wd` (absolute directions; linear, the last value held).
    File { path: String },
    /// Random ramps, drawn anew each episode from its inflow stream (for training): hold for
    /// a time drawn from `hold_s`, then turn at a rate drawn from `rate_deg_s` by an excursion
    /// drawn from `excursion_deg`, toward a random side, reflected so that the wind stays
    /// within `band_deg` of the drawn direction; repeat.
    Random {
        #[serde(default = "default_rate")]
        rate_deg_s: [f64; 2],
        #[serde(default = "default_excursion")]
        excursion_deg: [f64; 2],
        #[serde(default = "default_hold")]
        hold_s: [f64; 2],
        #[serde(default = "default_band")]
        band_deg: f64,
    },
    /// A real excerpt (`real-1` … `real-5`, [`EXCERPT_NAMES`]), applied relative to its first
    /// sample.
    Excerpt { name: String },
}

/// The real excerpts' names, from the calmest to the most turning (the 30th … 95th
/// percentile of the record's 30-minute change).
pub const EXCERPT_NAMES: [&str; 5] = ["real-1", "real-2", "real-3", "real-4", "real-5"];

fn default_rate() -> [f64; 2] {
    [0.02, 0.25]
}
fn default_excursion() -> [f64; 2] {
    [2.0, 12.0]
}
fn default_hold() -> [f64; 2] {
    [100.0, 600.0]
}
fn default_band() -> f64 {
    10.0
}

/// One row of the committed excerpts (its other columns are provenance).
#[derive(Deserialize)]
struct ExcerptRow {
    excerpt: String,
    time_s: f64,
    wd_deg: f64,
}

/// The excerpt `name`'s (time s, change from its first sample in degrees).
fn excerpt(name: &str) -> Option<(Vec<f64>, Vec<f64>)> {
    let (mut t, mut w) = (Vec::new(), Vec::new());
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(EXCERPTS_CSV.as_bytes());
    for row in rdr.deserialize::<ExcerptRow>() {
        let row = row.expect("the committed excerpts are well-formed");
        if row.excerpt == name {
            t.push(row.time_s);
            w.push(row.wd_deg);
        }
    }
    let w0 = *w.first()?;
    Some((t, w.iter().map(|v| v - w0).collect()))
}

/// The breakpoints of random ramps from `wd0` over `duration_s` (see [`WdSchedule::Random`]).
fn random_ramps(
    wd0: f64,
    duration_s: f64,
    [rate, excursion, hold]: [[f64; 2]; 3],
    band: f64,
    seed: u64,
) -> WdTable {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = |[lo, hi]: [f64; 2]| lo + (hi - lo) * rng.gen::<f64>();
    let (mut t, mut w) = (vec![0.0], vec![wd0]);
    let mut now = (0.0, wd0);
    while now.0 <= duration_s {
        now.0 += u(hold);
        t.push(now.0);
        w.push(now.1);
        let (r, e) = (u(rate), u(excursion));
        let side = if u([0.0, 1.0]) < 0.5 { -1.0 } else { 1.0 };
        // Reflected: turn the other way where this one would leave the band.
        let mut to = now.1 + side * e;
        if (to - wd0).abs() > band {
            to = now.1 - side * e;
        }
        let to = to.clamp(wd0 - band, wd0 + band);
        let dur = ((to - now.1).abs() / r).max(1e-3);
        now = (now.0 + dur, to);
        t.push(now.0);
        w.push(now.1);
    }
    WdTable::new(t, w).expect("increasing, finite breakpoints")
}

/// One case of the held-out turning-wind evaluation set: a standard inflow and how its wind
/// turns, by name (`<schedule>@<ws>/<wd>`).
#[derive(Debug, Clone, PartialEq)]
pub struct TurningCase {
    /// e.g. `cross@6.1/267.5`.
    pub name: String,
    /// Wind speed (m/s).
    pub ws: f64,
    /// Drawn wind direction, where the schedule starts (degrees).
    pub wd: f64,
    /// How the wind turns.
    pub schedule: WdSchedule,
    /// Which of [`STANDARD_INFLOWS`] it starts from (evaluation plays that inflow's
    /// turbulence realisation).
    pub inflow: usize,
}

/// The held-out evaluation set of a turning wind (docs/decisions.md#a-turning-wind): each of
/// the five standard inflows with a constant wind, a ramp across the row's axis (270°) to 3°
/// beyond it, a sine of 3° about it, a step of the same size toward and across the axis, and
/// one real excerpt each (inflow k with `real-k`). None is a random ramp, so training on
/// [`WdSchedule::Random`] never draws one of them (tested).
pub fn turning_evaluation_set() -> Vec<TurningCase> {
    let mut out = Vec::new();
    for (k, &(ws, wd)) in STANDARD_INFLOWS.iter().enumerate() {
        let toward = if wd <= 270.0 { 1.0 } else { -1.0 };
        let across = (270.0 - wd).abs() + 3.0;
        let schedules = [
            ("constant", WdSchedule::Constant),
            (
                "cross",
                WdSchedule::Ramp {
                    start_s: 400.0,
                    rate_deg_s: toward * across / 900.0,
                    excursion_deg: across,
                },
            ),
            (
                "sine",
                WdSchedule::Sine {
                    amplitude_deg: toward * 3.0,
                    period_s: 900.0,
                },
            ),
            (
                "step",
                WdSchedule::Step {
                    at_s: 900.0,
                    by_deg: toward * across,
                },
            ),
            (
                EXCERPT_NAMES[k],
                WdSchedule::Excerpt {
                    name: EXCERPT_NAMES[k].into(),
                },
            ),
        ];
        for (name, schedule) in schedules {
            out.push(TurningCase {
                name: format!("{name}@{ws}/{wd}"),
                ws,
                wd,
                schedule,
                inflow: k,
            });
        }
    }
    out
}

/// The evaluation set of a wind that never turns: the five standard inflows, each constant
/// (`constant@<ws>/<wd>`), the cases [`turning_evaluation_set`] starts each inflow with.
pub fn constant_evaluation_set() -> Vec<TurningCase> {
    turning_evaluation_set()
        .into_iter()
        .filter(|c| c.schedule.is_constant())
        .collect()
}

impl WdSchedule {
    /// Random ramps with the default parameters (docs/decisions.md#a-turning-wind).
    pub fn random() -> Self {
        WdSchedule::Random {
            rate_deg_s: default_rate(),
            excursion_deg: default_excursion(),
            hold_s: default_hold(),
            band_deg: default_band(),
        }
    }

    /// Whether the wind never turns.
    pub fn is_constant(&self) -> bool {
        *self == WdSchedule::Constant
    }

    /// Whether each episode draws its own schedule (from the inflow stream).
    pub fn is_random(&self) -> bool {
        matches!(self, WdSchedule::Random { .. })
    }

    /// Check the parameters (and read the file), naming the key of a bad one.
    pub fn validate(&self, key: &str) -> Result<(), ConfigError> {
        let bad = |field: &str, msg: String| Err(ConfigError::new(format!("{key}.{field}"), msg));
        match self {
            WdSchedule::Constant => Ok(()),
            WdSchedule::Ramp {
                start_s,
                rate_deg_s,
                excursion_deg,
            } => {
                for (f, v) in [("start_s", start_s), ("rate_deg_s", rate_deg_s)] {
                    if !v.is_finite() {
                        return bad(f, format!("must be finite, got {v}"));
                    }
                }
                if !(excursion_deg.is_finite() && *excursion_deg >= 0.0) {
                    return bad("excursion_deg", format!("must be ≥ 0, got {excursion_deg}"));
                }
                Ok(())
            }
            WdSchedule::Sine {
                amplitude_deg,
                period_s,
            } => {
                if !amplitude_deg.is_finite() {
                    return bad(
                        "amplitude_deg",
                        format!("must be finite, got {amplitude_deg}"),
                    );
                }
                if !(period_s.is_finite() && *period_s > 0.0) {
                    return bad("period_s", format!("must be > 0 s, got {period_s}"));
                }
                Ok(())
            }
            WdSchedule::Step { at_s, by_deg } => {
                for (f, v) in [("at_s", at_s), ("by_deg", by_deg)] {
                    if !v.is_finite() {
                        return bad(f, format!("must be finite, got {v}"));
                    }
                }
                Ok(())
            }
            WdSchedule::File { path } => WdTable::load_csv(path)
                .map(|_| ())
                .map_err(|e| ConfigError::new(format!("{key}.path"), e.to_string())),
            WdSchedule::Random {
                rate_deg_s,
                excursion_deg,
                hold_s,
                band_deg,
            } => {
                for (f, [lo, hi], min) in [
                    ("rate_deg_s", rate_deg_s, 1e-6),
                    ("excursion_deg", excursion_deg, 0.0),
                    ("hold_s", hold_s, 1.0),
                ] {
                    if !(lo.is_finite() && hi.is_finite() && *lo >= min && lo <= hi) {
                        return bad(
                            f,
                            format!("must be [lo, hi] with {min} ≤ lo ≤ hi, got [{lo}, {hi}]"),
                        );
                    }
                }
                if !(band_deg.is_finite() && *band_deg > 0.0) {
                    return bad("band_deg", format!("must be > 0, got {band_deg}"));
                }
                Ok(())
            }
            WdSchedule::Excerpt { name } => match excerpt(name) {
                Some(_) => Ok(()),
                None => bad(
                    "name",
                    format!(
                        "unknown excerpt `{name}` (there are {})",
                        EXCERPT_NAMES.join(", ")
                    ),
                ),
            },
        }
    }

    /// The direction at `t` (s) of an episode drawn at `wd0` (degrees); `table` is the file's,
    /// read once.
    fn at(&self, wd0: f64, t: f64, table: Option<&WdTable>) -> f64 {
        match self {
            WdSchedule::Constant => wd0,
            WdSchedule::Ramp {
                start_s,
                rate_deg_s,
                excursion_deg,
            } => wd0 + (rate_deg_s * (t - start_s).max(0.0)).clamp(-excursion_deg, *excursion_deg),
            WdSchedule::Sine {
                amplitude_deg,
                period_s,
            } => wd0 + amplitude_deg * (2.0 * std::f64::consts::PI * t / period_s).sin(),
            WdSchedule::Step { at_s, by_deg } => {
                if t < *at_s {
                    wd0
                } else {
                    wd0 + by_deg
                }
            }
            WdSchedule::File { .. } | WdSchedule::Random { .. } | WdSchedule::Excerpt { .. } => {
                table.expect("a tabulated schedule has its table").at(t)
            }
        }
    }

    /// The series of an episode drawn at `wd0`, `duration_s` long, sampled every `dt` with
    /// WindGym's limit for `layout` (`diameter` m); `None` for a constant wind. `table` is a
    /// file schedule's table ([`WdSchedule::table`]); `draw` seeds a random schedule's ramps.
    #[allow(clippy::too_many_arguments)]
    pub fn series(
        &self,
        wd0: f64,
        duration_s: f64,
        dt: f64,
        layout: &Layout,
        diameter: f64,
        table: Option<&WdTable>,
        draw: u64,
    ) -> Option<WindDirectionSeries> {
        if self.is_constant() {
            return None;
        }
        let own = match self {
            WdSchedule::Random {
                rate_deg_s,
                excursion_deg,
                hold_s,
                band_deg,
            } => Some(random_ramps(
                wd0,
                duration_s,
                [*rate_deg_s, *excursion_deg, *hold_s],
                *band_deg,
                draw,
            )),
            WdSchedule::Excerpt { name } => {
                let (t, w) = excerpt(name).expect("validated: a known excerpt");
                let w = w.iter().map(|v| wd0 + v).collect();
                Some(WdTable::new(t, w).expect("a committed excerpt"))
            }
            _ => None,
        };
        let table = own.as_ref().or(table);
        let n = (duration_s / dt).ceil() as usize + 2;
        let wd: Vec<f64> = (0..n).map(|k| self.at(wd0, k as f64 * dt, table)).collect();
        Some(
            WindDirectionSeries::windgym(&wd, dt, layout, diameter)
                .expect("validated schedules give finite samples"),
        )
    }

    /// A file schedule's table (read again; [`WdSchedule::validate`] has checked it).
    pub fn table(&self) -> Result<Option<WdTable>, ConfigError> {
        match self {
            WdSchedule::File { path } => WdTable::load_csv(path)
                .map(Some)
                .map_err(|e| ConfigError::new("inflow.wd_series.path", e.to_string())),
            _ => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedules_move_from_the_drawn_direction() {
        let ramp = WdSchedule::Ramp {
            start_s: 100.0,
            rate_deg_s: -0.1,
            excursion_deg: 5.0,
        };
        assert_eq!(ramp.at(270.0, 50.0, None), 270.0);
        assert!((ramp.at(270.0, 120.0, None) - 268.0).abs() < 1e-12);
        assert_eq!(ramp.at(270.0, 1000.0, None), 265.0);
        let step = WdSchedule::Step {
            at_s: 10.0,
            by_deg: 3.0,
        };
        assert_eq!(step.at(268.0, 9.9, None), 268.0);
        assert_eq!(step.at(268.0, 10.0, None), 271.0);
        let sine = WdSchedule::Sine {
            amplitude_deg: 5.0,
            period_s: 600.0,
        };
        assert!((sine.at(270.0, 150.0, None) - 275.0).abs() < 1e-12);
        assert!(WdSchedule::Constant
            .series(270.0, 100.0, 5.0, &Layout::paper(80.0), 80.0, None, 0)
            .is_none());
        let s = ramp
            .series(270.0, 2000.0, 5.0, &Layout::paper(80.0), 80.0, None, 0)
            .unwrap();
        assert!(s.end_time() >= 2000.0);
        assert_eq!(s.wd_deg(2000.0), 265.0);
    }

    #[test]
    fn bad_schedules_name_their_key() {
        let e = WdSchedule::Sine {
            amplitude_deg: 5.0,
            period_s: 0.0,
        }
        .validate("inflow.wd_series")
        .unwrap_err();
        assert!(e.to_string().contains("inflow.wd_series.period_s"), "{e}");
        let e = WdSchedule::File {
            path: "/nonexistent/wd.csv".into(),
        }
        .validate("inflow.wd_series")
        .unwrap_err();
        assert!(
            e.to_string().contains("inflow.wd_series.path")
                && e.to_string().contains("/nonexistent/wd.csv"),
            "{e}"
        );
    }

    #[test]
    fn a_schedule_reads_from_toml() {
        let s: WdSchedule =
            toml::from_str("kind = \"ramp\"\nrate_deg_s = 0.02\nexcursion_deg = 10.0\n").unwrap();
        assert_eq!(
            s,
            WdSchedule::Ramp {
                start_s: 0.0,
                rate_deg_s: 0.02,
                excursion_deg: 10.0
            }
        );
        assert!(toml::from_str::<WdSchedule>("kind = \"ramp\"\nrate = 1.0\n").is_err());
        let r: WdSchedule = toml::from_str("kind = \"random\"\n").unwrap();
        assert_eq!(r, WdSchedule::random());
        let e: WdSchedule = toml::from_str("kind = \"excerpt\"\nname = \"real-3\"\n").unwrap();
        assert!(e.validate("k").is_ok());
    }

    /// The episode length of the paper's env: spin-up 173 s + (11 + 200) agent steps of 10 s.
    const EPISODE_S: f64 = 173.0 + 211.0 * 10.0;

    fn sampled(s: &WdSchedule, wd0: f64, draw: u64) -> Vec<f64> {
        let series = s
            .series(wd0, EPISODE_S, 5.0, &Layout::paper(80.0), 80.0, None, draw)
            .unwrap();
        (0..=(EPISODE_S / 5.0) as usize)
            .map(|k| series.wd_deg(k as f64 * 5.0))
            .collect()
    }

    #[test]
    fn random_ramps_stay_in_their_band_at_their_rates_and_follow_their_seed() {
        let r = WdSchedule::random();
        let WdSchedule::Random {
            rate_deg_s,
            band_deg,
            hold_s,
            ..
        } = r.clone()
        else {
            unreachable!()
        };
        let mut total_turn = 0.0;
        for draw in 0..200 {
            let table = random_ramps(
                268.0,
                EPISODE_S,
                [rate_deg_s, default_excursion(), hold_s],
                band_deg,
                draw,
            );
            let (t, w) = (table.time_s(), table.wd_deg());
            assert!(*t.last().unwrap() > EPISODE_S);
            for k in 1..t.len() {
                assert!(
                    (w[k] - 268.0).abs() <= band_deg + 1e-12,
                    "draw {draw}: left the band"
                );
                let slope = (w[k] - w[k - 1]).abs() / (t[k] - t[k - 1]);
                assert!(
                    slope <= rate_deg_s[1] * (1.0 + 1e-9),
                    "draw {draw}: {slope}°/s"
                );
                total_turn += (w[k] - w[k - 1]).abs();
            }
            // The first hold ends within the episode: every draw turns.
            assert!(t[1] <= hold_s[1]);
        }
        assert!(total_turn > 200.0 * 2.0);
        assert_eq!(sampled(&r, 270.0, 7), sampled(&r, 270.0, 7));
        assert_ne!(sampled(&r, 270.0, 7), sampled(&r, 270.0, 8));
    }

    #[test]
    fn the_constant_set_is_the_standard_inflows_in_order() {
        let set = constant_evaluation_set();
        assert_eq!(set.len(), STANDARD_INFLOWS.len());
        for (k, c) in set.iter().enumerate() {
            assert_eq!(
                (c.inflow, c.ws, c.wd),
                (k, STANDARD_INFLOWS[k].0, STANDARD_INFLOWS[k].1)
            );
            assert!(c.schedule.is_constant());
        }
    }

    #[test]
    fn the_evaluation_set_is_named_crosses_the_axis_and_is_never_drawn_in_training() {
        let set = turning_evaluation_set();
        assert_eq!(set.len(), 25);
        let names: std::collections::BTreeSet<_> = set.iter().map(|c| c.name.clone()).collect();
        assert_eq!(names.len(), 25, "names are unique");
        for c in &set {
            assert_eq!((c.ws, c.wd), STANDARD_INFLOWS[c.inflow], "{}", c.name);
            c.schedule.validate("case").unwrap();
            assert!(!c.schedule.is_random(), "{}", c.name);
            if matches!(
                c.schedule,
                WdSchedule::Ramp { .. } | WdSchedule::Sine { .. } | WdSchedule::Step { .. }
            ) {
                let w = sampled(&c.schedule, c.wd, 0);
                let (lo, hi) = w
                    .iter()
                    .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
                // (The 270° inflow starts on the axis and leaves it.)
                assert!(
                    lo <= 270.0 && hi > 270.0,
                    "{} does not reach across the axis: {lo}..{hi}",
                    c.name
                );
            }
        }
        // Training's random ramps, drawn at every evaluation inflow, never come within 0.5°
        // of an evaluation schedule over a whole episode.
        let r = WdSchedule::random();
        for c in set.iter().filter(|c| !c.schedule.is_constant()) {
            let eval = sampled(&c.schedule, c.wd, 0);
            for draw in 0..300 {
                let train = sampled(&r, c.wd, draw);
                let gap = train
                    .iter()
                    .zip(&eval)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(gap > 0.5, "{}: draw {draw} is within {gap}°", c.name);
            }
        }
        for draw in 0..300 {
            let train = sampled(&r, 270.0, draw);
            let gap = train.iter().map(|a| (a - 270.0).abs()).fold(0.0, f64::max);
            assert!(
                gap > 0.5,
                "draw {draw} stays within {gap}° of a constant wind"
            );
        }
    }

    #[test]
    fn excerpts_are_the_committed_record_relative_to_their_start() {
        for name in EXCERPT_NAMES {
            let (t, w) = excerpt(name).unwrap();
            assert_eq!(t, vec![0.0, 600.0, 1200.0, 1800.0, 2400.0], "{name}");
            assert_eq!(w[0], 0.0);
        }
        // real-4 (the 90th percentile): 77.9042 → 66.4166° after 30 minutes.
        let (_, w) = excerpt("real-4").unwrap();
        assert!((w[3] - (66.4166 - 77.9042)).abs() < 1e-9);
        let e = WdSchedule::Excerpt {
            name: "real-9".into(),
        }
        .validate("inflow.wd_series")
        .unwrap_err();
        assert!(
            e.to_string().contains("inflow.wd_series.name") && e.to_string().contains("real-9"),
            "{e}"
        );
        let e = WdSchedule::Random {
            rate_deg_s: [0.3, 0.1],
            excursion_deg: [2.0, 3.0],
            hold_s: [100.0, 200.0],
            band_deg: 5.0,
        }
        .validate("inflow.wd_series")
        .unwrap_err();
        assert!(e.to_string().contains("inflow.wd_series.rate_deg_s"), "{e}");
    }
}
