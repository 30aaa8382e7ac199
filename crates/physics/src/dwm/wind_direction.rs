//! A wind direction that changes within an episode, as DYNAMIKS' `MetmastSite` models it
//! (docs/physics.md#dwm-a-turning-wind): a series sampled every `dt` from the farm's
//! construction is split into a slow frame, which turns the whole simulation (particles and
//! rotors) by at most a fixed step per update, and a fast remainder that tilts the mean wind
//! inside that frame.

use crate::Layout;

/// WindGym's limit on how far a frame update may move a turbine (m): the frame may turn by
/// at most `MAX_TURBINE_MOVE · 360 / (2π · max_dist)` degrees per update.
pub const MAX_TURBINE_MOVE: f64 = 2.0;

/// How the farm's nacelles follow a turning frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum YawFrame {
    /// The yaw is an offset from the frame's wind (DYNAMIKS as it is; a lower-level tracker
    /// keeps each nacelle on the simulator's wind).
    #[default]
    Wind,
    /// The nacelle is fixed in the ground frame (WindGym's `_shift_yaw_frame`): after every
    /// DWM step the yaw misalignment grows by the frame's change during that step.
    Ground,
}

/// Errors building a [`WindDirectionSeries`]; each names the input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeriesError {
    #[error("wind-direction series: need at least 2 samples, got {0}")]
    TooShort(usize),
    #[error("wind-direction series: sample {index} is {value} (must be finite)")]
    NotFinite { index: usize, value: f64 },
    #[error("wind-direction series: `{field}` must be > 0, got {value}")]
    NotPositive { field: &'static str, value: f64 },
    /// A schedule file could not be read or is malformed (names the file, and the row where
    /// one is at fault: row 1 is the first after the header).
    #[error("wind-direction file {path}: {message}")]
    File { path: String, message: String },
}

/// A wind-direction schedule as a table of (time s, wd degrees): linear between rows, the
/// first value before the first row and the last held after the last (a `--wd-series` file).
#[derive(Debug, Clone, PartialEq)]
pub struct WdTable {
    time_s: Vec<f64>,
    wd_deg: Vec<f64>,
}

impl WdTable {
    /// A table from strictly increasing, finite times (s, from the farm's construction) and
    /// finite directions (degrees), at least two rows.
    pub fn new(time_s: Vec<f64>, wd_deg: Vec<f64>) -> Result<Self, String> {
        if time_s.len() != wd_deg.len() {
            return Err(format!(
                "{} times but {} directions",
                time_s.len(),
                wd_deg.len()
            ));
        }
        if time_s.len() < 2 {
            return Err(format!("need at least 2 rows, got {}", time_s.len()));
        }
        for (k, (&t, &w)) in time_s.iter().zip(&wd_deg).enumerate() {
            if !t.is_finite() || !w.is_finite() {
                return Err(format!("row {}: time {t} s, wd {w}: must be finite", k + 1));
            }
            if k > 0 && t <= time_s[k - 1] {
                return Err(format!(
                    "row {}: time {t} s does not increase (row {} has {} s)",
                    k + 1,
                    k,
                    time_s[k - 1]
                ));
            }
        }
        Ok(Self { time_s, wd_deg })
    }

    /// Read a CSV with columns `time_s,wd` (other columns are ignored).
    pub fn load_csv(path: impl AsRef<std::path::Path>) -> Result<Self, SeriesError> {
        let shown = path.as_ref().display().to_string();
        let err = |message: String| SeriesError::File {
            path: shown.clone(),
            message,
        };
        let mut rdr = csv::Reader::from_path(path.as_ref()).map_err(|e| err(e.to_string()))?;
        let headers = rdr.headers().map_err(|e| err(e.to_string()))?.clone();
        let col = |n: &str| {
            headers.iter().position(|h| h.trim() == n).ok_or_else(|| {
                err(format!(
                    "missing column `{n}` (the columns are `time_s,wd`)"
                ))
            })
        };
        let (it, iw) = (col("time_s")?, col("wd")?);
        let (mut t, mut w) = (vec![], vec![]);
        for (row, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| err(format!("row {}: {e}", row + 1)))?;
            let get = |i: usize, name: &str| -> Result<f64, SeriesError> {
                let cell = rec.get(i).unwrap_or("").trim();
                cell.parse().map_err(|_| {
                    err(format!(
                        "row {}: `{name}` is `{cell}`, not a number",
                        row + 1
                    ))
                })
            };
            t.push(get(it, "time_s")?);
            w.push(get(iw, "wd")?);
        }
        Self::new(t, w).map_err(err)
    }

    /// The rows' times (s).
    pub fn time_s(&self) -> &[f64] {
        &self.time_s
    }

    /// The rows' directions (degrees).
    pub fn wd_deg(&self) -> &[f64] {
        &self.wd_deg
    }

    /// The last row's time (s).
    pub fn end_time(&self) -> f64 {
        *self.time_s.last().expect("at least two rows")
    }

    /// The direction at `t` (degrees).
    pub fn at(&self, t: f64) -> f64 {
        let n = self.time_s.len();
        if t <= self.time_s[0] {
            return self.wd_deg[0];
        }
        if t >= self.time_s[n - 1] {
            return self.wd_deg[n - 1];
        }
        let k = self.time_s.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (self.time_s[k], self.time_s[k + 1]);
        let slope = (self.wd_deg[k + 1] - self.wd_deg[k]) / (t1 - t0);
        slope * (t - t0) + self.wd_deg[k]
    }

    /// `n` samples, one every `dt` s from t = 0: the `wd_lst` of a [`WindDirectionSeries`].
    pub fn sample(&self, dt: f64, n: usize) -> Vec<f64> {
        (0..n).map(|k| self.at(k as f64 * dt)).collect()
    }
}

