"""Reference episodes of DYNAMIKS' DWM model in a hipersim Mann box, for windarena's turbulent
DWM farm (physics::dwm with a FrozenField; test crates/physics/tests/physics_tests/dwm_dynamiks_turbulence.rs).

Run from the repository root, in a throw-away virtual environment:

    python3 -m venv /tmp/dynvenv
    /tmp/dynvenv/bin/pip install dynamiks==0.0.7 hipersim==0.1.22 py_wake==2.6.12 \
        numpy==1.26.4 xarray==2024.11.0 scipy
    /tmp/dynvenv/bin/python tools/reference/dynamiks_turbulence_reference.py

(pip adds jDWM 0.8, scipy 1.17.1 and DYNAMIKS' other dependencies; meta.json records the versions
that made the committed files.) It writes into crates/testdata/data/turbulence/dynamiks/
(about 1 MB, most of it the box):

* box_{u,v,w}.turb       a periodic hipersim Mann box (BOX below) scaled to TI 0.07 at 6.5 m/s
                         with hipersim's scale_TI, written by hipersim's to_hawc2 (little-endian
                         float32, C order (x, y, z), no header)
* episode_yaw0.csv       every DWM step of the zero-yaw episode (the baseline farm)
* episode_ramp20.csv     the same box and start, the upstream turbine yawed from 0 to +20 degrees
                         at 1 degree per DWM step (WindGym's actuator rate), then held
* meta.json              box parameters, offsets, schedule, what Ainslie got, package versions

The farm is WindGym's paper case as DYNAMIKS runs it: two PyWake V80s at (0, 0) and (560, 0) m,
ws 6.5 m/s from 270 degrees, dt 5 s, the jDWM Ainslie generator, Hill-vortex particle motion
with the cut-off U/(4 D), particles every 0.2 D (42 per turbine), no added-turbulence model (the
windarena farm has none yet), and a MetmastSite at constant wd, so the logged sensors are at the
step's end time (turbulence spec 1.6). Unlike WindGym, the box is placed around the farm with the
site's turbulence_offset (WindGym leaves it at 0, which puts the rotors on the box's y = 0 edge).

Both DYNAMIKS and windarena read the box from the same float32 files: the box is generated, scaled
and written, then DYNAMIKS' MannTurbulenceField.from_hawc2 loads it back with the scaled
alphaepsilon, L and Gamma (its spectrum_TI at U_T = 6.5 m/s is what Ainslie gets: 0.07). Each
episode gets its own freshly loaded field (DYNAMIKS' field keeps its advection state).

Rows: step n = 0 (after construction, t = 0) to N_STEPS; t = 5 n s. Columns: t, per turbine i
(0 upstream, 1 downstream): yaw_i (deg, in force during the step that ended at t), u_i, v_i, w_i
(the waked CGI-7 rotor average, what WindGym observes), ufree_i, vfree_i, wfree_i (the same without
wakes), power_i (W), ct_i; wake0_y, wake0_z: the centre of WT0's wake at x = 560 m (the PCHIP of
its particle path, as DYNAMIKS evaluates it for WT1's rotor; nan while the wake is shorter).
Nothing here is read by windarena at build or run time except through its tests.
"""
import json
import os
import platform
import sys
from importlib.metadata import version

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from csv_rows import write_rows  # noqa: E402
from scipy.interpolate import pchip_interpolate

import hipersim
from dynamiks.dwm import DWMFlowSimulation
from dynamiks.dwm.particle_deficit_profiles.ainslie import jDWMAinslieGenerator
from dynamiks.dwm.particle_motion_models import CutOffFrq, HillVortexParticleMotion
from dynamiks.sites._site import MetmastSite
from dynamiks.sites.turbulence_fields import MannTurbulenceField
from dynamiks.wind_turbines import PyWakeWindTurbines
from py_wake.examples.data.hornsrev1 import V80

OUT = os.path.join(os.path.dirname(__file__), "..", "..", "crates", "testdata", "data", "turbulence", "dynamiks")

