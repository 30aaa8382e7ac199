//! The environment against the Python original (`crates/testdata/data/windgym_*_ws6.5_wd270*`): the
//! same actions at the same fixed inflow give the same powers of both farms, the same reward series
//! and — re-ordered to WindGym's history layout — the same clean observation.

mod common;

use common::{clean_env, config};
use env::{windgym_order, Environment};
use testdata::read_rows;

/// 1 % of the V80's rated power (W).
const POWER_TOL: f64 = 0.01 * 2.0e6;

fn check_case(case: &str) {
    let rows = read_rows(&format!("windgym_{case}_ws6.5_wd270.csv"));
    let obs_rows = read_rows(&format!("windgym_{case}_ws6.5_wd270_obs.csv"));
    assert_eq!(rows.len(), obs_rows.len());
    let mut env = clean_env(config(6.5, 270.0, rows.len() - 1));
    let (mut obs, _) = env.reset(Some(42)).unwrap();
    let (mut worst_p, mut worst_r, mut worst_obs) = (0.0f64, 0.0f64, [0.0f64; 4]);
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
            let dm = (info.truth[i][3] - row[&format!("power_stepmean_{i}")]).abs();
            worst_p = worst_p.max(dp).max(db).max(dm);
            assert!(
                dp <= POWER_TOL && db <= POWER_TOL && dm <= POWER_TOL,
                "{case} step {k} turbine {i}: power off by {dp:.0} W, baseline {db:.0} W, step mean {dm:.0} W"
            );
            assert!((info.last[i].yaw_deg - row[&format!("yaw_{i}")]).abs() < 1e-9);
        }
        if k > 0 {
            let dr = (info.reward - row["reward"]).abs();
            worst_r = worst_r.max(dr);
            assert!(
                dr <= 1e-3,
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
        "{case}: worst power deviation {worst_p:.1} W, reward {worst_r:.2e}, obs (ws, wd, yaw, power) {worst_obs:?}"
    );
    // Both warm-ups hold the steady aligned state, so every entry agrees to float32 rounding.
    for (name, w) in ["ws", "wd", "yaw", "power"].iter().zip(worst_obs) {
        assert!(w < 1e-6, "{case}: {name} observation off by {w}");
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
