//! Wind-direction schedules of an episode (`inflow.wd_series`; docs/physics.md#dwm-a-turning-wind):
//! how the wind turns from the episode's drawn direction, sampled every DWM step from the
//! farm's construction into a [`WindDirectionSeries`] with WindGym's rate limit.

use crate::config_error::ConfigError;
use physics::dwm::{WdTable, WindDirectionSeries};
use physics::Layout;
use serde::{Deserialize, Serialize};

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
}

impl WdSchedule {
    /// Whether the wind never turns.
    pub fn is_constant(&self) -> bool {
        *self == WdSchedule::Constant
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
            WdSchedule::File { .. } => table.expect("a file schedule has its table").at(t),
        }
    }

    /// The series of an episode drawn at `wd0`, `duration_s` long, sampled every `dt` with
    /// WindGym's limit for `layout` (`diameter` m); `None` for a constant wind. `table` is a
    /// file schedule's table ([`WdSchedule::table`]).
    pub fn series(
        &self,
        wd0: f64,
        duration_s: f64,
        dt: f64,
        layout: &Layout,
        diameter: f64,
        table: Option<&WdTable>,
    ) -> Option<WindDirectionSeries> {
        if self.is_constant() {
            return None;
        }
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
            .series(270.0, 100.0, 5.0, &Layout::paper(80.0), 80.0, None)
            .is_none());
        let s = ramp
            .series(270.0, 2000.0, 5.0, &Layout::paper(80.0), 80.0, None)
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
    }
}
