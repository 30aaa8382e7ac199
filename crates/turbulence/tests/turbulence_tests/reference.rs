//! The turbulence crate against hipersim 0.1.22 (`crates/turbulence/tests/data/`, made by
//! `tools/reference/mann_reference.py`; docs/turbulence.md#agreement-with-hipersim).
//!
//! Deterministic checks (hipersim's square-root tensor with its low-wavenumber correction,
//! the expected box spectra built from it, a hipersim HAWC2 box read and sampled, its
//! one-point spectra, the analytic spectra and theoretical TIs) have float tolerances.
//! Bit-exact boxes are impossible (hipersim draws from numpy's PCG64), so the generated boxes
//! are compared statistically: seed averages against the exact expectation and against
//! hipersim's seed averages, with z-scores from the exact (or measured) seed scatter.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::OnceLock;
use turbulence::{
    expected_box_spectra, generate_mann, one_point_spectra, Boundary, MannGrid, MannParams,
    MannSpectrum, OnePointSpectra, TurbulenceBox,
};

/// Path of a reference file in `tests/data/`, which must be in the repository.
fn data_path(name: &str) -> PathBuf {
    let path = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data")).join(name);
    assert!(
        path.is_file(),
        "reference file {} is missing from the repository",
        path.display()
    );
    path
}

/// A reference CSV with string cells (some columns are names).
struct Table {
    cols: HashMap<String, usize>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn read(name: &str) -> Table {
        let mut rdr = csv::Reader::from_path(data_path(name)).expect("readable CSV");
        let cols = rdr
            .headers()
            .unwrap()
            .iter()
            .enumerate()
            .map(|(i, h)| (h.to_string(), i))
            .collect();
        let rows = rdr
            .records()
            .map(|r| r.unwrap().iter().map(str::to_string).collect())
            .collect();
        Table { cols, rows }
    }
    fn s<'a>(&self, row: &'a [String], col: &str) -> &'a str {
        &row[self.cols[col]]
    }
    fn f(&self, row: &[String], col: &str) -> f64 {
        self.s(row, col)
            .parse()
            .unwrap_or_else(|_| panic!("{col} is a number"))
    }
    fn column(&self, col: &str) -> Vec<f64> {
        self.rows.iter().map(|r| self.f(r, col)).collect()
    }
}