WS, WD, TI, DT = 6.5, 270.0, 0.07, 5.0
X, Y = [0.0, 560.0], [0.0, 0.0]
# Periodic box (as WindGym and DYNAMIKS generate: no doubling, Repeat bounds on every axis):
# 2048 m x 240 m x 120 m, the inflow repeats every 2048 / 6.5 = 315 s.
BOX = dict(alphaepsilon=1.0, L=33.6, Gamma=3.9, Nxyz=(256, 24, 12), dxyz=(8.0, 10.0, 10.0), seed=4,
           HighFreqComp=0, double_xyz=(False, False, False))
# The box origin at t = 0 in DYNAMIKS' internal frame (site.turbulence_offset): box y covers
# -150 ... +90 m (the rotors' CGI nodes at |y| <= 33 m, the yawed wake's centre near -45 m), box z
# covers 10 ... 130 m (the nodes at 35 ... 105 m).
OFFSET = (-500.0, -150.0, 10.0)
BASENAME = "box_"
# WindGym's episode: spin-up ceil(2 * 560 / ws) = 173 s -> 35 DWM steps, 10 uncontrolled agent
# steps (20 DWM steps, to t = 275 s), then 200 agent steps of dt_env = 10 s (400 DWM steps).
N_STEPS = 35 + 20 + 400
RAMP_START = 56  # the first DWM step with yaw (t = 280 s), 1 degree per step up to 20
YAW_MAX = 20.0


def yaw_schedule(case, n):
    if case == "yaw0" or n < RAMP_START:
        return 0.0
    return min(YAW_MAX, float(n - RAMP_START + 1))


def make_box():
    mtf = hipersim.MannTurbulenceField.generate(**BOX, n_cpu=1)
    factor = TI / mtf.spectrum_TI(U=WS)
    mtf.scale_TI(TI=TI, U=WS)
    mtf.to_hawc2(folder=OUT, basename=BASENAME)
    return mtf, factor


def load_field(alphaepsilon):
    files = [os.path.join(OUT, BASENAME + c + ".turb") for c in "uvw"]
    return MannTurbulenceField.from_hawc2(files, Nxyz=BOX["Nxyz"], dxyz=BOX["dxyz"], alphaepsilon=alphaepsilon,
                                          L=BOX["L"], Gamma=BOX["Gamma"], seed=BOX["seed"],
                                          HighFreqComp=BOX["HighFreqComp"], double_xyz=BOX["double_xyz"])


def make_farm(field):
    r_max = max(abs(x - 0.5 * (max(X) + min(X))) for x in X)
    site = MetmastSite(WS, field, wd_lst=[WD] * (N_STEPS + 2), dt=DT, max_wd_step=2 * 360 / (2 * np.pi * r_max),
                       update_interval=DT, turbulence_offset=list(OFFSET))
    wts = PyWakeWindTurbines(x=X, y=Y, windTurbine=V80())
    return DWMFlowSimulation(site, wts, particleDeficitGenerator=jDWMAinslieGenerator(), dt=DT,
                             particleMotionModel=HillVortexParticleMotion(temporal_filter=CutOffFrq(4)),
                             d_particle=0.2, n_particles=None, wind_direction=WD, addedTurbulenceModel=None)


def wake_centre(fs, src, x):
    """Centre (y, z) of turbine src's wake at internal x, as DYNAMIKS' deficit evaluation finds it
    (its own particle selection and PCHIP), or (nan, nan)."""
    idx = fs.get_active_particles_idx(src, x)
    if len(idx) < 2:
        return float("nan"), float("nan")
    pos = fs.particle_position_xip[:, src, idx]
    if not (pos[0].min() <= x <= pos[0].max()):
        return float("nan"), float("nan")
    return float(pchip_interpolate(pos[0], pos[1], x)), float(pchip_interpolate(pos[0], pos[2], x))


