"""Reference data for windarena's turbulence crate (crates/turbulence), made with hipersim.

Run from the repository root, in a throw-away virtual environment:

    python3 -m venv /tmp/hipersim-venv
    /tmp/hipersim-venv/bin/pip install hipersim==0.1.22 numpy==1.26.4 scipy
    /tmp/hipersim-venv/bin/python tools/reference/mann_reference.py

Made with hipersim 0.1.22, numpy 1.26.4, scipy 1.17.1, Python 3.11.7 (the versions are also
written to meta.json). It writes into crates/turbulence/tests/data/ (about 300 kB):

* small_box_{u,v,w}.turb   one small hipersim box (SMALL below) in hipersim's own HAWC2 writer
                           (little-endian float32, C order (x, y, z), no header)
* small_box_samples.csv    hipersim's TurbulenceField(...)(x, y, z) of that box at points in and
                           far outside the box, for three choices of per-axis bounds
* small_box_spectra.csv    hipersim's one-point spectra of that box (turb_utils.spectra, unbinned)
* sqrt_tensor.csv          hipersim's square-root tensor B (volume factor and low-wavenumber
                           correction included) at low wavenumbers and at random indices
* spectra_<config>.csv     expected one-point spectra of the box computed from hipersim's B,
                           and the mean and standard error of hipersim's box spectra over SEEDS
* box_stats.csv            per-seed sample mean, std and u-w correlation of those boxes
* psi.csv                  hipersim's analytic one-point spectra: table lookup and its integral
* spectrum_ti.csv          hipersim's theoretical TI (spectrum_TI) of several box configurations
* meta.json                parameters of every configuration and the package versions

Nothing here is read by windarena at build or run time except through its tests.
"""
import json
import os
import platform
import sys
from importlib.metadata import version

import numpy as np
import scipy

from hipersim import MannTurbulenceField, TurbulenceField
from hipersim._hipersim import Bounds
from hipersim.turbgen.spectral_tensor import MannSpectralTensor
from hipersim.turbgen.turb_utils import spectra

OUT = os.path.join(os.path.dirname(__file__), "..", "..", "crates", "turbulence", "tests", "data")

MANN = dict(alphaepsilon=1.0, L=33.6, Gamma=3.9, HighFreqComp=0)
CONFIGS = {
    # the spectra configuration: periodic box (WindGym and dynamiks generate without doubling)
    "periodic": dict(Nxyz=(512, 32, 32), dxyz=(2.0, 4.0, 4.0), double_xyz=(False, False, False)),
    # the same box with hipersim's default doubling of y and z
    "doubled": dict(Nxyz=(512, 32, 32), dxyz=(2.0, 4.0, 4.0), double_xyz=(False, True, True)),
}
SMALL = dict(Nxyz=(64, 12, 12), dxyz=(2.0, 3.0, 3.0), double_xyz=(False, True, True), seed=7)
SEEDS = list(range(1, 21))


def fmt(v):
    return "%.9g" % v


def write_csv(name, header, rows):
    with open(os.path.join(OUT, name), "w") as f:
        f.write(",".join(header) + "\n")
        for r in rows:
            f.write(",".join(r if isinstance(r, str) else fmt(r) for r in r) + "\n")


def tensor(cfg):
    return MannSpectralTensor(**MANN, Nxyz=cfg["Nxyz"], dxyz=cfg["dxyz"], double_xyz=cfg["double_xyz"])


def low_k_indices(mst):
    """Indices in FFT order of m1 in {0,1,2,5,14,15}, m2, m3 in {-1,0,1}: around and on the edge of
    the low-wavenumber correction (3/L = 0.0893 rad/m = 14.55 steps of k1 for L1 = 1024 m)."""
    out = []
    for m1 in (0, 1, 2, 5, 14, 15):
        for m2 in (-1, 0, 1):
            for m3 in (-1, 0, 1):
                out.append((m1, m2 % mst.N2, m3 % mst.N3))
    return out


