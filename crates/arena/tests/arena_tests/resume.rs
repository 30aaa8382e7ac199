//! A `train` killed with SIGKILL mid-run and started again finishes with the same models as an
//! uninterrupted run (training is deterministic for a seed, so an interrupted model is simply
//! trained again; the Nash zoo's meta-game records too); a corrupt or truncated model is reported, never loaded.

use crate::common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn train_args(method: &str, out: &Path) -> Vec<String> {
    common::train_args(method, 2, 4096, "11", out)
}

fn run(args: &[String]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_windarena"))
        .args(args)
        .output()
        .unwrap()
}

/// Each model's name and a hash of its weights file.
fn weights(dir: &Path) -> Vec<(String, String)> {
    let mut v: Vec<_> = std::fs::read_dir(dir.join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "safetensors"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                rl::files::content_hash([&std::fs::read(&p).unwrap()[..]]),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn sigkill_mid_run_then_restart_gives_the_uninterrupted_models() {
    let root = std::env::temp_dir().join(format!("windarena-resume-{}", std::process::id()));
    for method in ["arms-race", "self-play", "nash"] {
        let (full, killed) = (
            root.join(format!("{method}-full")),
            root.join(format!("{method}-killed")),
        );
        assert!(run(&train_args(method, &full)).status.success());
        // Start, wait until the first generation is on disk, then kill in the middle of the rest.
        let mut child = Command::new(env!("CARGO_BIN_EXE_windarena"))
            .args(train_args(method, &killed))
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        while !killed.join("models/P0.json").is_file() && t0.elapsed() < Duration::from_secs(120) {
            std::thread::sleep(Duration::from_millis(20));
        }
        std::thread::sleep(Duration::from_millis(300));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        assert!(
            !killed.join("models/P1.json").is_file() || !killed.join("models/A1.json").is_file(),
            "{method}: the kill came too late to interrupt anything"
        );
        let out = run(&train_args(method, &killed));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            weights(&full),
            weights(&killed),
            "{method}: resumed models differ"
        );
        if method == "nash" {
            for f in ["meta/P1.json", "meta/cells.csv"] {
                let read = |d: &Path| std::fs::read_to_string(d.join(f)).unwrap();
                assert_eq!(read(&full), read(&killed), "nash: resumed {f} differs");
            }
        }
    }
    // A truncated model is detected and named, by train (resume) and by gauntlet.
    let dir = root.join("arms-race-full");
    let a0 = dir.join("models/A0.safetensors");
    let bytes = std::fs::read(&a0).unwrap();
    std::fs::write(&a0, &bytes[..bytes.len() / 2]).unwrap();
    let out = run(&train_args("arms-race", &dir));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("A0") && err.contains("corrupt"),
        "{err}"
    );
    let out = run(&["gauntlet".into(), dir.to_str().unwrap().into()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("A0"), "{err}");
}
