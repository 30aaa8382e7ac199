//! Seed replicates (issue 6 item 1): replicate k trained alone with its seed (`windarena train
//! --seed`, one method at a time) gives the same models, bit for bit, as inside a K-replicate
//! run (the four methods side by side, SSP's and the Nash zoo's generation 0 copied from Arms
//! Race), and different replicates give different models.

use crate::common::{ok, train_tiny};
use eval::RunConfig;
use std::path::Path;
use train::replicates::{replicate_seed, train_replicates};

fn models(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir.join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "safetensors"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn a_replicate_run_alone_equals_the_same_replicate_inside_the_k_run() {
    let root = std::env::temp_dir().join(format!("windarena-replicates-{}", std::process::id()));
    let base = RunConfig {
        generations: 2,
        steps: 1024,
        seed: 11,
        n_envs: 2,
        n_steps: 512,
        ..RunConfig::default()
    };
    let runs = train_replicates(&base, 2, &root.join("k2")).unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[1][0].0, root.join("k2/replicate-1/arms-race"));
    for method in ["arms-race", "ssp", "self-play", "nash"] {
        let inside = root.join("k2/replicate-1").join(method);
        let alone = root.join("alone").join(method);
        let seed = replicate_seed(11, 1).to_string();
        ok(&train_tiny(method, &seed, &alone));
        let (a, b) = (models(&inside), models(&alone));
        assert!(a.len() >= 4, "{method}: {} models", a.len());
        assert_eq!(
            a, b,
            "{method}: replicate 1 alone differs from inside the K run"
        );
        // Replicate 0 trained with the run seed itself, and differently from replicate 1.
        let r0 = models(&root.join("k2/replicate-0").join(method));
        let names = |m: &[(String, Vec<u8>)]| m.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
        assert_eq!(
            names(&r0),
            names(&a),
            "{method}: the same models in both replicates"
        );
        for ((name, x), (_, y)) in r0.iter().zip(&a) {
            assert_ne!(x, y, "{method} {name}: replicates 0 and 1 are the same");
        }
        let m: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                root.join("k2/replicate-0")
                    .join(method)
                    .join("manifest.json"),
            )
            .unwrap(),
        )
        .unwrap();
        assert_eq!(m["config"]["seed"], 11);
    }
    std::fs::remove_dir_all(&root).ok();
}
