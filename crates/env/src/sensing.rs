//! How a reading becomes an observation: the blocks after the history (anchor, wind-direction
//! estimate), the protagonist's observation from its sensed readings, and the preview of that
//! observation for a sensed reading not yet taken ([`ObservationPreview`]), which white-box
//! attacks ([`crate::white_box`]) weigh before they move. One writer serves the environment and
//! the preview, so a preview is the observation the protagonist will see, bit for bit.

use crate::config::EnvConfig;
use crate::observation::{observation_index, History, ObservationLayout, Reading, Signal};
use crate::wd_estimate::WdEwma;

/// The blocks after the history (`EnvConfig::anchor`, `EnvConfig::wd_ewma_s`; layout in
/// [`crate::observation`]) for the `readings` just taken at step `t` (true for the clean
/// observation, sensed for the protagonist's): while t = 0 (the warm-up readings, then step
/// 0's) the anchor is written from them, so it ends as step 0's and stays for the episode; the
/// estimate folds them in at every reading.
pub(crate) fn write_anchor_and_estimate(
    layout: &ObservationLayout,
    scale: &crate::observation::ObservationScale,
    t: usize,
    readings: &[Reading],
    ewma: Option<&mut WdEwma>,
    out: &mut [f32],
) {
    if t == 0 {
        for (i, reading) in readings.iter().enumerate() {
            for s in Signal::ALL {
                if let Some(k) = layout.anchor_index(i, s) {
                    out[k] = scale.scale(s, reading[s as usize]);
                }
            }
        }
    }
    if let Some(f) = ewma {
        f.update_readings(readings);
        for (i, reading) in readings.iter().enumerate() {
            let k = layout.wd_estimate_index(i).expect("wd_ewma_s");
            let wd = f.estimate(i, reading[Signal::Wd as usize]);
            out[k] = scale.scale(Signal::Wd, wd);
        }
    }
}

/// Rebuild the protagonist's observation `obs` at step `t` for the reading `sensed` just pushed
/// into its history `hist`, folding it into the sensed wind-direction estimate `ewma`; with
/// `sense_first` every age slot holds the episode's first reading, with `sense_once` the
/// observation stays step 0's (`EnvConfig::sense_first`, `EnvConfig::sense_once`).
pub(crate) fn write_sensed_observation(
    config: &EnvConfig,
    layout: &ObservationLayout,
    t: usize,
    hist: &History,
    sensed: &[Reading],
    ewma: Option<&mut WdEwma>,
    obs: &mut [f32],
) {
    if config.sense_first {
        if hist.readings() == 1 {
            let h = config.history;
            for (i, reading) in sensed.iter().enumerate() {
                for s in Signal::ALL {
                    let v = config.scale.scale(s, reading[s as usize]);
                    for age in 0..=h {
                        obs[observation_index(h, i, s, age)] = v;
                    }
                }
            }
        }
        return;
    }
    if config.sense_once && t > 0 {
        return;
    }
    let base = layout.history_len();
    hist.write_observation(&config.scale, &mut obs[..base]);
    write_anchor_and_estimate(layout, &config.scale, t, sensed, ewma, obs);
}

/// The protagonist's observation as it would read for any sensed reading of the step about to
/// be sensed, without sensing it: shown to the error model with the clean observation
/// ([`crate::ErrorModel::observe_previewed`]), so that a white-box attack can weigh a move by
/// what the protagonist would see.
pub struct ObservationPreview<'a> {
    pub(crate) config: &'a EnvConfig,
    pub(crate) layout: &'a ObservationLayout,
    pub(crate) t: usize,
    /// The sensed history before this reading.
    pub(crate) hist: &'a History,
    /// The sensed wind-direction estimate before this reading.
    pub(crate) ewma: Option<&'a WdEwma>,
    /// The protagonist's observation before this reading (its proprioception already this
    /// step's: no sensor is involved).
    pub(crate) obs: &'a [f32],
    /// The true readings of this step.
    pub(crate) truth: &'a [Reading],
    /// Whether the protagonist acts on this observation (not on a persistent attacker's
    /// warm-up readings before step 0's).
    pub(crate) read: bool,
}

impl ObservationPreview<'_> {
    /// The true readings about to be sensed, one per turbine.
    pub fn truth(&self) -> &[Reading] {
        self.truth
    }

    /// Whether the protagonist will act on this observation: false for the warm-up readings
    /// a persistent attacker moves on before step 0's, which the protagonist never sees
    /// (true for step 0's and every later one).
    pub fn is_read(&self) -> bool {
        self.read
    }

    /// The observation's length.
    pub fn len(&self) -> usize {
        self.obs.len()
    }

    /// Whether the observation is empty (never: a farm has turbines).
    pub fn is_empty(&self) -> bool {
        self.obs.is_empty()
    }

    /// Write into `out` the observation the protagonist would see if this step's readings
    /// were sensed as `sensed` (one per turbine).
    ///
    /// # Panics
    /// If `out` is not [`ObservationPreview::len`] long or `sensed` not one reading per
    /// turbine.
    pub fn observation(&self, sensed: &[Reading], out: &mut [f32]) {
        out.copy_from_slice(self.obs);
        let mut hist = self.hist.clone();
        hist.push(sensed);
        let mut ewma = self.ewma.cloned();
        write_sensed_observation(
            self.config,
            self.layout,
            self.t,
            &hist,
            sensed,
            ewma.as_mut(),
            out,
        );
    }
}

/// How far the threat model's sensor bounds (`config.errors`, the adversary's live signals)
/// can move each component of the protagonist's observation for `n_turbines`, in observation
/// units: 2b/(hi − lo) of the signal the component reads (the scale's slope; its clip to
/// [−1, 1] can only shorten a move), with the yaw sensor's b_γ + b_θ (it is confounded with
/// the wind-direction error), and 0 for own yaw, which no sensor feeds. The box SA-PPO's
/// regulariser asks the policy to be smooth in (`rl::sa_ppo`).
pub fn observation_radii(
    config: &EnvConfig,
    n_turbines: usize,
) -> Result<Vec<f32>, crate::ConfigError> {
    let bound = *crate::Adversarial::new(&config.errors)?.bound();
    let radius = |s: Signal| {
        let [lo, hi] = config.scale.range(s);
        let b = match s {
            Signal::Yaw => bound[Signal::Yaw as usize] + bound[Signal::Wd as usize],
            _ => bound[s as usize],
        };
        (2.0 * b / (hi - lo)) as f32
    };
    let layout = config.observation_layout(n_turbines);
    let mut r = vec![0.0f32; layout.total_len()];
    for i in 0..n_turbines {
        for s in Signal::ALL {
            for age in 0..=config.history {
                r[layout.history_index(i, s, age)] = radius(s);
            }
            if let Some(k) = layout.anchor_index(i, s) {
                r[k] = radius(s);
            }
        }
        if let Some(k) = layout.wd_estimate_index(i) {
            r[k] = radius(Signal::Wd);
        }
    }
    Ok(r)
}
