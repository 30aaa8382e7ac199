//! The turbulent inflow a farm is configured with (`twin.dwm.turbulence` in the environment's
//! TOML, docs/turbulence.md#turbulence-in-the-environment): which kind of field, its TI and
//! Mann parameters, the box grid (sized from the farm when not given), and how one seed and a
//! per-episode draw give each episode its own realisation.

use super::mann::MannParams;
use super::{check_non_negative, check_positive, grid_len, TurbulenceError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Which ambient field the farm sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TurbulenceKind {
    /// Laminar inflow (the paper, WindGym's `None`): uniform wind, no fluctuations.
    #[default]
    None,
    /// A Mann box generated from `length_scale`, `gamma` and `seed`, scaled to `ti`
    /// (WindGym's `MannGenerate`/`MannFixed`).
    Mann,
    /// Uncorrelated white noise at `ti` (WindGym's `Random`).
    Random,
    /// A box read from HAWC2 files `path` + `u.turb`/`v.turb`/`w.turb` on the grid `n` at
    /// `spacing`, scaled to `ti` by its sample σ_u (WindGym's `MannLoad`).
    File,
}

/// The wake-added turbulence model (docs/turbulence.md#wake-added-turbulence), DYNAMIKS'
/// `IsotropicMannTurbulence` family; only with a turbulent `kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AddedTurbulenceKind {
    /// No added turbulence (the default; DYNAMIKS' `addedTurbulenceModel=None`).
    #[default]
    None,
    /// `AutoScalingIsotropicMannTurbulence()`: an isotropic 128³ Mann box, σ_u 1 m/s, anchored
    /// at each source rotor.
    Autoscaling,
    /// `SynchronizedAutoScalingIsotropicMannTurbulence()`: the same box on the site box's grid
    /// spacing, with numpy's seeded per-turbine offsets (needs a box, not white noise).
    Synchronized,
}

impl AddedTurbulenceKind {
    /// No added turbulence?
    pub fn is_none(&self) -> bool {
        *self == AddedTurbulenceKind::None
    }
}

/// `twin.dwm.turbulence`: every key is optional; the default is laminar.
///
/// Each episode gets its own realisation from a 64-bit draw (the environment takes it from the
/// episode's seed): a Mann or file box is one box per (parameters, seed), shared by every farm
/// of the process, and the draw picks where in it the farm starts (a uniform x and y offset
/// into the periodic box); white noise is seeded from `seed` and the draw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurbulenceConfig {
    /// The kind of field (`none`, `mann`, `random`, `file`).
    pub kind: TurbulenceKind,
    /// Turbulence intensity σ_u/U the field is scaled to; also the TI of the Ainslie eddy
    /// viscosity (DYNAMIKS hands the field's TI to it). In [0, 1).
    pub ti: f64,
    /// Mann length scale L (m).
    pub length_scale: f64,
    /// Mann shear anisotropy Γ (0 = isotropic).
    pub gamma: f64,
    /// Seed of the Mann box (the box is the same in every episode; the draw moves the farm in
    /// it) or of the white noise (mixed with the episode's draw).
    pub seed: u64,
    /// Base name of the HAWC2 files for `kind = "file"` (hipersim's names: base + `u.turb`,
    /// `v.turb`, `w.turb`).
    pub path: Option<PathBuf>,
    /// Box grid points (nx, ny, nz); by default sized from the farm
    /// ([`TurbulenceConfig::grid`]). Required for `kind = "file"` (the files carry no grid).
    pub n: Option<[usize; 3]>,
    /// Grid spacing (dx, dy, dz) in m; by default D/10 on every axis.
    pub spacing: Option<[f64; 3]>,
    /// Wake-added turbulence (`none`, `autoscaling`, `synchronized`); left out of a serialised
    /// configuration when `none`, so configurations without it serialise as before.
    #[serde(skip_serializing_if = "AddedTurbulenceKind::is_none")]
    pub added: AddedTurbulenceKind,
}

impl Default for TurbulenceConfig {
    fn default() -> Self {
        TurbulenceConfig {
            kind: TurbulenceKind::None,
            ti: 0.07,
            length_scale: 33.6,
            gamma: 3.9,
            seed: 1,
            path: None,
            n: None,
            spacing: None,
            added: AddedTurbulenceKind::None,
        }
    }
}

/// Box points along x when the grid is sized from the farm: at D/10 spacing 2048 points are
/// 205 D (16.4 km for the V80), so the inflow repeats only after 2 500 s at 6.5 m/s, longer than
/// a paper episode's spin-up, warm-up and 200 agent steps (2 285 s).
pub const DEFAULT_NX: usize = 2048;

/// A box axis sized from the farm gets a multiple of this many points (FFT-friendly sizes).
const GRID_MULTIPLE: usize = 16;

