//! Sensors and the observation vector (docs/decisions.md#observation, docs/decisions.md#sensing).
//!
//! Each turbine has four sensors ([`Signal`]): wind speed, wind direction, yaw and power. A
//! *reading* ([`Reading`]) is one agent step's mean of each (what the sensor reports for the
//! step). A [`History`] keeps the last `history + 1` readings of every sensor, as they were
//! sensed: an error model corrupts a reading once, when it is taken, and the history keeps it.
//!
//! # Layout
//!
//! With `H` = `history` (10 in the paper) and `n` turbines the observation has
//! `n · 4 · (H + 1)` entries (88 for 2 turbines), turbine-major, then signal, then time:
//!
//! ```text
//! index(turbine i, signal s, age a) = i·4·(H+1) + s·(H+1) + (H − a)
//! ```
//!
//! with `s` = 0 ws, 1 wd, 2 yaw, 3 power and age `a` = 0 for the current step, `a` = H for the
//! oldest. Inside each group of `H + 1` the entries are **chronological**: oldest first,
//! current last. Each entry is scaled to [−1, 1] by [`ObservationScale`] (paper: ws/15 − 1,
//! wd/180 − 1, yaw/45, P/1e6 − 1) and clipped.
//!
//! WindGym orders each group as `[m9, m9, m1, …, m8, m0]` (docs/decisions.md#d6-history-order);
//! [`windgym_order`] maps our vector to that layout so the two can be compared.
//!
//! # What follows the history
//!
//! Optional blocks follow the sensed history, in this order ([`ObservationLayout`], each present
//! only when its option is on, so an observation without them is the paper's):
//!
//! ```text
//! [ sensed history: n·4·(H+1) | anchor: n·4 | wd estimate: n | own yaw: n ]
//!   index(i, s, a) as above    | B + 4·i + s | B + A + i      | B + A + E + i
//! ```
//!
//! with `B` = n·4·(H + 1), `A` = 4n with `anchor` and 0 without, `E` = n with `wd_ewma_s` and
//! 0 without. The **anchor** (`EnvConfig::anchor`) is step 0's reading of every turbine,
//! turbine-major then signal, scaled like the signals and held for the whole episode; the
//! **wd estimate** (`EnvConfig::wd_ewma_s`) is each turbine's circular EWMA of its wind
//! direction ([`crate::wd_estimate`]), scaled like the wind direction; **own yaw**
//! (`EnvConfig::proprioception`) is each turbine's executed yaw, scaled like the yaw, and stays
//! last. The clean observation (the adversary's) has the same layout with the true readings.

use crate::config_error::ConfigError;
use serde::{Deserialize, Serialize};

/// Number of sensors per turbine.
pub const N_SIGNALS: usize = 4;

/// One agent-step reading of one turbine, indexed by [`Signal`]: `[ws (m/s), wd (deg),
/// yaw (deg), power (W)]`.
pub type Reading = [f64; N_SIGNALS];

/// A turbine sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Signal {
    /// Rotor-average wind speed (m/s).
    Ws = 0,
    /// Wind direction at the rotor (deg, meteorological).
    Wd = 1,
    /// Yaw misalignment (deg).
    Yaw = 2,
    /// Electrical power (W).
    Power = 3,
}

impl Signal {
    /// All signals in observation order.
    pub const ALL: [Signal; N_SIGNALS] = [Signal::Ws, Signal::Wd, Signal::Yaw, Signal::Power];

    /// The configuration name (`"ws"`, `"wd"`, `"yaw"`, `"power"`).
    pub fn name(self) -> &'static str {
        match self {
            Signal::Ws => "ws",
            Signal::Wd => "wd",
            Signal::Yaw => "yaw",
            Signal::Power => "power",
        }
    }

    /// Parse a configuration name; `key` names the setting in the error.
    pub fn parse(name: &str, key: &str) -> Result<Signal, ConfigError> {
        Signal::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| {
                ConfigError::new(
                    key,
                    format!("unknown signal `{name}` (expected ws, wd, yaw or power)"),
                )
            })
    }
}

/// The physical range of each signal that maps to [−1, 1] (docs/decisions.md#observation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObservationScale {
    /// Wind-speed range (m/s): paper [0, 30], so ws/15 − 1.
    pub ws_range: [f64; 2],
    /// Wind-direction range (deg): paper [0, 360], so wd/180 − 1.
    pub wd_range: [f64; 2],
    /// Yaw range (deg): paper [−45, 45], so yaw/45 (saturates beyond ±45°).
    pub yaw_range: [f64; 2],
    /// Power range (W): paper [0, 2e6] (V80 rated), so P/1e6 − 1.
    pub power_range: [f64; 2],
}

