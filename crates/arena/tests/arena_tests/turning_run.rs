//! A run trained in a turning wind (`train --wind turning`) records its random ramps and is
//! evaluated on the held-out turning set by every command: the Nash zoo's meta-game, the
//! gauntlet and a best response each have one gain per case (docs/decisions.md#evaluation-in-a-turning-wind).

use crate::common::{mean_se, ok, train_args, windarena};

#[test]
fn a_turning_run_is_trained_on_random_ramps_and_evaluated_on_the_held_out_set() {
    let dir = std::env::temp_dir().join(format!("windarena-turning-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut args = train_args("nash", 2, 1024, "3", &dir);
    args.extend(["--wind", "turning"].map(String::from));
    ok(&windarena(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
    ));
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(
        manifest["config"]["env"]["inflow"]["wd_series"]["kind"],
        "random"
    );
    let cases: Vec<String> = env::turning_evaluation_set()
        .iter()
        .map(|c| format!("gain_{}", c.name))
        .collect();
    // The meta-game's cached cells: a gain per case.
    let cells = std::fs::read_to_string(dir.join("meta/cells.csv")).unwrap();
    let header: Vec<&str> = cells.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 4 + cases.len(), "{}", header.join(","));
    assert!(cells.lines().skip(1).all(|l| l.split(',').count() == 29));

    ok(&windarena(&["gauntlet", dir.to_str().unwrap()]));
    let csv = std::fs::read_to_string(dir.join("gauntlet.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[4..],
        cases.iter().map(String::as_str).collect::<Vec<_>>()[..]
    );
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let gains: Vec<f64> = f[4..].iter().map(|v| v.parse().unwrap()).collect();
        let (mean, se) = mean_se(&gains);
        let (m, s): (f64, f64) = (f[2].parse().unwrap(), f[3].parse().unwrap());
        assert!((m - mean).abs() < 1e-12 && (s - se).abs() < 1e-12, "{line}");
        if f[0] == "Greedy" {
            assert!(gains.iter().all(|&g| g == 0.0), "{line}");
        }
    }

    let out = windarena(&[
        "exploit",
        dir.to_str().unwrap(),
        "--protagonist",
        "P1",
        "--steps",
        "1024",
        "--replicates",
        "1",
    ]);
    ok(&out);
    assert!(
        String::from_utf8_lossy(&out.stdout).contains("over 25 turning-wind cases"),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let exploit = std::fs::read_to_string(dir.join("exploit.csv")).unwrap();
    let header = exploit.lines().next().unwrap();
    assert!(header.contains("gain_cross@6.5/270"), "{header}");
    let _ = std::fs::remove_dir_all(&dir);
}