/// The wind direction of one episode (degrees, meteorological), sampled every `dt` seconds
/// from t = 0, with DYNAMIKS' split into the frame and the tilt.
#[derive(Debug, Clone, PartialEq)]
pub struct WindDirectionSeries {
    dt: f64,
    update_interval: f64,
    /// The samples, unwrapped (no jump of more than 180° between neighbours).
    wd: Vec<f64>,
    /// The frame: the mean of a forward and a backward rate-limited pass over `wd`.
    slow: Vec<f64>,
    /// `wd − slow`: what the tilt of the mean wind carries.
    small: Vec<f64>,
}

impl WindDirectionSeries {
    /// The series `wd_deg` (one sample every `dt` s from t = 0), whose frame moves by at most
    /// `max_step_deg · dt / update_interval` per sample and is applied every `update_interval`
    /// seconds (DYNAMIKS' `MetmastSite(wd_lst, dt, max_wd_step, update_interval)`).
    ///
    /// One deliberate difference: DYNAMIKS takes the frame modulo 360° and subtracts it from
    /// the unwrapped samples, so a series that crosses north interpolates across a 360° jump;
    /// here frame and samples stay unwrapped (the same numbers wherever no sample crosses 0°).
    pub fn new(
        wd_deg: &[f64],
        dt: f64,
        max_step_deg: f64,
        update_interval: f64,
    ) -> Result<Self, SeriesError> {
        if wd_deg.len() < 2 {
            return Err(SeriesError::TooShort(wd_deg.len()));
        }
        if let Some((index, &value)) = wd_deg.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SeriesError::NotFinite { index, value });
        }
        for (field, value) in [
            ("dt", dt),
            ("max_wd_step", max_step_deg),
            ("update_interval", update_interval),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SeriesError::NotPositive { field, value });
            }
        }
        let wd = unwrap_deg(wd_deg);
        let max_step = max_step_deg * (dt / update_interval);
        let forward = rate_limited(wd.iter().copied(), max_step);
        let mut backward = rate_limited(wd.iter().rev().copied(), max_step);
        backward.reverse();
        let slow: Vec<f64> = forward
            .iter()
            .zip(&backward)
            .map(|(f, b)| (f + b) / 2.0)
            .collect();
        let small = wd.iter().zip(&slow).map(|(w, s)| w - s).collect();
        Ok(Self {
            dt,
            update_interval,
            wd,
            slow,
            small,
        })
    }

    /// The series with WindGym's limits for `layout` (rotor diameter `diameter` m): frame
    /// steps of at most `MAX_TURBINE_MOVE · 360 / (2π · max_dist)` degrees, `max_dist` the
    /// largest distance of a turbine from the layout's bounding-box centre (at least D/2),
    /// updated every `dt`.
    pub fn windgym(
        wd_deg: &[f64],
        dt: f64,
        layout: &Layout,
        diameter: f64,
    ) -> Result<Self, SeriesError> {
        Self::new(wd_deg, dt, windgym_max_step_deg(layout, diameter), dt)
    }

    /// Sample spacing (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// How often the frame is updated (s).
    pub fn update_interval(&self) -> f64 {
        self.update_interval
    }
    /// The time of the last sample (s); later times hold its values.
    pub fn end_time(&self) -> f64 {
        (self.wd.len() - 1) as f64 * self.dt
    }
    /// The true wind direction at `t` (degrees, unwrapped).
    pub fn wd_deg(&self, t: f64) -> f64 {
        interp(&self.wd, self.dt, t)
    }
    /// The frame's wind direction at `t` (degrees, unwrapped).
    pub fn frame_deg(&self, t: f64) -> f64 {
        interp(&self.slow, self.dt, t)
    }
    /// The tilt of the mean wind inside the frame at `t` (degrees): the wind blows from
    /// `frame + tilt`, so the mean wind in the frame is ws·(cos θ, −sin θ, 0).
    pub fn tilt_deg(&self, t: f64) -> f64 {
        interp(&self.small, self.dt, t)
    }
    /// Whether any sample is tilted (the series turns faster than the frame may somewhere).
    pub fn has_tilt(&self) -> bool {
        self.small.iter().any(|&s| s != 0.0)
    }
}