def main():
    os.makedirs(OUT, exist_ok=True)
    rng = np.random.default_rng(2024)
    meta = {
        "made_by": "tools/reference/mann_reference.py",
        "versions": {"hipersim": version("hipersim"), "numpy": np.__version__, "scipy": scipy.__version__,
                     "python": platform.python_version()},
        "host": platform.machine(),
        "mann": MANN, "configs": {}, "seeds": SEEDS,
    }

    # ---- square-root tensor and expected spectra, hipersim boxes over seeds ----
    tensor_rows, stats_rows = [], []
    for name, cfg in CONFIGS.items():
        meta["configs"][name] = {k: list(v) for k, v in cfg.items()}
        mst = tensor(cfg)
        B = np.asarray(mst.spectral_vars, dtype=np.float64)  # (3, 3, N1r, N2, N3), alphaepsilon = 1
        idx = low_k_indices(mst)
        for _ in range(30):
            idx.append((int(rng.integers(0, mst.N1r)), int(rng.integers(0, mst.N2)), int(rng.integers(0, mst.N3))))
        idx.append((mst.N1r - 1, 3, 5))  # the k1 Nyquist plane
        for i1, i2, i3 in idx:
            tensor_rows.append([name, str(i1), str(i2), str(i3)] + [B[a, b, i1, i2, i3] for a in range(3)
                                                                    for b in range(3)])

        Nx, dx = cfg["Nxyz"][0], cfg["dxyz"][0]
        dk1 = 2 * np.pi / (mst.N1 * dx)
        P = np.einsum("ai...,bi...->ab...", B, B)  # E|C_a C_b| * 2, per wavenumber
        # expected one-point spectra for m = 1 .. N1/2 - 1 (the Nyquist plane is Hermitian-fixed)
        E = {c: P[a, b, 1:mst.N1 // 2].sum(axis=(1, 2)) / dk1 for c, (a, b) in
             {"uu": (0, 0), "vv": (1, 1), "ww": (2, 2), "uw": (0, 2)}.items()}

        S = {c: [] for c in ("uu", "vv", "ww", "uw")}
        for seed in SEEDS:
            tf = mst.generate(seed=seed)
            uvw = np.asarray(tf.uvw, dtype=np.float64)
            k, (suu, svv, sww, suw) = spectra(uvw, Nx, dx)
            for c, s in zip(S, (suu, svv, sww, suw)):
                S[c].append(s[:Nx // 2 - 1])
            m = uvw.reshape(3, -1).mean(axis=1)
            sd = uvw.reshape(3, -1).std(axis=1)
            rho = np.mean((uvw[0] - m[0]) * (uvw[2] - m[2])) / (sd[0] * sd[2])
            stats_rows.append([name, str(seed)] + list(m) + list(sd) + [rho])
        k = k[:Nx // 2 - 1]
        rows = []
        for i in range(len(k)):
            row = [k[i]] + [E[c][i] for c in S]
            for c in S:
                a = np.array(S[c])[:, i]
                row += [a.mean(), a.std(ddof=1) / np.sqrt(len(a))]
            rows.append(row)
        header = ["k1"] + ["expected_" + c for c in S]
        for c in S:
            header += ["box_mean_" + c, "box_sem_" + c]
        write_csv(f"spectra_{name}.csv", header, rows)
        print(name, "done", flush=True)
    write_csv("sqrt_tensor.csv", ["config", "ik1", "ik2", "ik3"] + [f"b{a}{b}" for a in (1, 2, 3) for b in (1, 2, 3)],
              tensor_rows)
    write_csv("box_stats.csv", ["config", "seed", "mean_u", "mean_v", "mean_w", "std_u", "std_v", "std_w", "rho_uw"],
              stats_rows)

    # ---- the small box: HAWC2 files, point samples, spectra ----
    meta["small_box"] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in SMALL.items()}
    tf = MannTurbulenceField.generate(**MANN, Nxyz=SMALL["Nxyz"], dxyz=SMALL["dxyz"],
                                      double_xyz=SMALL["double_xyz"], seed=SMALL["seed"])
    tf.to_hawc2(folder=OUT, basename="small_box_")
    files = [os.path.join(OUT, f"small_box_{c}.turb") for c in "uvw"]
    Nxyz, dxyz = SMALL["Nxyz"], SMALL["dxyz"]
    ext = np.array(Nxyz) * np.array(dxyz)
    pts = [np.zeros(3), (np.array(Nxyz) - 1) * dxyz, np.array([2 * dxyz[0], 3 * dxyz[1], 5 * dxyz[2]])]
    pts += [rng.uniform(0, 1, 3) * ext for _ in range(15)]
    pts += [rng.uniform(-3, 4, 3) * ext for _ in range(20)]
    pts += [np.array([-1e-9, ext[1] - dxyz[1] + 1e-9, -dxyz[2] * 0.5])]
    pts = np.array(pts)
    sample_rows = []
    for bname, bounds in (("default", None), ("repeat", Bounds.Repeat), ("mirror", Bounds.Mirror)):
        field = TurbulenceField.from_hawc2(files, Nxyz, dxyz, double_xyz=SMALL["double_xyz"])
        if bounds is not None:
            field = TurbulenceField(field.uvw, Nxyz, dxyz, double_xyz=SMALL["double_xyz"], bounds=bounds)
        vals = field(pts[:, 0], pts[:, 1], pts[:, 2])
        for p, v in zip(pts, vals):
            sample_rows.append([bname] + ["%.17g" % c for c in p] + ["%.9g" % c for c in v])
    write_csv("small_box_samples.csv", ["bounds", "x", "y", "z", "u", "v", "w"], sample_rows)
    field = TurbulenceField.from_hawc2(files, Nxyz, dxyz)
    k, S4 = spectra(np.asarray(field.uvw, dtype=np.float64), Nxyz[0], dxyz[0])
    write_csv("small_box_spectra.csv", ["k1", "uu", "vv", "ww", "uw"],
              [[k[i]] + [s[i] for s in S4] for i in range(len(k))])

    # ---- analytic one-point spectra ----
    psi_rows = []
    k1 = np.array([0.001, 0.003, 0.01, 0.03, 0.05, 0.1, 0.3, 1.0, 3.0])
    for L, G in ((29.4, 3.9), (33.6, 3.9), (33.6, 0.0), (33.6, 2.0)):
        m = MannTurbulenceField(np.zeros((3, 2, 2, 2)), 1.0, L, G, (2, 2, 2), (1, 1, 1))
        _, lk = m.spectra_lookup(k1)
        _, ik = m.spectra_integrated(k1)
        for i in range(len(k1)):
            psi_rows.append([L, G, k1[i]] + [p[i] for p in lk] + [p[i] for p in ik])
    write_csv("psi.csv", ["L", "Gamma", "k1", "lookup_uu", "lookup_vv", "lookup_ww", "lookup_uw",
                          "integrated_uu", "integrated_vv", "integrated_ww", "integrated_uw"], psi_rows)

    # ---- theoretical TI (hipersim's spectrum_TI: the lookup table summed over the box band) ----
    ti_cases = [
        ("ref_box", 1.0, 29.4, 3.9, (1024, 32, 24), (8, 10, 10), 6.5),
        ("windgym_generate", 0.1, 33.6, 3.9, (4096, 512, 64), (4, 8, 8), 6.5),
        ("windgym_fixed", 0.1, 33.6, 3.9, (2048, 512, 64), (3, 3, 3), 6.5),
        ("dynamiks_test", 1.0, 29.4, 3.9, (1024, 128, 32), (3.2, 3.2, 3.2), 6.5),
        ("dynamiks_default", 1.0, 33.6, 3.9, (8192, 64, 64), (1, 1, 1), 8.0),
        ("spectra_config", 1.0, 33.6, 3.9, (512, 32, 32), (2, 4, 4), 6.5),
        ("small_box", 1.0, 33.6, 3.9, SMALL["Nxyz"], SMALL["dxyz"], 6.5),
        ("added_autoscaling", 1.0, 5.0, 0.0, (128, 128, 128), (1.5625, 0.625, 0.625), 1.0),
        ("added_sync", 1.0, 5.0, 0.0, (128, 128, 128), (4, 8, 8), 1.0),
    ]
    ti_rows = []
    for name, ae, L, G, N, d, U in ti_cases:
        m = MannTurbulenceField(np.zeros((3, 2, 2, 2)), ae, L, G, N, d)
        ti = m.spectrum_TI(U)
        ti_rows.append([name, ae, L, G, N[0], d[0], U, ti, m.get_alpha_epsilon(0.07, U), 0.07 / ti])
    write_csv("spectrum_ti.csv", ["name", "alphaepsilon", "L", "Gamma", "Nx", "dx", "U", "ti",
                                  "alphaepsilon_for_ti_0.07", "scale_for_ti_0.07"], ti_rows)

    with open(os.path.join(OUT, "meta.json"), "w") as f:
        json.dump(meta, f, indent=1)
    print("written to", os.path.abspath(OUT), file=sys.stderr)


if __name__ == "__main__":
    main()
