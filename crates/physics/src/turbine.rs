//! Wind turbines: power and thrust curves with the yaw model both wake models use.
//!
//! The default is the Vestas V80 of PyWake's Horns Rev 1 example
//! (docs/physics.md#steady-state-the-v80-turbine): D = 80 m, hub height 70 m, rated 2 MW,
//! tabulated power and CT from 3 to 25 m/s, linear interpolation with the end values held
//! (`np.interp` clamping, docs/physics.md#power-thrust-and-the-yaw-model). Yaw enters only
//! through the rotor-normal speed (PyWake's `SimpleYawModel`, same sections):
//! P(U, γ) = P_tab(U cos γ) and CT(U, γ) = CT_tab(U cos γ)·cos²γ.
//!
//! Users can describe their own turbine in a small TOML or CSV file ([`Turbine::load`]).

use serde::{Deserialize, Serialize};
use std::path::Path;

/// Errors building or loading a [`Turbine`].
#[derive(Debug, thiserror::Error)]
pub enum TurbineError {
    /// The file could not be read.
    #[error("cannot read turbine file {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// The file could not be parsed.
    #[error("cannot parse turbine file {path}: {message}")]
    Parse { path: String, message: String },
    /// The tables or dimensions are not physical.
    #[error("invalid turbine `{name}`: {message}")]
    Invalid { name: String, message: String },
}

/// A horizontal-axis wind turbine described by tabulated power and thrust curves.
///
/// It serialises as the TOML file form of [`Turbine::load`] (the table itself), and
/// deserialising checks the table as [`Turbine::new`] does, so a run directory can record its
/// turbine and read it back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "TurbineFile", try_from = "TurbineFile")]
pub struct Turbine {
    name: String,
    diameter: f64,
    hub_height: f64,
    ws: Vec<f64>,
    power: Vec<f64>,
    ct: Vec<f64>,
    rated_power: f64,
}

/// V80 table (docs/physics.md#steady-state-the-v80-turbine): wind speed (m/s), power (kW), CT.
const V80_TABLE: [(f64, f64, f64); 23] = [
    (3.0, 0.0, 0.000),
    (4.0, 66.6, 0.818),
    (5.0, 154.0, 0.806),
    (6.0, 282.0, 0.804),
    (7.0, 460.0, 0.805),
    (8.0, 696.0, 0.806),
    (9.0, 996.0, 0.807),
    (10.0, 1341.0, 0.793),
    (11.0, 1661.0, 0.739),
    (12.0, 1866.0, 0.709),
    (13.0, 1958.0, 0.409),
    (14.0, 1988.0, 0.314),
    (15.0, 1997.0, 0.249),
    (16.0, 1999.0, 0.202),
    (17.0, 2000.0, 0.167),
    (18.0, 2000.0, 0.140),
    (19.0, 2000.0, 0.119),
    (20.0, 2000.0, 0.102),
    (21.0, 2000.0, 0.088),
    (22.0, 2000.0, 0.077),
    (23.0, 2000.0, 0.067),
    (24.0, 2000.0, 0.060),
    (25.0, 2000.0, 0.053),
];

/// On-disk description of a turbine (TOML): scalar fields plus the three table columns.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TurbineFile {
    name: String,
    diameter_m: f64,
    hub_height_m: f64,
    ws_m_s: Vec<f64>,
    power_w: Vec<f64>,
    ct: Vec<f64>,
}

impl From<Turbine> for TurbineFile {
    fn from(t: Turbine) -> Self {
        Self {
            name: t.name,
            diameter_m: t.diameter,
            hub_height_m: t.hub_height,
            ws_m_s: t.ws,
            power_w: t.power,
            ct: t.ct,
        }
    }
}

impl TryFrom<TurbineFile> for Turbine {
    type Error = TurbineError;
    fn try_from(f: TurbineFile) -> Result<Self, TurbineError> {
        Self::new(
            f.name,
            f.diameter_m,
            f.hub_height_m,
            f.ws_m_s,
            f.power_w,
            f.ct,
        )
    }
}