def row(fs, n, yaw):
    wts = fs.windTurbines
    u = np.asarray(wts.rotor_avg_windspeed)  # (3, n_wt) or (n_wt, 3)
    uf = np.asarray(wts.rotor_avg_freestream)
    if u.shape[0] != 3:
        u, uf = u.T, uf.T
    p = np.atleast_1d(wts.power())
    ct = np.atleast_1d(wts.ct())
    out = {"step": n, "t": float(fs.time)}
    for i in range(2):
        out[f"yaw_{i}"] = yaw[i]
        for c, name in enumerate("uvw"):
            out[f"{name}_{i}"] = float(u[c, i])
        for c, name in enumerate("uvw"):
            out[f"{name}free_{i}"] = float(uf[c, i])
        out[f"power_{i}"] = float(p[i])
        out[f"ct_{i}"] = float(ct[i])
    out["wake0_y"], out["wake0_z"] = wake_centre(fs, 0, X[1])
    return out


def run(case, alphaepsilon):
    field = load_field(alphaepsilon)
    fs = make_farm(field)
    ti = [float(v) for v in np.atleast_1d(fs.windTurbines.rotor_avg_ti())]
    yaw = [0.0, 0.0]
    rows = [row(fs, 0, yaw)]
    for n in range(1, N_STEPS + 1):
        yaw = [yaw_schedule(case, n), 0.0]
        fs.windTurbines.yaw = np.array(yaw)
        fs.step()
        rows.append(row(fs, n, yaw))
    assert abs(rows[-1]["t"] - N_STEPS * DT) < 1e-9
    return rows, ti, int(fs.n_particles)


def write_csv(name, rows):
    write_rows(os.path.join(OUT, name), rows)


def main():
    os.makedirs(OUT, exist_ok=True)
    mtf, factor = make_box()
    loaded = load_field(mtf.alphaepsilon)
    assert np.array_equal(np.asarray(loaded.uvw), np.asarray(mtf.uvw, dtype=np.float32))
    uvw = np.asarray(loaded.uvw, dtype=np.float64)
    meta = {
        "made_by": "tools/reference/dynamiks_turbulence_reference.py",
        "versions": {p: version(p) for p in ("dynamiks", "py_wake", "hipersim", "jDWM", "numpy", "scipy", "xarray")},
        "python": platform.python_version(),
        "host": platform.machine(),
        "ws": WS, "wd": WD, "ti": TI, "dt": DT, "x": X, "y": Y, "turbine": "py_wake V80 (hornsrev1)",
        "box": {**{k: (list(v) if isinstance(v, tuple) else v) for k, v in BOX.items()},
                "files": [BASENAME + c + ".turb" for c in "uvw"], "bounds": ["Repeat"] * 3,
                "scale_TI_factor": factor, "alphaepsilon_scaled": mtf.alphaepsilon,
                "spectrum_TI_at_ws": mtf.spectrum_TI(U=WS),
                "sample_mean_uvw": uvw.reshape(3, -1).mean(1).tolist(),
                "sample_std_uvw": uvw.reshape(3, -1).std(1).tolist()},
        "turbulence_offset": list(OFFSET), "turbulence_transport_speed": WS,
        "n_steps": N_STEPS, "ramp_start_step": RAMP_START, "yaw_max": YAW_MAX,
        "yaw_rate_deg_per_step": 1.0,
        "flow_model": "DWMFlowSimulation(MetmastSite(constant wd, update_interval=dt), PyWakeWindTurbines(V80), "
                      "jDWMAinslieGenerator(), HillVortexParticleMotion(CutOffFrq(4)), d_particle=0.2, "
                      "addedTurbulenceModel=None)",
        "cases": {},
    }
    for case, fname in (("yaw0", "episode_yaw0.csv"), ("ramp20", "episode_ramp20.csv")):
        rows, ti, n_particles = run(case, mtf.alphaepsilon)
        write_csv(fname, rows)
        p = np.array([[r["power_0"], r["power_1"]] for r in rows[1:]])
        meta["cases"][case] = {"file": fname, "ainslie_ti": ti, "n_particles": n_particles,
                               "mean_power_W": p.mean(0).tolist(), "std_power_W": p.std(0).tolist()}
        print(case, "Ainslie TI", ti, "mean P", p.mean(0), "std P", p.std(0))
    with open(os.path.join(OUT, "meta.json"), "w") as f:
        json.dump(meta, f, indent=1)


if __name__ == "__main__":
    main()
