"""Reference episodes of DYNAMIKS' DWM model with wake-added turbulence (IsotropicMannTurbulence),
for windarena's physics::dwm::added_turbulence (test crates/physics/tests/physics_tests/dwm_dynamiks_added_turbulence.rs).

Run from the repository root, in a throw-away virtual environment (the same pins as
dynamiks_turbulence_reference.py, whose site box, farm and episodes this reuses):

    python3 -m venv /tmp/addvenv
    /tmp/addvenv/bin/pip install dynamiks==0.0.7 hipersim==0.1.22 py_wake==2.6.12 \
        numpy==1.26.4 xarray==2024.11.0 scipy
    /tmp/addvenv/bin/python tools/reference/dynamiks_added_turbulence_reference.py

It needs the committed site box crates/testdata/data/turbulence/dynamiks/box_{u,v,w}.turb (made by
dynamiks_turbulence_reference.py; it is read, not rewritten) and writes, into the same folder:

* added_{u,v,w}.turb       a small isotropic hipersim Mann box (ADDED below: alphaepsilon 1,
                           L = D/16, Gamma 0 as DYNAMIKS' AutoScaling model makes it, but 32^3 points
                           instead of 128^3, so that it can be committed), scaled with
                           scale_TI(TI=1, U=1) as DYNAMIKS' model scales its box, written by to_hawc2
* added_episode_yaw0.csv   every DWM step of the zero-yaw episode, site box and placement as in
                           episode_yaw0.csv, with IsotropicMannTurbulence(that box) as the
                           addedTurbulenceModel
* added_episode_ramp20.csv the same with the upstream turbine's +20 degree ramp
* added_meta.json          box parameters, model coefficients, numpy's synchronized offsets
                           (np.random.seed(1); randint(0, 128, (3, 2))), versions

Rows and columns are those of episode_*.csv (see dynamiks_turbulence_reference.py), without the wake
centre columns.
"""
import importlib.util
import json
import os
import platform
from importlib.metadata import version

import numpy as np

import hipersim
from dynamiks.dwm import DWMFlowSimulation
from dynamiks.dwm.added_turbulence_models import IsotropicMannTurbulence
from dynamiks.dwm.particle_deficit_profiles.ainslie import jDWMAinslieGenerator
from dynamiks.dwm.particle_motion_models import CutOffFrq, HillVortexParticleMotion
from dynamiks.sites._site import MetmastSite
from dynamiks.wind_turbines import PyWakeWindTurbines
from py_wake.examples.data.hornsrev1 import V80

_spec = importlib.util.spec_from_file_location(
    "dynref", os.path.join(os.path.dirname(__file__), "dynamiks_turbulence_reference.py"))
ref = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ref)

OUT = ref.OUT
D = 80.0
KM1, KM2 = 0.6, 0.35
# DYNAMIKS' AutoScaling box is 128^3 at (2.5, 1, 1) D / 128 (200 x 80 x 80 m); this one spans the
# same 200 x 80 x 80 m with 32^3 points.
ADDED = dict(alphaepsilon=1.0, L=D / 16.0, Gamma=0.0, Nxyz=(32, 32, 32), dxyz=(6.25, 2.5, 2.5), seed=1,
             HighFreqComp=0, double_xyz=(False, False, False))
BASENAME = "added_"


def make_added_box():
    mtf = hipersim.MannTurbulenceField.generate(**ADDED, n_cpu=1)
    factor = 1.0 / mtf.spectrum_TI(U=1.0)
    mtf.scale_TI(TI=1.0, U=1.0)
    mtf.to_hawc2(folder=OUT, basename=BASENAME)
    return mtf, factor


def load_added(alphaepsilon):
    files = [os.path.join(OUT, BASENAME + c + ".turb") for c in "uvw"]
    kw = {k: v for k, v in ADDED.items() if k != "alphaepsilon"}
    return hipersim.MannTurbulenceField.from_hawc2(files, alphaepsilon=alphaepsilon, **kw)