impl Default for ObservationScale {
    fn default() -> Self {
        Self {
            ws_range: [0.0, 30.0],
            wd_range: [0.0, 360.0],
            yaw_range: [-45.0, 45.0],
            power_range: [0.0, 2.0e6],
        }
    }
}

impl ObservationScale {
    /// Reject empty, inverted or non-finite ranges, naming the key (prefixed by `prefix`).
    pub fn validate(&self, prefix: &str) -> Result<(), ConfigError> {
        for (name, [lo, hi]) in [
            ("ws_range", self.ws_range),
            ("wd_range", self.wd_range),
            ("yaw_range", self.yaw_range),
            ("power_range", self.power_range),
        ] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(ConfigError::new(
                    format!("{prefix}{name}"),
                    format!("must be a finite range [lo, hi] with lo < hi, got [{lo}, {hi}]"),
                ));
            }
        }
        Ok(())
    }

    /// The range of `signal`.
    pub fn range(&self, signal: Signal) -> [f64; 2] {
        match signal {
            Signal::Ws => self.ws_range,
            Signal::Wd => self.wd_range,
            Signal::Yaw => self.yaw_range,
            Signal::Power => self.power_range,
        }
    }

    /// 2(x − lo)/(hi − lo) − 1, clipped to [−1, 1] and rounded to f32
    /// (docs/decisions.md#observation).
    pub fn scale(&self, signal: Signal, x: f64) -> f32 {
        let [lo, hi] = self.range(signal);
        (2.0 * (x - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0) as f32
    }

    /// The inverse of [`ObservationScale::scale`] (without the clip).
    pub fn unscale(&self, signal: Signal, s: f32) -> f64 {
        let [lo, hi] = self.range(signal);
        (f64::from(s) + 1.0) * 0.5 * (hi - lo) + lo
    }
}

/// Observation length for `n_turbines` and `history` previous steps: n · 4 · (history + 1).
pub fn observation_len(n_turbines: usize, history: usize) -> usize {
    n_turbines * N_SIGNALS * (history + 1)
}

/// Index of (turbine, signal, age) in the observation (see the module docs); age 0 is the
/// current step, age `history` the oldest.
///
/// # Panics
/// If `age > history`.
pub fn observation_index(history: usize, turbine: usize, signal: Signal, age: usize) -> usize {
    assert!(age <= history, "age {age} beyond the history of {history}");
    let group = history + 1;
    turbine * N_SIGNALS * group + signal as usize * group + (history - age)
}

/// Where each block of an observation starts (module docs, "What follows the history"):
/// the sensed history, then the anchor, the wind-direction estimate and own yaw where on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObservationLayout {
    n_turbines: usize,
    history: usize,
    anchor: bool,
    wd_estimate: bool,
    own_yaw: bool,
}

impl ObservationLayout {
    /// The layout for `n_turbines` and `history` previous steps, with or without each block.
    pub fn new(
        n_turbines: usize,
        history: usize,
        anchor: bool,
        wd_estimate: bool,
        own_yaw: bool,
    ) -> Self {
        Self {
            n_turbines,
            history,
            anchor,
            wd_estimate,
            own_yaw,
        }
    }

    /// Length of the sensed history, the observation's first block: n · 4 · (history + 1).
    pub fn history_len(&self) -> usize {
        observation_len(self.n_turbines, self.history)
    }

    fn anchor_start(&self) -> usize {
        self.history_len()
    }

    fn wd_estimate_start(&self) -> usize {
        self.anchor_start()
            + if self.anchor {
                N_SIGNALS * self.n_turbines
            } else {
                0
            }
    }

    fn own_yaw_start(&self) -> usize {
        self.wd_estimate_start() + if self.wd_estimate { self.n_turbines } else { 0 }
    }

    /// Length of the whole observation.
    pub fn total_len(&self) -> usize {
        self.own_yaw_start() + if self.own_yaw { self.n_turbines } else { 0 }
    }

    /// Index of (turbine, signal, age) in the sensed history ([`observation_index`]).
    pub fn history_index(&self, turbine: usize, signal: Signal, age: usize) -> usize {
        observation_index(self.history, turbine, signal, age)
    }

    /// Index of `turbine`'s anchored `signal` (step 0's reading); `None` without the anchor.
    pub fn anchor_index(&self, turbine: usize, signal: Signal) -> Option<usize> {
        self.anchor
            .then(|| self.anchor_start() + N_SIGNALS * turbine + signal as usize)
    }