/// WindGym's frame step limit for `layout` (degrees per update; see
/// [`WindDirectionSeries::windgym`]).
pub fn windgym_max_step_deg(layout: &Layout, diameter: f64) -> f64 {
    let (ce, cn) = layout.bbox_centre();
    let max_dist = (0..layout.len())
        .map(|i| (layout.x()[i] - ce).hypot(layout.y()[i] - cn))
        .fold(0.5 * diameter, f64::max);
    MAX_TURBINE_MOVE * 360.0 / (2.0 * std::f64::consts::PI * max_dist)
}

/// `numpy.unwrap(v, period=360)`: each sample moved by whole turns so that no neighbour
/// differs by more than 180°.
fn unwrap_deg(v: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(v.len());
    let mut shift = 0.0;
    out.push(v[0]);
    for k in 1..v.len() {
        let d = v[k] - v[k - 1];
        // numpy: ddmod = mod(d + 180, 360) − 180, with −180 kept as +180 where d > 0.
        let mut dd = (d + 180.0).rem_euclid(360.0) - 180.0;
        if dd == -180.0 && d > 0.0 {
            dd = 180.0;
        }
        if d.abs() >= 180.0 {
            shift += dd - d;
        }
        out.push(v[k] + shift);
    }
    out
}

/// Each value moves from the previous output by at most `max_step` (DYNAMIKS' `get_wd_lim`).
fn rate_limited(v: impl Iterator<Item = f64>, max_step: f64) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for x in v {
        match out.last() {
            None => out.push(x),
            Some(&prev) => out.push(prev + (x - prev).clamp(-max_step, max_step)),
        }
    }
    out
}