def make_farm(field, model):
    r_max = max(abs(x - 0.5 * (max(ref.X) + min(ref.X))) for x in ref.X)
    site = MetmastSite(ref.WS, field, wd_lst=[ref.WD] * (ref.N_STEPS + 2), dt=ref.DT,
                       max_wd_step=2 * 360 / (2 * np.pi * r_max), update_interval=ref.DT,
                       turbulence_offset=list(ref.OFFSET))
    wts = PyWakeWindTurbines(x=ref.X, y=ref.Y, windTurbine=V80())
    return DWMFlowSimulation(site, wts, particleDeficitGenerator=jDWMAinslieGenerator(), dt=ref.DT,
                             particleMotionModel=HillVortexParticleMotion(temporal_filter=CutOffFrq(4)),
                             d_particle=0.2, n_particles=None, wind_direction=ref.WD, addedTurbulenceModel=model)


def run(case, site_ae, added_ae):
    field = ref.load_field(site_ae)
    model = IsotropicMannTurbulence(load_added(added_ae), km1=KM1, km2=KM2)
    fs = make_farm(field, model)
    yaw = [0.0, 0.0]
    rows = [ref.row(fs, 0, yaw)]
    for n in range(1, ref.N_STEPS + 1):
        yaw = [ref.yaw_schedule(case, n), 0.0]
        fs.windTurbines.yaw = np.array(yaw)
        fs.step()
        rows.append(ref.row(fs, n, yaw))
    for r in rows:
        del r["wake0_y"], r["wake0_z"]
    return rows


def main():
    site_meta = json.load(open(os.path.join(OUT, "meta.json")))
    site_ae = site_meta["box"]["alphaepsilon_scaled"]
    mtf, factor = make_added_box()
    loaded = load_added(mtf.alphaepsilon)
    assert np.array_equal(np.asarray(loaded.uvw), np.asarray(mtf.uvw, dtype=np.float32))
    uvw = np.asarray(loaded.uvw, dtype=np.float64)
    np.random.seed(1)
    ioffsets = np.random.randint(0, 128, (3, 2))
    meta = {
        "made_by": "tools/reference/dynamiks_added_turbulence_reference.py",
        "versions": {p: version(p) for p in ("dynamiks", "py_wake", "hipersim", "jDWM", "numpy", "scipy", "xarray")},
        "python": platform.python_version(),
        "site": "meta.json (box_*.turb, turbulence_offset, farm, schedule)",
        "model": "IsotropicMannTurbulence(hipersim.MannTurbulenceField.from_hawc2(added_*.turb), km1, km2)",
        "km1": KM1, "km2": KM2,
        "added_box": {**{k: (list(v) if isinstance(v, tuple) else v) for k, v in ADDED.items()},
                      "files": [BASENAME + c + ".turb" for c in "uvw"], "bounds": ["Repeat"] * 3,
                      "scale_TI_factor": factor, "alphaepsilon_scaled": mtf.alphaepsilon,
                      "spectrum_TI_at_1": mtf.spectrum_TI(U=1.0),
                      "sample_std_uvw": uvw.reshape(3, -1).std(1).tolist()},
        "synchronized_ioffsets_seed1_nwt2": ioffsets.tolist(),
        "cases": {},
    }
    for case in ("yaw0", "ramp20"):
        fname = f"added_episode_{case}.csv"
        rows = run(case, site_ae, mtf.alphaepsilon)
        ref.write_csv(fname, rows)
        p = np.array([[r["power_0"], r["power_1"]] for r in rows[1:]])
        u1 = np.array([r["u_1"] for r in rows[1:]])
        meta["cases"][case] = {"file": fname, "mean_power_W": p.mean(0).tolist(), "std_power_W": p.std(0).tolist(),
                               "mean_u1": float(u1.mean()), "std_u1": float(u1.std())}
        print(case, "mean P", p.mean(0), "std P", p.std(0), "u1", u1.mean(), u1.std())
    with open(os.path.join(OUT, "added_meta.json"), "w") as f:
        json.dump(meta, f, indent=1)


if __name__ == "__main__":
    main()