/// Why a turbulence setting was refused: the key (relative to `turbulence.`) and the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid `turbulence.{key}`: {message}")]
pub struct TurbulenceConfigError {
    /// The offending key, e.g. `ti` or `n`.
    pub key: &'static str,
    /// What is wrong with it.
    pub message: String,
}

/// Why `added = "synchronized"` is refused with white noise: its offsets live on the site
/// box's grid. [`TurbulenceConfig::validate`] says so; the farm's builder holds to it too.
pub const SYNCHRONIZED_NEEDS_A_BOX: &str = "`added = \"synchronized\"` needs a gridded site box (kind \"mann\" or \"file\"), not white noise";

fn bad(key: &'static str, message: impl Into<String>) -> TurbulenceConfigError {
    TurbulenceConfigError {
        key,
        message: message.into(),
    }
}

impl TurbulenceConfig {
    /// Laminar inflow?
    pub fn is_none(&self) -> bool {
        self.kind == TurbulenceKind::None
    }

    /// Checks the settings that do not need the farm, naming the first bad key.
    pub fn validate(&self) -> Result<(), TurbulenceConfigError> {
        if self.is_none() {
            if !self.added.is_none() {
                return Err(bad(
                    "added",
                    "wake-added turbulence needs a turbulent inflow (`kind` \"mann\", \"random\" or \"file\"); laminar inflow is `added = \"none\"`",
                ));
            }
            return Ok(());
        }
        if self.kind == TurbulenceKind::Random && self.added == AddedTurbulenceKind::Synchronized {
            return Err(bad("added", SYNCHRONIZED_NEEDS_A_BOX));
        }
        let e = |key, err: TurbulenceError| bad(key, err.to_string());
        check_non_negative("TI", self.ti).map_err(|x| e("ti", x))?;
        if self.ti >= 1.0 {
            return Err(bad("ti", format!("must be below 1, got {}", self.ti)));
        }
        if self.kind == TurbulenceKind::Mann {
            check_positive("length_scale", self.length_scale).map_err(|x| e("length_scale", x))?;
            check_non_negative("gamma", self.gamma).map_err(|x| e("gamma", x))?;
        }
        if let Some(s) = self.spacing {
            for d in s {
                check_positive("spacing", d).map_err(|x| e("spacing", x))?;
            }
        }
        if let Some(n) = self.n {
            grid_len(n).map_err(|x| e("n", x))?;
            if self.kind == TurbulenceKind::Mann && n.iter().any(|v| v % 2 != 0) {
                return Err(bad(
                    "n",
                    format!("the Mann FFT needs even sizes, got {n:?}"),
                ));
            }
        }
        if self.kind == TurbulenceKind::File {
            if self.path.is_none() {
                return Err(bad(
                    "path",
                    "`kind = \"file\"` needs the HAWC2 files' base name",
                ));
            }
            if self.n.is_none() {
                return Err(bad(
                    "n",
                    "`kind = \"file\"` needs the box grid (nx, ny, nz): HAWC2 files carry none",
                ));
            }
        }
        if self.kind != TurbulenceKind::Random && self.ti == 0.0 {
            return Err(bad(
                "ti",
                "a box cannot be scaled to TI 0 (laminar inflow is `kind = \"none\"`, with `twin.dwm.ti` for the eddy viscosity)",
            ));
        }
        Ok(())
    }

    /// The box grid (points, spacing) for a farm of rotor `diameter` and `hub_height` (m)
    /// whose turbines are at most `span` (m) apart: the configured `n` and `spacing` where
    /// given, else D/10 spacing, [`DEFAULT_NX`] points along x, enough across for the span plus
    /// 4 D (the farm at any wind direction, with room for its wakes to meander), and enough up
    /// for the hub height plus one diameter; both counts rounded up to a multiple of 16.
    pub fn grid(&self, diameter: f64, hub_height: f64, span: f64) -> ([usize; 3], [f64; 3]) {
        let spacing = self.spacing.unwrap_or([diameter / 10.0; 3]);
        let n = self.n.unwrap_or_else(|| {
            let points = |len: f64, d: f64| {
                let k = (len / d).ceil().max(1.0) as usize;
                k.div_ceil(GRID_MULTIPLE) * GRID_MULTIPLE
            };
            [
                DEFAULT_NX,
                points(span + 4.0 * diameter, spacing[1]),
                points(hub_height + diameter, spacing[2]),
            ]
        });
        (n, spacing)
    }

