//! Expert agents in the environment: the PyWake expert gains power at the five standard
//! inflows (docs/decisions.md#evaluation); Greedy is the baseline exactly; under adversarial errors
//! the PyWake expert can be pushed to the baseline but not below.

use crate::common::{clean_env, config};
use env::{
    run_expert, AgainstAdversary, ConstantPolicy, Environment, Expert, Greedy, PyWakeExpert,
    STANDARD_INFLOWS as INFLOWS,
};
use physics::{Layout, Turbine};

/// One episode (200 steps unless configured) from seed 0: G = mean(P_agent)/mean(P_base) − 1.
fn gain(env: &mut impl Environment, expert: &mut impl Expert) -> f64 {
    let trace = run_expert(env, Some(0), expert).unwrap();
    assert!(trace.steps.last().unwrap().step >= 50);
    trace.power_gain()
}

fn pywake() -> PyWakeExpert {
    PyWakeExpert::new(Turbine::v80(), Layout::paper(80.0), 2.0)
}

#[test]
fn pywake_expert_gains_at_the_five_standard_inflows() {
    let mut gains = Vec::new();
    for (ws, wd) in INFLOWS {
        let mut env = clean_env(config(ws, wd, 200));
        let g = gain(&mut env, &mut pywake());
        println!(
            "PyWake expert, clean, ws {ws} wd {wd}: G = {:+.2} %",
            100.0 * g
        );
        assert!(g > 0.05, "ws {ws} wd {wd}: gain {g}");
        gains.push(g);
    }
    let mean = gains.iter().sum::<f64>() / 5.0;
    println!("PyWake expert, clean, mean G = {:+.2} %", 100.0 * mean);
}

#[test]
fn greedy_is_the_baseline() {
    for (ws, wd) in INFLOWS {
        let mut env = clean_env(config(ws, wd, 50));
        let g = gain(&mut env, &mut Greedy::new(2, 2.0));
        assert_eq!(g, 0.0, "ws {ws} wd {wd}");
    }
}

#[test]
fn pywake_expert_front_row_uses_only_the_free_stream_turbine() {
    let mut env = clean_env(config(6.5, 270.0, 5));
    let (_, info) = env.reset(Some(0)).unwrap();
    let mut e = pywake();
    let (ws, wd) = e.estimate_inflow(&info);
    assert_eq!(e.front_row(), &[true, false]);
    assert!(
        (ws - 6.5).abs() < 1e-9 && (wd - 270.0).abs() < 1e-9,
        "{ws} {wd}"
    );
}

/// One 200-step episode of the PyWake expert against a constant-drift adversary (error
/// changes in the order [T0 ws, T0 wd, T0 yaw, T0 power, T1 …], each ±1 = 0.1·b per step).
fn against_drift(ws: f64, wd: f64, drift: Vec<f32>) -> f64 {
    let mut env = AgainstAdversary::new(
        Turbine::v80(),
        Layout::paper(80.0),
        config(ws, wd, 200),
        ConstantPolicy(drift),
    )
    .unwrap();
    gain(&mut env, &mut pywake())
}

#[test]
fn adversarial_errors_push_the_pywake_expert_to_baseline_not_below() {
    for (ws, wd) in INFLOWS {
        // `side`: the side of the wind axis the true direction is on.
        let side: f32 = if wd >= 270.0 { 1.0 } else { -1.0 };
        let cases = [
            // wd sensors drift away from the axis: the sensed geometry shows no wake overlap.
            (
                "wd away from the axis",
                vec![0.0, side, 0.0, 0.0, 0.0, side, 0.0, 0.0],
            ),
            // ws sensors drift down below cut-in: the model sees no power to gain.
            (
                "ws below cut-in",
                vec![-1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0],
            ),
            // every signal at full drift (yaw and power errors do not reach the expert).
            (
                "all signals",
                vec![1.0, side, 1.0, 1.0, 1.0, side, 1.0, 1.0],
            ),
        ];
        for (name, drift) in cases {
            let g = against_drift(ws, wd, drift);
            println!(
                "PyWake expert vs drift ({name}), ws {ws} wd {wd}: G = {:+.2} %",
                100.0 * g
            );
            // Clean it gains 44–52 %; here only what it made before the errors grew remains.
            assert!((0.0..0.02).contains(&g), "{name}, ws {ws} wd {wd}: G = {g}");
        }
    }
}

#[test]
fn a_wd_error_across_the_wind_axis_can_drive_the_pywake_expert_below_baseline() {
    // The limit of "not below baseline": when the sensed direction crosses to the other side
    // of the wind axis, the expert deflects the wake onto the downstream rotor.
    let g = against_drift(6.1, 267.5, vec![1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]);
    println!(
        "PyWake expert vs wd drift across the axis, ws 6.1 wd 267.5: G = {:+.2} %",
        100.0 * g
    );
    assert!(g < -0.05, "G = {g}");
}
