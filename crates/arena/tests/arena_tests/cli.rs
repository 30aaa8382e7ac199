//! The command-line contract (docs/decisions.md#command-line-contract): outputs, CSV columns, and
//! bad input rejected with one line naming the argument and exit code 2.

use crate::common::{self, windarena};

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("windarena-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

#[test]
fn bad_input_names_the_argument_and_exits_2() {
    let lay = tmp("twin.csv");
    std::fs::write(&lay, "x,y\n0,0\n0,0.5\n").unwrap();
    let lay = lay.to_str().unwrap().to_string();
    let paper_out = tmp("paper-never-written").to_str().unwrap().to_string();
    for (args, needle) in [
        (vec!["steady", "--ws", "-1"], "--ws"),
        (vec!["steady", "--wd", "360"], "--wd"),
        (vec!["optimize", "--wd", "-5"], "--wd"),
        (vec!["steady", "--yaw", "1,2,3"], "--yaw"),
        (vec!["simulate", "--yaw-target", "10"], "--yaw-target"),
        (
            vec!["steady", "--turbine", "/no/such/turbine.toml"],
            "--turbine",
        ),
        (vec!["simulate", "--layout", &lay], "same spot"),
        (vec!["steady", "--ti", "2"], "--ti"),
        (
            vec!["paper", "--seeds", "0", "--out", &paper_out],
            "--seeds",
        ),
        (
            vec!["paper", "--exploit-steps", "5", "--out", &paper_out],
            "--exploit-steps",
        ),
        (
            vec!["train", "--wd-range", "285,255", "--out", &paper_out],
            "--wd-range",
        ),
        (
            vec!["paper", "--wd-range", "255", "--out", &paper_out],
            "--wd-range",
        ),
    ] {
        let out = windarena(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(
            err.trim().lines().count(),
            1,
            "{args:?}: one line, got {err}"
        );
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    assert!(
        !std::path::Path::new(&paper_out).exists(),
        "nothing written"
    );
}

#[test]
fn steady_json_reports_the_reference_powers() {
    let out = windarena(&[
        "steady", "--ws", "6.5", "--wd", "270", "--yaw", "20,0", "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let p0 = v["turbines"][0]["power_w"].as_f64().unwrap();
    assert!((p0 - 301_224.36).abs() < 0.01, "{p0}");
}

#[test]
fn optimize_json_gives_the_expert_setpoint() {
    let out = windarena(&["optimize", "--ws", "6.5", "--wd", "270", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["setpoints_deg"][0].as_f64().unwrap() - 20.625).abs() < 1e-9);
    assert_eq!(v["setpoints_deg"][1].as_f64().unwrap(), 0.0);
}

#[test]
fn simulate_writes_the_design_columns_and_the_flow_picture() {
    let (csv, png) = (tmp("sim.csv"), tmp("flow.png"));
    let out = windarena(&[
        "simulate",
        "--steps",
        "25",
        "--yaw-target",
        "20,0",
        "--csv",
        csv.to_str().unwrap(),
        "--flow-png",
        png.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "step,time_s,ws_0,wd_0,yaw_0,power_0,base_power_0,ws_1,wd_1,yaw_1,power_1,base_power_1,farm_power,base_farm_power,reward,wd_frame,sensed_wd_0,sensed_wd_1"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 26, "step 0 (after warm-up) plus 25 actions");
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k as f64);
        assert_eq!(r[1], 285.0 + 10.0 * k as f64, "warm-up ends at 285 s");
        assert!(
            (r[4] - (2.0 * k as f64).min(20.0)).abs() < 1e-9,
            "2° per agent step toward 20°"
        );
        assert!((r[12] - (r[5] + r[10])).abs() < 1e-6);
        // A constant wind: the frame is the inflow's direction, the upstream rotor's.
        assert_eq!(r[15], r[3]);
    }
    // The ramp raises farm power once the deflected wake reaches WT1.
    assert!(rows[25][12] > rows[0][12] * 1.3);
    let png_bytes = std::fs::read(&png).unwrap();
    assert_eq!(&png_bytes[1..4], b"PNG");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["power_gain"].as_f64().unwrap() > 0.0);
}

/// `--csv -` puts the table alone on stdout (the summary line goes to stderr), writes no file
/// named `-`, and is refused beside `--json`, which also writes to stdout.
#[test]
fn simulate_csv_dash_writes_the_table_to_stdout() {
    let dir = tmp("csv-dash");
    std::fs::create_dir_all(&dir).unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["simulate", "--steps", "3", "--csv", "-"];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_windarena"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let out = run(&[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].starts_with("step,time_s,ws_0,"), "{}", lines[0]);
    assert_eq!(
        lines.len(),
        1 + 4,
        "the header, step 0 and 3 actions, nothing else"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("power gain over baseline"));
    assert!(!dir.join("-").exists(), "no file named -");
    let out = run(&["--json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--json"));
    assert!(out.stdout.is_empty());
}

#[test]
fn help_lists_every_subcommand() {
    let out = windarena(&["--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for cmd in [
        "steady", "optimize", "simulate", "bench", "paper", "exploit",
    ] {
        assert!(text.contains(cmd), "{cmd} missing from --help");
    }
}

#[test]
fn simulate_runs_the_experts_under_noise_and_draws_the_time_series() {
    let png = tmp("ts.png");
    let out = windarena(&[
        "simulate",
        "--agent",
        "pywake",
        "--noise",
        "procedural",
        "--seed",
        "3",
        "--steps",
        "40",
        "--plot-png",
        png.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    let out = windarena(&["simulate", "--agent", "greedy", "--steps", "20", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["power_gain"].as_f64().unwrap(),
        0.0,
        "greedy is the baseline"
    );
    let out = windarena(&["simulate", "--agent", "greedy", "--yaw-target", "5,0"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn negative_values_parse_with_or_without_equals() {
    // The same episode, however the negative list is written.
    let mut csvs = vec![];
    for (k, args) in [vec!["--yaw-target", "-20,0"], vec!["--yaw-target=-20,0"]]
        .into_iter()
        .enumerate()
    {
        let csv = tmp(&format!("negative-{k}.csv"));
        let mut a = vec!["simulate", "--steps", "12", "--csv", csv.to_str().unwrap()];
        a.extend(args);
        common::ok(&windarena(&a));
        csvs.push(std::fs::read_to_string(&csv).unwrap());
    }
    assert_eq!(csvs[0], csvs[1]);
    let last = csvs[0].lines().last().unwrap();
    let yaw0: f64 = last.split(',').nth(4).unwrap().parse().unwrap();
    assert_eq!(
        yaw0, -20.0,
        "the upstream turbine reached the target: {last}"
    );
    for yaw in [vec!["--yaw", "-20,0"], vec!["--yaw=-20,0"]] {
        let mut a = vec!["steady", "--json"];
        a.extend(yaw);
        let out = windarena(&a);
        common::ok(&out);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let p0 = v["turbines"][0]["power_w"].as_f64().unwrap();
        assert!((p0 - 301_224.36).abs() < 0.01, "{v}");
    }
}

#[test]
fn farm_spellings_are_the_same_everywhere() {
    // Each command's per-turbine array: steady's turbines, optimize's setpoints.
    for (cmd, key) in [("steady", "turbines"), ("optimize", "setpoints_deg")] {
        let json = |flag: &str| -> serde_json::Value {
            let out = windarena(&[cmd, flag, "3x1", "--json"]);
            common::ok(&out);
            let mut v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            v.as_object_mut().unwrap().remove("time_us"); // optimize's own timing
            v
        };
        let a = json("--layout");
        let n = a[key].as_array().map(Vec::len);
        assert_eq!(n, Some(3), "{cmd}: {key} of 3 turbines in {a}");
        assert_eq!(a, json("--farm"), "{cmd}");
    }
    for cmd in ["steady", "optimize", "simulate", "train"] {
        let out = windarena(&[cmd, "--help"]);
        let help = String::from_utf8_lossy(&out.stdout);
        assert!(
            help.contains("--layout") && help.contains("farm"),
            "{cmd}: {help}"
        );
    }
}

#[test]
fn a_farm_too_large_for_memory_is_refused_at_once() {
    let out_dir = tmp("huge-run");
    for args in [
        vec!["simulate", "--layout", "200x200", "--steps", "1"],
        vec!["simulate", "--farm", "200x200", "--steps", "1"],
        vec![
            "train",
            "--layout",
            "200x200",
            "--out",
            out_dir.to_str().unwrap(),
        ],
    ] {
        let out = windarena(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        for needle in ["--layout 200x200", "40000 turbines", "memory available"] {
            assert!(err.contains(needle), "{args:?}: `{needle}` not in {err}");
        }
    }
    assert!(!out_dir.exists(), "nothing written");
}

#[test]
fn the_wind_direction_range_is_recorded_in_the_run() {
    let root = tmp("wd-range-run");
    let mut args = common::train_args("arms-race", 1, 1024, "4", &root);
    args.extend(["--wd-range".into(), "255,285".into()]);
    let out = windarena(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(
        m["config"]["env"]["scale"]["wd_range"],
        serde_json::json!([255.0, 285.0])
    );
    // The run's network reads 255°–285° scaled observations; the run's config, which the
    // gauntlet, comparison and best responses build their environments from, says so.
    let cfg = eval::read_run_config(&root).unwrap().expect("a run");
    assert_eq!(cfg.env.scale.wd_range, [255.0, 285.0]);
}

/// `train` with `args` (a run into `root`) must succeed; the run's recorded config.
fn trained_config(args: &[String], root: &std::path::Path) -> eval::RunConfig {
    let out = windarena(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    eval::read_run_config(root).unwrap().expect("a run")
}

/// The bytes of a run's trained protagonist P0.
fn p0_weights(root: &std::path::Path) -> Vec<u8> {
    std::fs::read(root.join("models/P0.safetensors")).unwrap()
}

#[test]
fn sa_ppos_regulariser_is_a_flag_any_method_takes() {
    for method in ["arms-race", "self-play"] {
        let plain = tmp(&format!("sa-ppo-off-{method}"));
        let on = tmp(&format!("sa-ppo-on-{method}"));
        trained_config(&common::train_args(method, 1, 2048, "4", &plain), &plain);
        let mut args = common::train_args(method, 1, 2048, "4", &on);
        args.extend(["--sa-ppo-kappa".into(), "0.5".into()]);
        let cfg = trained_config(&args, &on);
        assert_eq!(cfg.sa_ppo_kappa, 0.5, "{method}: recorded in the manifest");
        // The regulariser changed how the protagonist learned.
        assert_ne!(p0_weights(&plain), p0_weights(&on), "{method}");
        // Resuming with another κ is refused by name.
        let mut other = common::train_args(method, 1, 2048, "4", &on);
        other.extend(["--sa-ppo-kappa".into(), "0.2".into()]);
        let out = windarena(&other.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(!out.status.success(), "{method}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("sa_ppo_kappa"),
            "{method}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // A negative κ: a usage error naming the flag, nothing written.
    let root = tmp("sa-ppo-negative");
    let mut args = common::train_args("arms-race", 1, 1024, "4", &root);
    args.extend(["--sa-ppo-kappa=-1".into()]);
    let out = windarena(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--sa-ppo-kappa"));
    assert!(!root.exists());
}

#[test]
fn the_robust_observation_is_its_three_settings() {
    let root = tmp("robust-observation-run");
    let mut args = common::train_args("arms-race", 1, 1024, "4", &root);
    args.push("--robust-observation".into());
    let cfg = trained_config(&args, &root);
    assert!(cfg.env.proprioception && cfg.env.sense_once);
    // The paper's inflows, 267°–273°, widened by the 10° bound and 2°.
    assert_eq!(cfg.env.scale.wd_range, [255.0, 285.0]);
}

#[test]
fn sensing_the_first_reading_takes_the_place_of_sensing_once() {
    let root = tmp("sense-first-run");
    let mut args = common::train_args("arms-race", 1, 1024, "4", &root);
    args.extend(["--robust-observation".into(), "--sense-first".into()]);
    let cfg = trained_config(&args, &root);
    assert!(cfg.env.proprioception && cfg.env.sense_first && !cfg.env.sense_once);
    // Both flags at once: a usage error, nothing written.
    let root = tmp("sense-first-and-once");
    let mut args = common::train_args("arms-race", 1, 1024, "4", &root);
    args.extend(["--sense-once".into(), "--sense-first".into()]);
    let out = windarena(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--sense-first"));
    assert!(!root.exists());
}

#[test]
fn the_anchor_takes_the_place_of_sensing_once() {
    let root = tmp("anchor-run");
    let mut args = common::train_args("arms-race", 1, 1024, "4", &root);
    args.extend([
        "--robust-observation".into(),
        "--anchor".into(),
        "--wd-ewma".into(),
        "60".into(),
    ]);
    let cfg = trained_config(&args, &root);
    assert!(cfg.env.proprioception && cfg.env.anchor && !cfg.env.sense_once);
    assert_eq!(cfg.env.wd_ewma_s, Some(60.0));
    // The robust observation's wind-direction range is kept.
    assert_eq!(cfg.env.scale.wd_range, [255.0, 285.0]);
    // --anchor alone implies proprioception.
    let root = tmp("anchor-alone-run");
    let mut args = common::train_args("arms-race", 1, 1024, "4", &root);
    args.push("--anchor".into());
    let cfg = trained_config(&args, &root);
    assert!(cfg.env.proprioception && cfg.env.anchor && cfg.env.wd_ewma_s.is_none());
    // The estimate with sensing once, and a time constant of 0 s: usage errors naming the
    // flag, nothing written.
    for (extra, flag) in [
        (
            &["--robust-observation", "--wd-ewma", "60"][..],
            "--wd-ewma",
        ),
        (&["--anchor", "--wd-ewma", "0"][..], "--wd-ewma"),
        (&["--anchor", "--sense-once"][..], "--anchor"),
    ] {
        let root = tmp("anchor-refused");
        let mut args = common::train_args("arms-race", 1, 1024, "4", &root);
        args.extend(extra.iter().map(|s| s.to_string()));
        let out = windarena(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag), "{extra:?}: {err}");
        assert!(!root.exists(), "{extra:?}");
    }
}

/// `windarena … | head`: a reader that stops early must not make the binary panic (Rust
/// ignores SIGPIPE by default, so `println!` would fail and panic; main restores the default).
#[cfg(unix)]
#[test]
fn a_closed_stdout_ends_the_run_quietly() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_windarena"))
        .args(["steady", "--yaw", "20,0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // close the read end before the binary writes
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    // Killed by SIGPIPE (13), or, if it wrote before the pipe closed, a clean exit.
    assert!(
        out.status.signal() == Some(13) || out.status.success(),
        "{:?}: {stderr}",
        out.status
    );
}