/// `numpy.interp(t, k·dt, y)`: linear between samples, the end values held outside them.
fn interp(y: &[f64], dt: f64, t: f64) -> f64 {
    let n = y.len();
    let last = (n - 1) as f64 * dt;
    if t.is_nan() {
        return f64::NAN;
    }
    if t <= 0.0 {
        return y[0];
    }
    if t >= last {
        return y[n - 1];
    }
    let mut j = ((t / dt).floor() as usize).min(n - 2);
    // The sample grid is k·dt; keep x_j ≤ t < x_{j+1} exactly as numpy's search does.
    while j > 0 && (j as f64) * dt > t {
        j -= 1;
    }
    while j + 1 < n - 1 && ((j + 1) as f64) * dt <= t {
        j += 1;
    }
    let (x0, x1) = (j as f64 * dt, (j + 1) as f64 * dt);
    let slope = (y[j + 1] - y[j]) / (x1 - x0);
    slope * (t - x0) + y[j]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slow_series_is_all_frame() {
        // 0.1° per sample under a 0.4° limit: the frame is the series, no tilt.
        let wd: Vec<f64> = (0..50).map(|k| 265.0 + 0.1 * k as f64).collect();
        let s = WindDirectionSeries::new(&wd, 5.0, 0.4, 5.0).unwrap();
        assert!(!s.has_tilt());
        for (k, &w) in wd.iter().enumerate() {
            assert_eq!(s.frame_deg(5.0 * k as f64), w);
        }
    }

    #[test]
    fn a_jump_is_tilted_and_the_frame_slews_at_the_limit() {
        let wd: Vec<f64> = (0..40)
            .map(|k| if k < 20 { 270.0 } else { 275.0 })
            .collect();
        let s = WindDirectionSeries::new(&wd, 5.0, 0.5, 5.0).unwrap();
        assert!(s.has_tilt());
        for (k, &w) in wd.iter().enumerate().skip(1) {
            let (a, b) = (
                s.frame_deg(5.0 * (k - 1) as f64),
                s.frame_deg(5.0 * k as f64),
            );
            assert!((b - a).abs() <= 0.5 + 1e-12, "sample {k}: {a} -> {b}");
            let t = 5.0 * k as f64;
            assert!((s.frame_deg(t) + s.tilt_deg(t) - w).abs() < 1e-12);
        }
        // Either side of the jump the forward pass has moved one step (270.5 at sample 20)
        // and the backward one has not (274.5 at sample 19): the frame straddles the midpoint.
        assert!((s.frame_deg(5.0 * 19.0) - 272.25).abs() < 1e-12);
        assert!((s.frame_deg(5.0 * 20.0) - 272.75).abs() < 1e-12);
    }

    #[test]
    fn interpolation_holds_the_ends_and_is_linear_between() {
        let s = WindDirectionSeries::new(&[270.0, 271.0, 273.0], 2.0, 10.0, 2.0).unwrap();
        assert_eq!(s.wd_deg(-1.0), 270.0);
        assert_eq!(s.wd_deg(1.0), 270.5);
        assert_eq!(s.wd_deg(3.0), 272.0);
        assert_eq!(s.wd_deg(4.0), 273.0);
        assert_eq!(s.wd_deg(99.0), 273.0);
        assert_eq!(s.end_time(), 4.0);
    }

    #[test]
    fn samples_across_north_are_unwrapped() {
        let s = WindDirectionSeries::new(&[359.0, 1.0, 3.0], 1.0, 10.0, 1.0).unwrap();
        assert_eq!(s.wd_deg(1.0), 361.0);
        assert_eq!(s.wd_deg(0.5), 360.0);
        assert_eq!(unwrap_deg(&[10.0, 350.0, 10.0]), vec![10.0, -10.0, 10.0]);
    }

    fn write(name: &str, body: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("wd-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        p
    }

    #[test]
    fn a_table_interpolates_and_holds_its_ends() {
        let p = write("ok.csv", "time_s,wd,note\n0,270,a\n100,275,b\n300,265,c\n");
        let t = WdTable::load_csv(&p).unwrap();
        assert_eq!(t.at(-5.0), 270.0);
        assert_eq!(t.at(50.0), 272.5);
        assert_eq!(t.at(200.0), 270.0);
        assert_eq!(t.at(1e6), 265.0);
        assert_eq!(t.sample(100.0, 5), vec![270.0, 275.0, 270.0, 265.0, 265.0]);
        assert_eq!(t.end_time(), 300.0);
    }

    #[test]
    fn bad_tables_name_the_file_and_the_row() {
        for (name, body, want) in [
            (
                "nocol.csv",
                "t,wd\n0,270\n5,271\n",
                "missing column `time_s`",
            ),
            ("short.csv", "time_s,wd\n0,270\n", "at least 2 rows"),
            ("nan.csv", "time_s,wd\n0,270\n5,NaN\n", "row 2"),
            (
                "text.csv",
                "time_s,wd\n0,270\n5,west\n",
                "row 2: `wd` is `west`",
            ),
            (
                "back.csv",
                "time_s,wd\n0,270\n5,271\n5,272\n",
                "row 3: time 5 s does not increase",
            ),
        ] {
            let p = write(name, body);
            let e = WdTable::load_csv(&p).unwrap_err().to_string();
            assert!(e.contains(name) && e.contains(want), "{name}: {e}");
            assert_eq!(e.lines().count(), 1, "{e}");
        }
        let e = WdTable::load_csv("/nonexistent/wd.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("/nonexistent/wd.csv"), "{e}");
    }

    #[test]
    fn windgym_limit_of_the_paper_farm() {
        // Two turbines 560 m apart: max_dist 280 m, 2 m · 360 / (2π · 280) = 0.409°.
        let l = Layout::paper(80.0);
        let step = windgym_max_step_deg(&l, 80.0);
        assert!((step - 0.409_255_567).abs() < 1e-8, "{step}");
    }

    #[test]
    fn bad_series_are_refused_naming_the_sample() {
        assert_eq!(
            WindDirectionSeries::new(&[270.0], 5.0, 0.4, 5.0),
            Err(SeriesError::TooShort(1))
        );
        let e = WindDirectionSeries::new(&[270.0, f64::NAN], 5.0, 0.4, 5.0).unwrap_err();
        assert!(e.to_string().contains("sample 1"), "{e}");
        let e = WindDirectionSeries::new(&[270.0, 271.0], 0.0, 0.4, 5.0).unwrap_err();
        assert!(e.to_string().contains("`dt`"), "{e}");
    }
}