fn meta() -> serde_json::Value {
    let text = std::fs::read_to_string(data_path("meta.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The MannParams of a configuration in meta.json (seed set by the caller).
fn config(name: &str) -> MannParams {
    let m = meta();
    let c = &m["configs"][name];
    let arr =
        |v: &serde_json::Value| -> [f64; 3] { [0, 1, 2].map(|i| v[i].as_f64().expect("number")) };
    MannParams {
        alpha_epsilon: m["mann"]["alphaepsilon"].as_f64().unwrap(),
        length_scale: m["mann"]["L"].as_f64().unwrap(),
        gamma: m["mann"]["Gamma"].as_f64().unwrap(),
        n: arr(&c["Nxyz"]).map(|v| v as usize),
        spacing: arr(&c["dxyz"]),
        double: [0, 1, 2].map(|i| c["double_xyz"][i].as_bool().unwrap()),
        seed: 1,
    }
}

/// Seeds of windarena's own boxes for the statistical comparisons (hipersim used 20):
/// 24 periodic boxes (0.07 s each), 16 doubled ones (0.25 s each).
const SEEDS: u64 = 24;
const SEEDS_DOUBLED: u64 = 16;

struct Boxes {
    spectra: Vec<OnePointSpectra>,
    /// σ_u, σ_v, σ_w, ρ_uw per box
    stats: Vec<[f64; 4]>,
}

fn stats(b: &TurbulenceBox) -> [f64; 4] {
    let (mean, std) = b.mean_and_std();
    let (u, w) = (b.component(0), b.component(2));
    let cov = u
        .iter()
        .zip(w)
        .map(|(&a, &c)| (a as f64 - mean[0]) * (c as f64 - mean[2]))
        .sum::<f64>()
        / u.len() as f64;
    [std[0], std[1], std[2], cov / (std[0] * std[2])]
}

fn boxes(name: &'static str) -> &'static Boxes {
    static PERIODIC: OnceLock<Boxes> = OnceLock::new();
    static DOUBLED: OnceLock<Boxes> = OnceLock::new();
    let cell = if name == "periodic" {
        &PERIODIC
    } else {
        &DOUBLED
    };
    cell.get_or_init(|| {
        let mut spectra = Vec::new();
        let mut st = Vec::new();
        let seeds = if name == "periodic" {
            SEEDS
        } else {
            SEEDS_DOUBLED
        };
        for seed in 1..=seeds {
            let b = generate_mann(&MannParams {
                seed,
                ..config(name)
            })
            .unwrap();
            spectra.push(one_point_spectra(&b));
            st.push(stats(&b));
        }
        Boxes { spectra, stats: st }
    })
}

/// hipersim's log bins (0.2 decades on ln k, at least 2 values): member indices per bin.
fn log_bins(k: &[f64]) -> Vec<Vec<usize>> {
    let width = std::f64::consts::LN_10 * 0.2;
    let x: Vec<f64> = k.iter().map(|k| k.ln() / width).collect();
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min).floor();
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max).ceil();
    let nb = (hi - lo) as usize;
    let mut bins = vec![Vec::new(); nb];
    for (i, &xi) in x.iter().enumerate() {
        bins[((xi - lo).floor() as usize).min(nb - 1)].push(i);
    }
    bins.retain(|b| b.len() >= 2);
    bins
}

fn bin_mean(v: &[f64], bin: &[usize]) -> f64 {
    bin.iter().map(|&i| v[i]).sum::<f64>() / bin.len() as f64
}

/// Variance of a bin's mean when each member has variance `var[i]` (independent members).
fn bin_var(var: &[f64], bin: &[usize]) -> f64 {
    bin.iter().map(|&i| var[i]).sum::<f64>() / (bin.len() * bin.len()) as f64
}

/// Mean over boxes of the one-point spectra at the first `len` wavenumbers.
fn seed_mean(s: &[OnePointSpectra], comp: usize, len: usize) -> Vec<f64> {
    (0..len)
        .map(|i| s.iter().map(|x| x.components()[comp][i]).sum::<f64>() / s.len() as f64)
        .collect()
}

/// Sample variance over boxes of the one-point spectra.
fn seed_var(s: &[OnePointSpectra], comp: usize, len: usize) -> Vec<f64> {
    let m = seed_mean(s, comp, len);
    (0..len)
        .map(|i| {
            s.iter()
                .map(|x| (x.components()[comp][i] - m[i]).powi(2))
                .sum::<f64>()
                / (s.len() - 1) as f64
        })
        .collect()
}

const COMP: [&str; 4] = ["uu", "vv", "ww", "uw"];

#[test]
fn sqrt_tensor_matches_hipersim_with_low_wavenumber_correction() {
    let t = Table::read("sqrt_tensor.csv");
    let grids: HashMap<&str, MannGrid> = ["periodic", "doubled"]
        .into_iter()
        .map(|c| (c, MannGrid::new(&config(c)).unwrap()))
        .collect();
    let mut worst = 0.0f64;
    let mut corrected = 0;
    for row in &t.rows {
        let g = &grids[t.s(row, "config")];
        let idx = ["ik1", "ik2", "ik3"].map(|c| t.f(row, c) as usize);
        let b = g.sqrt_tensor(idx);
        let want: Vec<f64> = (1..=3)
            .flat_map(|a| (1..=3).map(move |c| (a, c)))
            .map(|(a, c)| t.f(row, &format!("b{a}{c}")))
            .collect();
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if (want[1] - want[3]).abs() < 1e-6 * scale && want[2].abs() > 0.0 {
            corrected += 1; // a symmetric B: hipersim's eq. 47 value
        }
        for (i, w) in want.iter().enumerate() {
            let err = (b[i / 3][i % 3] - w).abs() / scale;
            worst = worst.max(err);
            assert!(
                err < 2e-6,
                "{idx:?} B{}{}: {} vs {w}",
                i / 3 + 1,
                i % 3 + 1,
                b[i / 3][i % 3]
            );
        }
    }
    assert!(
        corrected >= 60,
        "the rows cover the corrected wavenumbers ({corrected})"
    );
    eprintln!(
        "sqrt tensor: {} rows, {corrected} corrected, worst error {worst:.2e} of max|B|",
        t.rows.len()
    );
}

#[test]
fn expected_spectra_match_those_of_hipersims_tensor() {
    for name in ["periodic", "doubled"] {
        let t = Table::read(&format!("spectra_{name}.csv"));
        let e = expected_box_spectra(&config(name)).unwrap();
        assert_eq!(e.mean.k1.len(), t.rows.len());
        assert_eq!(e.variance.is_some(), name == "periodic");
        let (uu, ww) = (t.column("expected_uu"), t.column("expected_ww"));
        let mut worst = 0.0f64;
        for (c, comp) in COMP.iter().enumerate() {
            let want = t.column(&format!("expected_{comp}"));
            for (i, w) in want.iter().enumerate() {
                let got = e.mean.components()[c][i];
                // hipersim's B is float32; the u–w sum cancels, so it is held to √(uu·ww)
                let scale = if c == 3 {
                    (uu[i] * ww[i]).sqrt()
                } else {
                    w.abs()
                };
                worst = worst.max((got - w).abs() / scale);
                assert!(
                    (got - w).abs() < 5e-7 * scale,
                    "{name} {comp} k{i}: {got} vs {w}"
                );
            }
        }
        eprintln!("{name}: expected spectra vs hipersim's tensor, worst relative {worst:.1e}");
        let k = t.column("k1");
        for (a, b) in k.iter().zip(&e.mean.k1) {
            assert!((a - b).abs() < 1e-8 * a, "9 printed digits");
        }
    }
}

/// z-scores per log bin and component of (a) windarena's seed mean against the exact
/// expectation, (b) hipersim's seed mean against the same, (c) the two seed means against
/// each other. Returns max |z| and mean z² for each, and prints the table.
fn spectra_z_scores(name: &'static str) -> [[f64; 2]; 3] {
    let t = Table::read(&format!("spectra_{name}.csv"));
    let e = expected_box_spectra(&config(name)).unwrap();
    let ours = boxes(name);
    let len = t.rows.len();
    let n_hip = meta()["seeds"].as_array().unwrap().len() as f64;
    let n_ours = ours.spectra.len() as f64;
    let bins = log_bins(&e.mean.k1);
    let mut z = [[0.0f64; 2]; 3];
    let mut count = 0.0;
    eprintln!(
        "{name}: bin k1, then per component: ours/expected − 1, hipersim/expected − 1 (z scores)"
    );
    for bin in &bins {
        let mut line = format!("{:8.4}", bin_mean(&e.mean.k1, bin));
        for (c, comp) in COMP.iter().enumerate() {
            let exp = bin_mean(e.mean.components()[c], bin);
            let mine = bin_mean(&seed_mean(&ours.spectra, c, len), bin);
            let hip = bin_mean(&t.column(&format!("box_mean_{comp}")), bin);
            // variance of one box's bin mean: exact for a periodic box, else measured
            let (var_ours, var_hip) = match &e.variance {
                Some(v) => {
                    let one = bin_var(v.components()[c], bin);
                    (one / n_ours, one / n_hip)
                }
                None => {
                    let sem: Vec<f64> = t
                        .column(&format!("box_sem_{comp}"))
                        .iter()
                        .map(|s| s * s)
                        .collect();
                    (
                        bin_var(&seed_var(&ours.spectra, c, len), bin) / n_ours,
                        bin_var(&sem, bin),
                    )
                }
            };
            let za = (mine - exp) / var_ours.sqrt();
            let zb = (hip - exp) / var_hip.sqrt();
            let zc = (mine - hip) / (var_ours + var_hip).sqrt();
            for (slot, v) in z.iter_mut().zip([za, zb, zc]) {
                slot[0] = slot[0].max(v.abs());
                slot[1] += v * v;
            }
            count += 1.0;
            line += &format!(
                "  {comp} {:+.3} {:+.3} ({za:+.1} {zb:+.1})",
                mine / exp - 1.0,
                hip / exp - 1.0
            );
        }
        eprintln!("{line}");
    }
    for s in z.iter_mut() {
        s[1] /= count;
    }
    eprintln!("{name}: max|z|, mean z² (ours–expected, hipersim–expected, ours–hipersim): {z:?}");
    z
}

/// The z-scores of `name`'s boxes, each comparison's largest below `max_bound` and mean square
/// below `mean_sq_bound`.
fn assert_spectra_z_within(name: &'static str, max_bound: f64, mean_sq_bound: f64) {
    let z = spectra_z_scores(name);
    for (what, [max, mean_sq]) in [
        "ours vs expected",
        "hipersim vs expected",
        "ours vs hipersim",
    ]
    .iter()
    .zip(z)
    {
        assert!(max < max_bound, "{name}, {what}: max |z| = {max}");
        assert!(
            mean_sq < mean_sq_bound,
            "{name}, {what}: mean z² = {mean_sq}"
        );
    }
}

#[test]
fn periodic_box_spectra_match_expectation_and_hipersim() {
    // 40 z-scores (10 bins × 4 spectra) of unit variance: max below 4, mean square near 1
    assert_spectra_z_within("periodic", 4.0, 1.8);
}

#[test]
fn doubled_box_spectra_match_expectation_and_hipersim() {
    // measured seed scatter (16 and 20 seeds) is itself uncertain by ~17 %: looser bounds
    assert_spectra_z_within("doubled", 4.5, 2.0);
}

#[test]
fn box_spectra_approach_the_analytic_mann_spectra_in_the_inertial_range() {
    // The box resolves (k2, k3) only up to π/dy = 0.785 rad/m, and its lowest k2, k3 are
    // 2π/128 m, so its one-point spectra fall below the infinite-plane Ψ(k1) from k1 ≈ 0.1
    // rad/m up (−8 % in uu at 0.13, −30 % at 0.32; the next test shows this is the grid).
    // Below that, k1 ∈ [0.02, 0.1] rad/m, the seed mean is within 5 % (8 % for uw) of Ψ plus
    // 4 seed standard deviations.
    let p = config("periodic");
    let spec = p.spectrum();
    let ours = boxes("periodic");
    let e = expected_box_spectra(&p).unwrap();
    let len = e.mean.k1.len();
    let bins = log_bins(&e.mean.k1);
    let var = e.variance.as_ref().unwrap();
    eprintln!("bin k1: per component, expected/Ψ − 1, seed mean/Ψ − 1 (seed sd/Ψ)");
    let mut failures = Vec::new();
    let mut checked = 0;
    for bin in &bins {
        let k = bin_mean(&e.mean.k1, bin);
        let psi: Vec<[f64; 4]> = bin.iter().map(|&i| spec.one_point(e.mean.k1[i])).collect();
        let mut line = format!("{k:8.4}");
        for (c, comp) in COMP.iter().enumerate() {
            let a = psi.iter().map(|p| p[c]).sum::<f64>() / psi.len() as f64;
            let exp = bin_mean(e.mean.components()[c], bin);
            let mine = bin_mean(&seed_mean(&ours.spectra, c, len), bin);
            let sd = (bin_var(var.components()[c], bin) / SEEDS as f64).sqrt();
            line += &format!(
                "  {comp} {:+.3} {:+.3} ({:.3})",
                exp / a - 1.0,
                mine / a - 1.0,
                sd / a.abs()
            );
            if (0.02..=0.1).contains(&k) {
                let tol = if c == 3 { 0.08 } else { 0.05 } * a.abs() + 4.0 * sd;
                checked += 1;
                if (mine - a).abs() >= tol {
                    failures.push(format!("{comp} at k1 {k}: {mine} vs Ψ {a}"));
                }
            }
        }
        eprintln!("{line}");
    }
    assert_eq!(checked, 16);
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn expected_box_spectra_converge_to_the_analytic_spectra_as_the_grid_refines() {
    // The same 1024 m × 128 m × 128 m box with dy = dz = 4, 2 and 1 m: the deficit against Ψ
    // at k1 ≈ 0.13–0.32 rad/m is the unresolved (k2, k3) > π/dy part and shrinks with dy.
    let base = config("periodic");
    let spec = base.spectrum();
    let m_of = |k: f64| (k / (2.0 * std::f64::consts::PI / 1024.0)).round() as usize;
    let picks = [m_of(0.13), m_of(0.2), m_of(0.32)];
    let mut deficits = Vec::new();
    for (ny, dy) in [(32, 4.0), (64, 2.0), (128, 1.0)] {
        let p = MannParams {
            n: [512, ny, ny],
            spacing: [2.0, dy, dy],
            ..base.clone()
        };
        let e = expected_box_spectra(&p).unwrap();
        let d: Vec<f64> = picks
            .iter()
            .map(|&m| e.mean.uu[m - 1] / spec.one_point(e.mean.k1[m - 1])[0] - 1.0)
            .collect();
        eprintln!("dy {dy}: uu expected/Ψ − 1 at k1 0.13, 0.2, 0.32 = {d:+.4?}");
        deficits.push(d);
    }
    for ((d4, d2), d1) in deficits[0].iter().zip(&deficits[1]).zip(&deficits[2]) {
        assert!(d4 < d2 && d2 < d1, "the deficit shrinks as dy refines");
    }
    assert!(
        deficits[2].iter().all(|d| d.abs() < 0.04),
        "dy = 1 m is within 4 %"
    );
}

#[test]
fn sigma_ratios_match_hipersim() {
    let t = Table::read("box_stats.csv");
    for name in ["periodic", "doubled"] {
        let rows: Vec<&Vec<String>> = t.rows.iter().filter(|r| t.s(r, "config") == name).collect();
        let hip: Vec<[f64; 4]> = rows
            .iter()
            .map(|r| {
                let su = t.f(r, "std_u");
                [
                    su,
                    t.f(r, "std_v") / su,
                    t.f(r, "std_w") / su,
                    t.f(r, "rho_uw"),
                ]
            })
            .collect();
        let ours: Vec<[f64; 4]> = boxes(name)
            .stats
            .iter()
            .map(|s| [s[0], s[1] / s[0], s[2] / s[0], s[3]])
            .collect();
        let ms = |v: &[[f64; 4]], c: usize| {
            let m = v.iter().map(|x| x[c]).sum::<f64>() / v.len() as f64;
            let var = v.iter().map(|x| (x[c] - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64;
            (m, var / v.len() as f64)
        };
        for (c, what) in ["sigma_u", "sigma_v/sigma_u", "sigma_w/sigma_u", "rho_uw"]
            .iter()
            .enumerate()
        {
            let (a, va) = ms(&ours, c);
            let (b, vb) = ms(&hip, c);
            let z = (a - b) / (va + vb).sqrt();
            eprintln!(
                "{name} {what}: ours {a:.4} ± {:.4}, hipersim {b:.4} ± {:.4} (z {z:+.2})",
                va.sqrt(),
                vb.sqrt()
            );
            assert!(z.abs() < 4.0, "{name} {what}: z = {z}");
        }
    }
}

#[test]
fn analytic_spectra_match_hipersims_table() {
    let t = Table::read("psi.csv");
    let mut worst = [0.0f64; 4];
    for row in &t.rows {
        let s = MannSpectrum {
            alpha_epsilon: 1.0,
            length_scale: t.f(row, "L"),
            gamma: t.f(row, "Gamma"),
        };
        let k1 = t.f(row, "k1");
        let psi = s.one_point(k1);
        for (c, comp) in COMP.iter().enumerate() {
            let want = t.f(row, &format!("lookup_{comp}"));
            if want == 0.0 {
                assert!(psi[c].abs() < 1e-9 * psi[0], "isotropic uw vanishes");
                continue;
            }
            let rel = psi[c] / want - 1.0;
            worst[c] = worst[c].max(rel.abs());
            // hipersim's table is itself interpolated (cubic in Γ, then in log k)
            assert!(
                rel.abs() < 1e-3,
                "L {} Γ {} k1 {k1} {comp}: {} vs {want}",
                t.f(row, "L"),
                s.gamma,
                psi[c]
            );
        }
    }
    eprintln!("Ψ against hipersim's table: worst relative error uu, vv, ww, uw = {worst:?}");
}

#[test]
fn theoretical_ti_matches_hipersim() {
    let t = Table::read("spectrum_ti.csv");
    for row in &t.rows {
        let s = MannSpectrum {
            alpha_epsilon: t.f(row, "alphaepsilon"),
            length_scale: t.f(row, "L"),
            gamma: t.f(row, "Gamma"),
        };
        let (nx, dx, u) = (t.f(row, "Nx"), t.f(row, "dx"), t.f(row, "U"));
        let ti = s.theoretical_ti(u, nx * dx, dx).unwrap();
        let want = t.f(row, "ti");
        let rel = ti / want - 1.0;
        let ae = s.alpha_epsilon_for_ti(0.07, u, nx * dx, dx).unwrap();
        let ae_want = t.f(row, "alphaepsilon_for_ti_0.07");
        eprintln!(
            "{}: TI {ti:.6} vs {want:.6} ({rel:+.2e}), αε(0.07) {ae:.6e} vs {ae_want:.6e}",
            t.s(row, "name")
        );
        assert!(rel.abs() < 2e-5, "{}: {ti} vs {want}", t.s(row, "name"));
        assert!((ae / ae_want - 1.0).abs() < 4e-5);
    }
}

fn small_box(bounds: [Boundary; 3]) -> TurbulenceBox {
    let m = meta();
    let sb = &m["small_box"];
    let n = [0, 1, 2].map(|i| sb["Nxyz"][i].as_u64().unwrap() as usize);
    let d = [0, 1, 2].map(|i| sb["dxyz"][i].as_f64().unwrap());
    let paths: Vec<PathBuf> = ["u", "v", "w"]
        .iter()
        .map(|c| data_path(&format!("small_box_{c}.turb")))
        .collect();
    TurbulenceBox::read_hawc2([&paths[0], &paths[1], &paths[2]], n, d, bounds).unwrap()
}

#[test]
fn hipersim_box_samples_match_hipersims_interpolation() {
    use Boundary::{Mirror, Repeat};
    let t = Table::read("small_box_samples.csv");
    let mut worst = 0.0f64;
    let mut n = 0;
    for (name, bounds) in [
        ("default", [Repeat, Mirror, Mirror]),
        ("repeat", [Repeat; 3]),
        ("mirror", [Mirror; 3]),
    ] {
        let b = small_box(bounds);
        for row in t.rows.iter().filter(|r| t.s(r, "bounds") == name) {
            let [x, y, z] = ["x", "y", "z"].map(|c| t.f(row, c));
            let got = b.sample(x, y, z);
            for (c, comp) in ["u", "v", "w"].iter().enumerate() {
                let want = t.f(row, comp);
                // hipersim's values are printed with 9 significant digits
                let err = (got[c] - want).abs();
                worst = worst.max(err / want.abs().max(1.0));
                assert!(
                    err < 1e-8 * want.abs().max(1.0),
                    "{name} ({x}, {y}, {z}) {comp}: {} vs {want}",
                    got[c]
                );
            }
            n += 1;
        }
    }
    assert!(n >= 100);
    eprintln!("{n} hipersim point samples, worst relative difference {worst:.1e}");
}

#[test]
fn hipersim_box_spectra_match() {
    let t = Table::read("small_box_spectra.csv");
    let s = one_point_spectra(&small_box([Boundary::Repeat; 3]));
    assert_eq!(s.k1.len(), t.rows.len());
    let k = t.column("k1");
    let mut worst = 0.0f64;
    for (c, comp) in COMP.iter().enumerate() {
        let want = t.column(comp);
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..want.len() {
            assert!((s.k1[i] - k[i]).abs() < 1e-8 * k[i], "9 printed digits");
            let got = s.components()[c][i];
            worst = worst.max((got - want[i]).abs() / scale);
            assert!(
                (got - want[i]).abs() < 2e-8 * scale,
                "{comp} k{i}: {got} vs {}",
                want[i]
            );
        }
    }
    eprintln!("hipersim box spectra: worst difference {worst:.1e} of the largest value");
}