    /// Index of `turbine`'s wind-direction estimate; `None` without one.
    pub fn wd_estimate_index(&self, turbine: usize) -> Option<usize> {
        self.wd_estimate.then(|| self.wd_estimate_start() + turbine)
    }

    /// Index of `turbine`'s own yaw (proprioception); `None` without it.
    pub fn own_yaw_index(&self, turbine: usize) -> Option<usize> {
        self.own_yaw.then(|| self.own_yaw_start() + turbine)
    }
}

/// Re-order our observation (chronological groups, `history` = 10, nothing after the history:
/// WindGym has no anchor, estimate or own yaw) into WindGym's layout, whose
/// group for each (turbine, signal) is `[m9, m9, m1, …, m8, m0]` with `m9` the newest of its
/// 10-entry deque (docs/decisions.md#d6-history-order): WindGym's slot 0 and 1 hold age 0, slot
/// k + 1 (k = 1…8) age 9 − k, slot 10 age 9. Our oldest entry (age 10) has no place in WindGym's
/// vector.
///
/// # Panics
/// If `obs` is not an observation with a history of 10 for `n_turbines`.
pub fn windgym_order(obs: &[f32], n_turbines: usize) -> Vec<f32> {
    const H: usize = 10;
    assert_eq!(
        obs.len(),
        observation_len(n_turbines, H),
        "88 values for 2 turbines"
    );
    let age_of_slot = |slot: usize| match slot {
        0 | 1 => 0,
        10 => 9,
        k => 10 - k,
    };
    let mut out = Vec::with_capacity(obs.len());
    for i in 0..n_turbines {
        for s in Signal::ALL {
            for slot in 0..=H {
                out.push(obs[observation_index(H, i, s, age_of_slot(slot))]);
            }
        }
    }
    out
}

/// The last `history + 1` readings of every turbine's sensors, in physical units.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    history: usize,
    /// Ring buffer of readings: `slots[t]` holds one [`Reading`] per turbine.
    slots: Vec<Vec<Reading>>,
    /// Index of the newest slot.
    head: usize,
    /// Readings pushed since the last clear (saturates at the capacity).
    filled: usize,
}

impl History {
    /// An empty history of `history` previous steps for `n_turbines`.
    ///
    /// # Panics
    /// If `history` is 0 (configurations are checked before: `history` must be ≥ 1).
    pub fn new(n_turbines: usize, history: usize) -> Self {
        assert!(history >= 1, "the history holds at least one previous step");
        Self {
            history,
            slots: vec![vec![[0.0; N_SIGNALS]; n_turbines]; history + 1],
            head: history,
            filled: 0,
        }
    }

    /// Number of previous steps kept.
    pub fn history(&self) -> usize {
        self.history
    }

    /// Readings pushed since the last clear, at most `history + 1`.
    pub fn readings(&self) -> usize {
        self.filled
    }

    /// Whether every slot holds a real reading.
    pub fn is_full(&self) -> bool {
        self.filled == self.history + 1
    }

    /// Forget everything (start of an episode).
    pub fn clear(&mut self) {
        self.filled = 0;
        self.head = self.history;
    }

    /// Append one reading per turbine, dropping the oldest.
    pub fn push(&mut self, readings: &[Reading]) {
        self.head = (self.head + 1) % (self.history + 1);
        self.slots[self.head].copy_from_slice(readings);
        self.filled = (self.filled + 1).min(self.history + 1);
    }

    /// The reading of `turbine` from `age` steps ago (0 = current).
    pub fn get(&self, turbine: usize, age: usize) -> &Reading {
        let n = self.history + 1;
        &self.slots[(self.head + n - age % n) % n][turbine]
    }

    /// The current readings, one per turbine.
    pub fn current(&self) -> &[Reading] {
        &self.slots[self.head]
    }