impl Turbine {
    /// Build a turbine from its tables (power in W), checking that they are physical:
    /// equal lengths (≥ 2), strictly increasing wind speeds, power ≥ 0, CT in [0, 3].
    pub fn new(
        name: impl Into<String>,
        diameter: f64,
        hub_height: f64,
        ws: Vec<f64>,
        power: Vec<f64>,
        ct: Vec<f64>,
    ) -> Result<Self, TurbineError> {
        let name = name.into();
        let bad = |message: String| TurbineError::Invalid {
            name: name.clone(),
            message,
        };
        if !(diameter.is_finite() && diameter > 0.0) {
            return Err(bad(format!("diameter must be > 0 m, got {diameter}")));
        }
        if !(hub_height.is_finite() && hub_height > 0.0) {
            return Err(bad(format!("hub height must be > 0 m, got {hub_height}")));
        }
        if ws.len() < 2 || ws.len() != power.len() || ws.len() != ct.len() {
            return Err(bad(format!(
                "tables need ≥ 2 rows of equal length (ws {}, power {}, ct {})",
                ws.len(),
                power.len(),
                ct.len()
            )));
        }
        if ws.iter().any(|v| !v.is_finite() || *v < 0.0) || ws.windows(2).any(|w| w[1] <= w[0]) {
            return Err(bad("wind speeds must be ≥ 0 and strictly increasing".into()));
        }
        if power.iter().any(|p| !p.is_finite() || *p < 0.0) {
            return Err(bad("power values must be finite and ≥ 0 W".into()));
        }
        if ct
            .iter()
            .any(|c| !c.is_finite() || !(0.0..=3.0).contains(c))
        {
            return Err(bad("CT values must be within [0, 3]".into()));
        }
        let rated_power = power.iter().cloned().fold(0.0, f64::max);
        Ok(Self {
            name,
            diameter,
            hub_height,
            ws,
            power,
            ct,
            rated_power,
        })
    }

    /// The Vestas V80 of PyWake's Horns Rev 1 example
    /// (docs/physics.md#steady-state-the-v80-turbine).
    pub fn v80() -> Self {
        let ws = V80_TABLE.iter().map(|r| r.0).collect();
        let power = V80_TABLE.iter().map(|r| r.1 * 1e3).collect();
        let ct = V80_TABLE.iter().map(|r| r.2).collect();
        Self::new("V80", 80.0, 70.0, ws, power, ct).expect("the built-in V80 table is valid")
    }