    /// Checks that the grid covers the farm: across, the span plus one diameter (so that no two
    /// rotors see the same periodic copy of the box); up, the top of the rotors.
    pub fn check_coverage(
        &self,
        n: [usize; 3],
        spacing: [f64; 3],
        diameter: f64,
        hub_height: f64,
        span: f64,
    ) -> Result<(), TurbulenceConfigError> {
        let key = if self.n.is_some() { "n" } else { "spacing" };
        let across = n[1] as f64 * spacing[1];
        if across < span + diameter {
            return Err(bad(
                key,
                format!(
                    "the box is {across:.0} m wide (ny·dy), the farm needs at least {:.0} m (its {span:.0} m span plus one rotor diameter)",
                    span + diameter
                ),
            ));
        }
        let up = n[2] as f64 * spacing[2];
        let top = hub_height + diameter / 2.0;
        if up < top {
            return Err(bad(
                key,
                format!("the box is {up:.0} m high (nz·dz), below the rotors' top at {top:.0} m"),
            ));
        }
        Ok(())
    }

    /// The Mann parameters of the configured box on grid (`n`, `spacing`): αε 1 (the field is
    /// scaled to `ti` when it is sampled), periodic on every axis (WindGym: no doubling).
    pub fn mann_params(&self, n: [usize; 3], spacing: [f64; 3]) -> MannParams {
        MannParams {
            alpha_epsilon: 1.0,
            length_scale: self.length_scale,
            gamma: self.gamma,
            n,
            spacing,
            double: [false; 3],
            seed: self.seed,
        }
    }

    /// The realisation of episode `draw`: offsets (x, y) as fractions in [0, 1) of the box's
    /// extent, and a white-noise seed. One ChaCha8 stream seeded from (`seed`, `draw`).
    pub fn realisation(&self, draw: u64) -> Realisation {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(draw);
        Realisation {
            offset_fraction: [rng.gen::<f64>(), rng.gen::<f64>()],
            noise_seed: rng.gen(),
        }
    }
}

/// What varies from episode to episode in a configured turbulent inflow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Realisation {
    /// Where the farm starts in the box: x and y offsets as fractions of its extent.
    pub offset_fraction: [f64; 2],
    /// Seed of the white-noise stream.
    pub noise_seed: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_laminar_and_valid() {
        let c = TurbulenceConfig::default();
        assert!(c.is_none());
        assert_eq!(c.validate(), Ok(()));
    }

    #[test]
    fn bad_keys_are_named() {
        let mann = TurbulenceConfig {
            kind: TurbulenceKind::Mann,
            ..TurbulenceConfig::default()
        };
        for (c, key) in [
            (
                TurbulenceConfig {
                    ti: -0.1,
                    ..mann.clone()
                },
                "ti",
            ),
            (
                TurbulenceConfig {
                    ti: 1.0,
                    ..mann.clone()
                },
                "ti",
            ),
            (
                TurbulenceConfig {
                    length_scale: -3.0,
                    ..mann.clone()
                },
                "length_scale",
            ),
            (
                TurbulenceConfig {
                    n: Some([64, 15, 16]),
                    ..mann.clone()
                },
                "n",
            ),
            (
                TurbulenceConfig {
                    spacing: Some([1.0, 0.0, 1.0]),
                    ..mann.clone()
                },
                "spacing",
            ),
            (
                TurbulenceConfig {
                    kind: TurbulenceKind::File,
                    n: Some([4, 4, 4]),
                    ..mann.clone()
                },
                "path",
            ),
            (
                TurbulenceConfig {
                    kind: TurbulenceKind::File,
                    path: Some("box_".into()),
                    ..mann.clone()
                },
                "n",
            ),
        ] {
            let e = c.validate().unwrap_err();
            assert_eq!(e.key, key, "{e}");
            assert!(e
                .to_string()
                .starts_with(&format!("invalid `turbulence.{key}`")));
        }
    }

    #[test]
    fn the_default_grid_covers_the_farm() {
        let c = TurbulenceConfig {
            kind: TurbulenceKind::Mann,
            ..TurbulenceConfig::default()
        };
        // The paper's farm: two V80s 7 D apart.
        let (n, s) = c.grid(80.0, 70.0, 560.0);
        assert_eq!(n, [2048, 112, 32]);
        assert_eq!(s, [8.0; 3]);
        assert_eq!(c.check_coverage(n, s, 80.0, 70.0, 560.0), Ok(()));
        let narrow = TurbulenceConfig {
            n: Some([64, 8, 32]),
            ..c.clone()
        };
        let e = narrow.check_coverage([64, 8, 32], s, 80.0, 70.0, 560.0);
        assert_eq!(e.unwrap_err().key, "n");
        let low = c.check_coverage([64, 112, 8], s, 80.0, 70.0, 560.0);
        assert!(low.unwrap_err().message.contains("rotors' top"));
    }

    #[test]
    fn realisations_differ_by_draw_and_repeat_by_seed() {
        let c = TurbulenceConfig::default();
        let (a, b) = (c.realisation(0), c.realisation(1));
        assert_ne!(a, b);
        assert_eq!(a, c.realisation(0));
        for f in a.offset_fraction {
            assert!((0.0..1.0).contains(&f));
        }
    }
}
