//! The environment against the Python original (`crates/testdata/data/windgym_*_ws6.5_wd270*`): the
//! same actions at the same fixed inflow give the same powers of both farms, the same reward series
//! and — re-ordered to WindGym's history layout — the same clean observation.
//!
//! Measured on 2026-12-24 (release; `-- --nocapture` prints the worst differences): the last
//! DWM step's power of either farm 1.3e-8 W; the agent-step mean power 1.8e-2 W, 7.7e-8
//! relative (WindGym records it in float32: one rounding); the reward 3.2e-7; the scaled
//! observation 1.8e-7 (float32, a few units in the last place); yaw 0. The tolerances below
//! keep the margins their doc comments state; the original acceptance bound, 1 % of rated
//! power (20 kW), is implied.

use crate::common::{clean_env, config};
use env::{windgym_order, Environment};
use testdata::read_rows;

/// The last DWM step's power of either farm (W): measured 1.3e-8 W, margin 80 000× (5e-10 of
/// rated power, room for a rounding-level change of the DWM arithmetic, as in
/// `crates/physics/tests/physics_tests/dwm_reference.rs`).
const POWER_TOL: f64 = 1e-3;
/// The agent-step mean power, relative to WindGym's float32 value: measured 7.7e-8, margin 26×.
const STEP_MEAN_REL: f64 = 2e-6;
/// The reward: measured 3.2e-7, margin 31×.
const REWARD_TOL: f64 = 1e-5;
/// Each scaled observation entry: measured 1.8e-7, margin 5.6× (float32 rounding, not a
/// physical difference: a tighter bound would be one ulp).
const OBS_TOL: f64 = 1e-6;
/// Yaw (deg): measured 0 (whole degrees), the same bound as the DWM reference test.
const YAW_TOL: f64 = 1e-11;

fn check_case(case: &str) {
    let rows = read_rows(&format!("windgym_{case}_ws6.5_wd270.csv"));
    let obs_rows = read_rows(&format!("windgym_{case}_ws6.5_wd270_obs.csv"));
    assert_eq!(rows.len(), obs_rows.len());
    let mut env = clean_env(config(6.5, 270.0, rows.len() - 1));
    let (mut obs, _) = env.reset(Some(42)).unwrap();
    let (mut worst_p, mut worst_m, mut worst_r) = (0.0f64, 0.0f64, 0.0f64);
    let mut worst_obs = [0.0f64; 4];
    for (k, (row, obs_row)) in rows.iter().zip(&obs_rows).enumerate() {
        let info = if k == 0 {
            env.reset(Some(42)).unwrap().1
        } else {
            let a = [row["action_0"] as f32, row["action_1"] as f32];
            let r = env.step(&a).unwrap();
            obs = r.obs.clone();
            if k < rows.len() - 1 {
                assert!(!r.truncated);
            }
            r.info
        };
        assert_eq!(obs, info.clean_obs, "clean env: sensed = true");
        for i in 0..2 {
            let dp = (info.last[i].power - row[&format!("power_{i}")]).abs();
            let db = (info.base_power_last[i] - row[&format!("base_power_{i}")]).abs();
            let mean_ref = row[&format!("power_stepmean_{i}")];
            let dm = (info.truth[i][3] - mean_ref).abs();
            worst_p = worst_p.max(dp).max(db);
            worst_m = worst_m.max(dm / mean_ref.max(f64::MIN_POSITIVE));
            assert!(
                dp <= POWER_TOL && db <= POWER_TOL && dm <= STEP_MEAN_REL * mean_ref,
                "{case} step {k} turbine {i}: power off by {dp:.1e} W, baseline {db:.1e} W, step mean {dm:.1e} W"
            );
            let yaw = info.last[i].yaw_deg;
            assert!(
                (yaw - row[&format!("yaw_{i}")]).abs() <= YAW_TOL,
                "{case} step {k} turbine {i}: yaw {yaw}"
            );
        }
        if k > 0 {
            let dr = (info.reward - row["reward"]).abs();
            worst_r = worst_r.max(dr);
            assert!(
                dr <= REWARD_TOL,
                "{case} step {k}: reward {} vs {}",
                info.reward,
                row["reward"]
            );
        }
        // The clean observation in WindGym's order, per signal group.
        let ours = windgym_order(&obs, 2);
        for (j, v) in ours.iter().enumerate() {
            let theirs = obs_row[&format!("obs_{j}")];
            let d = (f64::from(*v) - theirs).abs();
            let signal = (j % 44) / 11;
            worst_obs[signal] = worst_obs[signal].max(d);
        }
    }
    println!(
        "{case}: worst power deviation {worst_p:.1e} W, step mean {worst_m:.1e} relative, reward {worst_r:.1e}, obs (ws, wd, yaw, power) {worst_obs:?}"
    );
    // Both warm-ups hold the steady aligned state, so every entry agrees to float32 rounding.
    for (name, w) in ["ws", "wd", "yaw", "power"].iter().zip(worst_obs) {
        assert!(w <= OBS_TOL, "{case}: {name} observation off by {w}");
    }
}

#[test]
fn zero_action_episode_matches_windgym() {
    check_case("zero_action");
}

#[test]
fn yaw_ramp_episode_matches_windgym() {
    check_case("yaw20");
}

#[test]
fn observation_space_matches_the_original() {
    let env = clean_env(config(6.5, 270.0, 200));
    assert_eq!(env.observation_len(), 88);
    assert_eq!(env.action_len(), 2);
    assert_eq!(env.max_yaw_change_deg(), 2.0);
}
