//! Every figure with one entry per role draws the eleven roles of a guarded run of the four
//! methods (`paper --robust-observation --guard`) at its default size. Set
//! `WINDARENA_FIGURE_DIR` to keep the pictures there and look at them; otherwise they go to a
//! temporary folder.

use figures::headline::{draw_headline, Cell};
use figures::heatmap::draw_heatmap;
use figures::pareto::{draw_pareto, ParetoPoint};
use figures::Bar;
use std::path::PathBuf;

const ROLES: [&str; 11] = [
    "arms-race",
    "ssp",
    "self-play",
    "nash",
    "procedural P0",
    "PyWake",
    "sensor-blind",
    "arms-race guarded",
    "ssp guarded",
    "self-play guarded",
    "nash guarded",
];

fn out_dir() -> PathBuf {
    let d = std::env::var_os("WINDARENA_FIGURE_DIR").map_or_else(
        || std::env::temp_dir().join(format!("windarena-eleven-{}", std::process::id())),
        PathBuf::from,
    );
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A role's gain, varied so that bars, labels and points differ (PyWake's below zero).
fn gain(i: usize, j: usize) -> f64 {
    if i == 5 {
        -0.02 - 0.01 * j as f64
    } else {
        0.05 + 0.01 * ((i * 7 + j * 3) % 11) as f64
    }
}

#[test]
fn every_per_role_figure_draws_eleven_roles() {
    let dir = out_dir();
    let roles: Vec<String> = ROLES.map(String::from).to_vec();
    let cells: Vec<[Cell; 3]> = (0..11)
        .map(|i| {
            std::array::from_fn(|j| {
                let m = gain(i, j);
                Cell {
                    values: vec![m - 0.01, m, m + 0.01, m + 0.005],
                    bar: Bar {
                        mean: m,
                        lo: m - 0.02,
                        hi: m + 0.02,
                    },
                }
            })
        })
        .collect();
    draw_headline(&roles, 4, &cells, &dir.join("headline.png")).unwrap();
    let cols: Vec<String> = ["clean", "procedural", "A2 of arms-race", "A2 of ssp"]
        .map(String::from)
        .to_vec();
    let mean: Vec<Vec<f64>> = (0..11)
        .map(|i| (0..4).map(|j| gain(i, j)).collect())
        .collect();
    let se = vec![vec![0.01; 4]; 11];
    draw_heatmap(
        &roles,
        &cols,
        &mean,
        &se,
        "Cross-method comparison: power gain, mean ± SE over 5 inflows",
        &dir.join("comparison.png"),
    )
    .unwrap();
    let points: Vec<ParetoPoint> = (0..11)
        .map(|i| {
            let (c, w) = (0.15 + gain(i, 0) / 10.0, gain(i, 1));
            ParetoPoint {
                label: roles[i].clone(),
                clean: [c, c - 0.005, c + 0.005],
                worst: [w, w - 0.01, w + 0.01],
            }
        })
        .collect();
    draw_pareto(
        &points,
        0.086,
        0.17,
        "Clean gain and worst case found, mean and 95 % t-interval over 4 seeds",
        &dir.join("pareto.png"),
    )
    .unwrap();
    for f in ["headline.png", "comparison.png", "pareto.png"] {
        assert!(
            std::fs::metadata(dir.join(f)).unwrap().len() > 10_000,
            "{f}"
        );
    }
    if std::env::var_os("WINDARENA_FIGURE_DIR").is_none() {
        std::fs::remove_dir_all(&dir).ok();
    }
}