    /// Load a turbine from a TOML file (`name`, `diameter_m`, `hub_height_m`, `ws_m_s`,
    /// `power_w`, `ct`) or a CSV file (header `ws_m_s,power_w,ct`; the name is the file stem
    /// and the diameter and hub height come from `# diameter_m = …` / `# hub_height_m = …`
    /// comment lines at the top).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, TurbineError> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| TurbineError::Io {
            path: shown.clone(),
            source,
        })?;
        let is_csv = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        if is_csv {
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "turbine".into());
            Self::from_csv_str(&stem, &text).map_err(|e| match e {
                TurbineError::Parse { message, .. } => TurbineError::Parse {
                    path: shown,
                    message,
                },
                other => other,
            })
        } else {
            Self::from_toml_str(&text).map_err(|e| match e {
                TurbineError::Parse { message, .. } => TurbineError::Parse {
                    path: shown,
                    message,
                },
                other => other,
            })
        }
    }

    /// Parse the TOML form described in [`Turbine::load`].
    pub fn from_toml_str(text: &str) -> Result<Self, TurbineError> {
        let f: TurbineFile = toml::from_str(text).map_err(|e| TurbineError::Parse {
            path: "<toml>".into(),
            message: e.to_string(),
        })?;
        f.try_into()
    }

    /// The TOML form described in [`Turbine::load`]; [`Turbine::from_toml_str`] reads it back
    /// to an equal turbine.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(&TurbineFile::from(self.clone())).expect("a turbine table is valid TOML")
    }

    /// Parse the CSV form described in [`Turbine::load`].
    pub fn from_csv_str(name: &str, text: &str) -> Result<Self, TurbineError> {
        let parse_err = |message: String| TurbineError::Parse {
            path: "<csv>".into(),
            message,
        };
        let mut diameter = None;
        let mut hub = None;
        let mut body = String::new();
        for line in text.lines() {
            let t = line.trim();
            if let Some(c) = t.strip_prefix('#') {
                if let Some((k, v)) = c.split_once('=') {
                    let v: f64 = v
                        .trim()
                        .parse()
                        .map_err(|_| parse_err(format!("bad number in comment `{t}`")))?;
                    match k.trim() {
                        "diameter_m" => diameter = Some(v),
                        "hub_height_m" => hub = Some(v),
                        _ => {}
                    }
                }
            } else if !t.is_empty() {
                body.push_str(t);
                body.push('\n');
            }
        }
        let diameter = diameter.ok_or_else(|| parse_err("missing `# diameter_m = …`".into()))?;
        let hub = hub.ok_or_else(|| parse_err("missing `# hub_height_m = …`".into()))?;
        let mut rdr = csv::Reader::from_reader(body.as_bytes());
        let headers = rdr.headers().map_err(|e| parse_err(e.to_string()))?.clone();
        let col = |n: &str| {
            headers
                .iter()
                .position(|h| h.trim() == n)
                .ok_or_else(|| parse_err(format!("missing column `{n}`")))
        };
        let (iw, ip, ic) = (col("ws_m_s")?, col("power_w")?, col("ct")?);
        let (mut ws, mut power, mut ct) = (vec![], vec![], vec![]);
        for (row, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| parse_err(e.to_string()))?;
            let get = |i: usize| -> Result<f64, TurbineError> {
                rec.get(i)
                    .and_then(|s| s.trim().parse().ok())
                    .ok_or_else(|| parse_err(format!("row {}: bad number", row + 1)))
            };
            ws.push(get(iw)?);
            power.push(get(ip)?);
            ct.push(get(ic)?);
        }
        Self::new(name, diameter, hub, ws, power, ct)
    }

    /// The turbine's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Rotor diameter D (m).
    pub fn diameter(&self) -> f64 {
        self.diameter
    }
    /// Hub height (m).
    pub fn hub_height(&self) -> f64 {
        self.hub_height
    }
    /// Rated (maximum tabulated) power (W).
    pub fn rated_power(&self) -> f64 {
        self.rated_power
    }
    /// The tabulated wind speeds (m/s).
    pub fn table_ws(&self) -> &[f64] {
        &self.ws
    }

    /// Tabulated power (W) at rotor-normal speed `u` (m/s): linear, ends held.
    pub fn power_table(&self, u: f64) -> f64 {
        interp(&self.ws, &self.power, u)
    }

    /// Tabulated CT at rotor-normal speed `u` (m/s): linear, ends held.
    pub fn ct_table(&self, u: f64) -> f64 {
        interp(&self.ws, &self.ct, u)
    }

    /// Power (W) at inflow speed `u` (m/s) and yaw misalignment `yaw` (rad): P_tab(u cos γ).
    pub fn power(&self, u: f64, yaw: f64) -> f64 {
        self.power_table(u * yaw.cos())
    }

    /// Thrust coefficient at inflow `u` (m/s) and yaw `yaw` (rad): CT_tab(u cos γ)·cos²γ.
    pub fn ct(&self, u: f64, yaw: f64) -> f64 {
        let c = yaw.cos();
        self.ct_table(u * c) * c * c
    }
}

/// Rotor-average axial induction from CT, Madsen's polynomial
/// (docs/physics.md#power-thrust-and-the-yaw-model, PyWake `ct2a_madsen`):
/// a = CT·(0.2460 + CT·(0.0586 + CT·0.0883)).
pub fn ct2a_madsen(ct: f64) -> f64 {
    ct * (0.2460 + ct * (0.0586 + ct * 0.0883))
}

