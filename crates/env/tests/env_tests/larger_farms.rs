//! The game beyond the paper's two turbines (issue 6, "larger farms"): observation and action
//! sizes follow the number of turbines, the PyWake expert and both error models work for any
//! N, and the power stays physical, on a 3 × 3 grid at 7 D × 5 D and on an irregular layout.

use env::{
    observation_len, run_expert, Adversarial, Clean, EnvConfig, Environment, FarmEnv, Greedy,
    InflowConfig, Procedural, PyWakeExpert, TwoPlayerFarmEnv, N_SIGNALS,
};
use physics::{Layout, Turbine};

fn grid3x3() -> Layout {
    let d = Turbine::v80().diameter();
    Layout::grid(3, 3, 7.0 * d, 5.0 * d).unwrap()
}

/// Four turbines at no regular spacing (metres).
fn irregular() -> Layout {
    Layout::new(
        vec![0.0, 520.0, 610.0, 1150.0],
        vec![0.0, 30.0, -380.0, -20.0],
    )
    .unwrap()
}

fn config(ws: f64, wd: f64, steps: usize) -> EnvConfig {
    EnvConfig {
        inflow: InflowConfig::fixed(ws, wd),
        episode_steps: steps,
        ..EnvConfig::default()
    }
}

#[test]
fn sizes_follow_the_number_of_turbines() {
    for layout in [grid3x3(), irregular()] {
        let n = layout.len();
        let mut env = FarmEnv::new(
            Turbine::v80(),
            layout.clone(),
            config(6.5, 270.0, 5),
            Clean::new(),
        )
        .unwrap();
        assert_eq!(env.observation_len(), n * N_SIGNALS * 11);
        assert_eq!(env.observation_len(), observation_len(n, 10));
        assert_eq!(env.action_len(), n);
        let (obs, info) = env.reset(Some(0)).unwrap();
        assert_eq!(obs.len(), env.observation_len());
        assert_eq!(info.truth.len(), n);
        let game = TwoPlayerFarmEnv::new(Turbine::v80(), layout, config(6.5, 270.0, 5)).unwrap();
        assert_eq!(game.protagonist_action_len(), n);
        assert_eq!(game.adversary_action_len(), n * N_SIGNALS);
        assert_eq!(game.observation_len(), observation_len(n, 10));
    }
}

#[test]
fn pywake_expert_gains_on_a_3x3_grid_and_greedy_is_the_baseline() {
    let rated = Turbine::v80().rated_power();
    let layout = grid3x3();
    let mut env = FarmEnv::new(
        Turbine::v80(),
        layout.clone(),
        config(6.5, 270.0, 60),
        Clean::new(),
    )
    .unwrap();
    let mut expert = PyWakeExpert::new(Turbine::v80(), layout.clone(), 2.0);
    let trace = run_expert(&mut env, Some(0), &mut expert).unwrap();
    let g = trace.power_gain();
    println!(
        "PyWake expert, 3 × 3 grid, ws 6.5 wd 270: G = {:+.1} %",
        100.0 * g
    );
    assert!(g > 0.05, "gain {g}");
    // The front column is free-stream, the rest waked (the expert reads only the front).
    assert_eq!(
        expert.front_row(),
        &[true, false, false, true, false, false, true, false, false][..]
    );
    let mut env =
        FarmEnv::new(Turbine::v80(), layout, config(6.5, 270.0, 30), Clean::new()).unwrap();
    let trace = run_expert(&mut env, Some(0), &mut Greedy::new(9, 2.0)).unwrap();
    assert_eq!(trace.power_gain(), 0.0);
    env.reset(Some(1)).unwrap();
    for _ in 0..10 {
        let info = env.step(&[0.3; 9]).unwrap().info;
        for s in &info.last {
            assert!((0.0..=rated).contains(&s.power), "power {}", s.power);
        }
    }
}

#[test]
fn procedural_noise_is_per_turbine_and_bounded_on_a_3x3_grid() {
    let cfg = config(6.5, 268.0, 40);
    let model = Procedural::new(&cfg.errors).unwrap();
    let bound = [
        cfg.errors.ws.bias + 5.0 * cfg.errors.ws.sigma,
        // The yaw sensor carries −ε_θ too (paper Table 1 footnote).
        cfg.errors.wd.bias + 5.0 * cfg.errors.wd.sigma,
        cfg.errors.yaw.bias + cfg.errors.wd.bias + 5.0 * cfg.errors.wd.sigma,
        cfg.errors.power.bias + 5.0 * cfg.errors.power.sigma,
    ];
    let mut env = FarmEnv::new(Turbine::v80(), grid3x3(), cfg, model).unwrap();
    env.reset(Some(3)).unwrap();
    let mut distinct = false;
    for k in 0..30 {
        let info = env.step(&[((k as f32) * 0.2).sin(); 9]).unwrap().info;
        assert_eq!(info.errors.len(), 9);
        for e in &info.errors {
            for s in 0..N_SIGNALS {
                assert!(e[s].abs() <= bound[s] + 1e-9, "signal {s}: {}", e[s]);
            }
        }
        distinct |= info.errors[0][0] != info.errors[8][0];
    }
    assert!(distinct, "every turbine draws its own errors");
}

#[test]
fn adversarial_errors_stay_within_bounds_on_a_3x3_grid() {
    let mut game =
        TwoPlayerFarmEnv::new(Turbine::v80(), grid3x3(), config(6.5, 270.0, 40)).unwrap();
    game.reset(Some(0)).unwrap();
    let b = *Adversarial::paper().bound();
    let push: Vec<f32> = (0..36)
        .map(|j| if j % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    for _ in 0..30 {
        let r = game.step(&[0.0; 9], &push).unwrap();
        assert_eq!(r.protagonist_obs.len(), 396);
        assert_eq!(r.rewards[0], -r.rewards[1]);
    }
    let state = game.env().model().state();
    assert_eq!(state.len(), 9);
    for (i, e) in state.iter().enumerate() {
        for s in 0..N_SIGNALS {
            // 30 pushes of 0.1 b saturate every error at its bound.
            let want = if (i * N_SIGNALS + s) % 2 == 0 {
                b[s]
            } else {
                -b[s]
            };
            assert!(
                (e[s] - want).abs() < 1e-9,
                "turbine {i} signal {s}: {}",
                e[s]
            );
        }
    }
}