    /// Write the scaled, clipped observation (layout in the module docs) into `out`.
    pub fn write_observation(&self, scale: &ObservationScale, out: &mut [f32]) {
        let n_turbines = self.slots[0].len();
        assert_eq!(out.len(), observation_len(n_turbines, self.history));
        for i in 0..n_turbines {
            for s in Signal::ALL {
                for age in 0..=self.history {
                    out[observation_index(self.history, i, s, age)] =
                        scale.scale(s, self.get(i, age)[s as usize]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_turbine_signal_then_chronological() {
        let mut h = History::new(2, 10);
        // Reading k of turbine i: ws = k, wd = 100 + k, yaw = i, power = 1e5 · k.
        for k in 0..12 {
            let r = |i: usize| [k as f64, 100.0 + k as f64, i as f64, 1e5 * k as f64];
            h.push(&[r(0), r(1)]);
        }
        let mut obs = vec![0.0; 88];
        h.write_observation(&ObservationScale::default(), &mut obs);
        // Turbine 0's ws group holds readings 1 … 11, oldest first.
        for (j, v) in obs[..11].iter().enumerate() {
            assert_eq!(*v, ((j + 1) as f64 / 15.0 - 1.0) as f32);
        }
        // Turbine 1's wd group starts at 44 + 11; its current entry is last.
        assert_eq!(obs[44 + 11 + 10], (111.0 / 180.0 - 1.0) as f32);
        assert_eq!(obs[44 + 22], (1.0 / 45.0) as f32);
        assert_eq!(obs[33 + 10], (11e5 / 1e6 - 1.0) as f32);
        assert_eq!(observation_index(10, 1, Signal::Power, 0), 87);
        assert_eq!(observation_index(10, 0, Signal::Wd, 10), 11);
    }

    #[test]
    fn the_blocks_after_the_history_are_anchor_estimate_own_yaw() {
        // 2 turbines, history 10: 88 history entries, then 8 anchor, 2 estimate, 2 own yaw.
        let all = ObservationLayout::new(2, 10, true, true, true);
        assert_eq!(all.history_len(), 88);
        assert_eq!(all.total_len(), 100);
        assert_eq!(all.history_index(1, Signal::Power, 0), 87);
        let anchor: Vec<usize> = (0..2)
            .flat_map(|i| Signal::ALL.map(|s| all.anchor_index(i, s).unwrap()))
            .collect();
        assert_eq!(
            anchor,
            (88..96).collect::<Vec<_>>(),
            "turbine-major, then signal"
        );
        assert_eq!(
            [all.wd_estimate_index(0), all.wd_estimate_index(1)],
            [Some(96), Some(97)]
        );
        assert_eq!(
            [all.own_yaw_index(0), all.own_yaw_index(1)],
            [Some(98), Some(99)]
        );
        // Each block only when on; own yaw always last.
        let plain = ObservationLayout::new(2, 10, false, false, false);
        assert_eq!(plain.total_len(), observation_len(2, 10));
        assert_eq!(plain.anchor_index(0, Signal::Ws), None);
        assert_eq!(plain.wd_estimate_index(0), None);
        assert_eq!(plain.own_yaw_index(0), None);
        let yaw_only = ObservationLayout::new(2, 10, false, false, true);
        assert_eq!(
            yaw_only.own_yaw_index(0),
            Some(88),
            "proprioception as before"
        );
        let anchor_yaw = ObservationLayout::new(2, 10, true, false, true);
        assert_eq!(anchor_yaw.own_yaw_index(1), Some(97));
        assert_eq!(anchor_yaw.total_len(), 98);
    }

    #[test]
    fn scaling_clips_to_the_unit_box() {
        let s = ObservationScale::default();
        assert_eq!(s.scale(Signal::Yaw, 60.0), 1.0);
        assert_eq!(s.scale(Signal::Ws, -3.0), -1.0);
        assert_eq!(s.scale(Signal::Power, 1e6), 0.0);
        assert!((s.unscale(Signal::Wd, s.scale(Signal::Wd, 270.0)) - 270.0).abs() < 1e-4);
    }

    #[test]
    fn windgym_order_is_newest_twice_then_m1_to_m8_then_m0() {
        // Our group for one variable: ages 10 … 0 hold the values 10 … 0 (value = age).
        let mut obs = vec![0.0f32; 88];
        for i in 0..2 {
            for s in Signal::ALL {
                for age in 0..=10 {
                    obs[observation_index(10, i, s, age)] = age as f32;
                }
            }
        }
        let wg = windgym_order(&obs, 2);
        // WindGym's deque m[0..10]: m9 is age 0, m0 is age 9.
        let expected: Vec<f32> = [0, 0, 8, 7, 6, 5, 4, 3, 2, 1, 9]
            .iter()
            .map(|&a| a as f32)
            .collect();
        for g in 0..8 {
            assert_eq!(&wg[11 * g..11 * (g + 1)], &expected[..]);
        }
    }

    #[test]
    fn unknown_signal_names_the_key() {
        let e = Signal::parse("tip_speed", "adversary.signals").unwrap_err();
        assert!(e.to_string().contains("adversary.signals"), "{e}");
        assert_eq!(Signal::parse("wd", "k").unwrap(), Signal::Wd);
    }
}