/// `np.interp`: piecewise-linear through (xs, ys), constant beyond either end.
pub(crate) fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if x <= xs[0] {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    // Binary search for the interval [xs[i], xs[i+1]) containing x.
    let i = match xs.partition_point(|&v| v <= x) {
        0 => 0,
        k => k - 1,
    };
    let t = (x - xs[i]) / (xs[i + 1] - xs[i]);
    ys[i] + t * (ys[i + 1] - ys[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn v80_checkpoint_c1() {
        // docs/physics.md#c1-v80-power-and-thrust.
        let t = Turbine::v80();
        assert!((t.power(6.5, 0.0) - 371_000.0).abs() < 1e-6);
        assert!((t.ct(6.5, 0.0) - 0.8045).abs() < 1e-12);
        let g20 = 20f64.to_radians();
        assert!((t.power(6.5, g20) - 301_224.36).abs() < 0.01);
        assert!((t.ct(6.5, g20) - 0.710045).abs() < 1e-6);
        assert!((t.power(6.5, 25f64.to_radians()) - 268_048.0).abs() < 1.0);
        assert!((t.power(6.5, 30f64.to_radians()) - 234_533.0).abs() < 1.0);
        assert_eq!(t.rated_power(), 2.0e6);
    }

    #[test]
    fn clamped_ends() {
        let t = Turbine::v80();
        assert_eq!(t.power_table(2.0), 0.0);
        assert_eq!(t.power_table(40.0), 2.0e6);
        assert_eq!(t.ct_table(40.0), 0.053);
        assert_eq!(t.ct_table(0.0), 0.0);
    }

    #[test]
    fn toml_and_csv_round_trip() {
        let toml = r#"
name = "Toy"
diameter_m = 100.0
hub_height_m = 90.0
ws_m_s = [3.0, 10.0, 25.0]
power_w = [0.0, 3.0e6, 3.0e6]
ct = [0.8, 0.8, 0.1]
"#;
        let t = Turbine::from_toml_str(toml).unwrap();
        assert_eq!(t.rated_power(), 3.0e6);
        assert!((t.power_table(6.5) - 1.5e6).abs() < 1e-6);
        let csv = "# diameter_m = 100\n# hub_height_m = 90\nws_m_s,power_w,ct\n3,0,0.8\n10,3e6,0.8\n25,3e6,0.1\n";
        let c = Turbine::from_csv_str("Toy", csv).unwrap();
        assert_eq!(c, t);
    }

    #[test]
    fn serialised_turbine_reads_back_equal_and_is_checked() {
        let t = Turbine::v80();
        let back = Turbine::from_toml_str(&t.to_toml_string()).unwrap();
        assert_eq!(back, t);
        let mut toml = t.to_toml_string();
        toml = toml.replace("diameter_m = 80.0", "diameter_m = -80.0");
        let e = Turbine::from_toml_str(&toml).unwrap_err();
        assert!(e.to_string().contains("diameter"), "{e}");
    }

    #[test]
    fn invalid_tables_are_rejected_with_reason() {
        let e = Turbine::new(
            "X",
            80.0,
            70.0,
            vec![3.0, 2.0],
            vec![0.0, 1.0],
            vec![0.1, 0.1],
        )
        .unwrap_err();
        assert!(e.to_string().contains("strictly increasing"), "{e}");
        let e = Turbine::new(
            "X",
            -1.0,
            70.0,
            vec![3.0, 4.0],
            vec![0.0, 1.0],
            vec![0.1, 0.1],
        )
        .unwrap_err();
        assert!(e.to_string().contains("diameter"), "{e}");
        let e = Turbine::from_toml_str("name='x'\ndiameter_m=1\n").unwrap_err();
        assert!(matches!(e, TurbineError::Parse { .. }));
    }

    #[test]
    fn ct2a_matches_spec() {
        // a_mean = 0.281811 at CT 0.8045
        // (docs/physics.md#profile-creation-madsen-boundary-condition).
        assert!((ct2a_madsen(0.8045) - 0.281811).abs() < 1e-6);
    }
}
