"""Reference episodes of DYNAMIKS' DWM model in a wind that turns within the episode, for
windarena's wind-direction series (physics::dwm::wind_direction; test
crates/physics/tests/physics_tests/dwm_dynamiks_wind_direction.rs).

Run from the repository root, in a throw-away virtual environment (the same one as
dynamiks_turbulence_reference.py):

    python3 -m venv /tmp/dynvenv
    /tmp/dynvenv/bin/pip install dynamiks==0.0.7 hipersim==0.1.22 py_wake==2.6.12 \
        numpy==1.26.4 xarray==2024.11.0 scipy
    /tmp/dynvenv/bin/python tools/reference/dynamiks_wind_direction_reference.py

It writes crates/testdata/data/wind_direction/ (episode_<case>.csv and meta.json). The Mann
episodes read the committed box of the turbulence reference
(crates/testdata/data/turbulence/dynamiks/box_*.turb) exactly as that script does.

The farm is WindGym's paper case as DYNAMIKS runs it: two PyWake V80s at (0, 0) and (560, 0) m,
ws 6.5 m/s, dt 5 s, the jDWM Ainslie generator, Hill-vortex particle motion with the cut-off
U/(4 D), particles every 0.2 D, no added-turbulence model, and a MetmastSite whose wd_lst is the
case's schedule sampled every dt from t = 0, with WindGym's rate limit
max_wd_step = 2 m * 360 / (2 pi max_dist) (max_dist = 280 m, the largest distance of a turbine
from the layout's bounding-box centre: 0.409 degrees per step) and update_interval = dt.
Laminar cases use a NoTurbulenceField(ti = 0.07) (the Ainslie TI 0.07, no fluctuations).

Schedules (degrees, t in s from the farm's construction):
  ramp   265 until 300 s, then +0.02 deg/s to 275, then held (0.1 deg per step: the frame follows)
  sine   270 + 5 sin(2 pi t / 600)
  step   270 until 600 s, then 275 (a jump far faster than the frame may turn: the tilt carries it)
  cross  267 until 300 s, then +0.05 deg/s to 273, then held (crosses the row's axis at 270)

Yaw (upstream turbine 0; turbine 1 commands 0):
  yaw0   no command
  ramp20 +1 degree per DWM step from step 56 (t = 280 s) to +20, then held

Frames:
  wind   DYNAMIKS as it is: the yaw misalignment is what the controller sets (a tracker keeps the
         nacelles on the frame's wind)
  ground WindGym's fixed nacelle: after every DWM step the yaw is increased by the frame's change
         during that step (WindFarmEnv._shift_yaw_frame's convention: a +5 deg change of wd with a
         fixed nacelle reads +5 deg); the command adds to the shifted yaw

Rows: step n = 0 (after construction, t = 0) to N_STEPS. Columns: t, frame (fs.wind_direction, deg),
tilt (the site's wd_small at t, deg), per turbine i: yawcmd_i (the yaw set before the step that
ended at t), yaw_i (after it, after the ground frame's shift), u_i, v_i, w_i (the waked CGI-7
rotor average in the internal frame, what WindGym observes), power_i (W), ct_i.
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

from dynamiks.dwm import DWMFlowSimulation
from dynamiks.dwm.particle_deficit_profiles.ainslie import jDWMAinslieGenerator
from dynamiks.dwm.particle_motion_models import CutOffFrq, HillVortexParticleMotion
from dynamiks.sites._site import MetmastSite
from dynamiks.sites.turbulence_fields import MannTurbulenceField, NoTurbulenceField
from dynamiks.wind_turbines import PyWakeWindTurbines
from py_wake.examples.data.hornsrev1 import V80

ROOT = os.path.join(os.path.dirname(__file__), "..", "..", "crates", "testdata", "data")
OUT = os.path.join(ROOT, "wind_direction")
BOX_DIR = os.path.join(ROOT, "turbulence", "dynamiks")

WS, TI, DT = 6.5, 0.07, 5.0
X, Y = [0.0, 560.0], [0.0, 0.0]
D = 80.0
N_STEPS = 35 + 20 + 400
RAMP_START = 56
YAW_MAX = 20.0
MAX_TURB_MOVE = 2.0


def schedule(name, t):
    if name == "ramp":
        return 265.0 + np.clip(0.02 * (t - 300.0), 0.0, 10.0)
    if name == "sine":
        return 270.0 + 5.0 * np.sin(2 * np.pi * t / 600.0)
    if name == "step":
        return np.where(t < 600.0, 270.0, 275.0)
    if name == "cross":
        return 267.0 + np.clip(0.05 * (t - 300.0), 0.0, 6.0)
    raise ValueError(name)


def yaw_command(case, n):
    if case == "yaw0" or n < RAMP_START:
        return 0.0
    return 1.0 if n - RAMP_START < YAW_MAX else 0.0


def max_wd_step():
    cx, cy = 0.5 * (max(X) + min(X)), 0.5 * (max(Y) + min(Y))
    max_dist = max(max(np.hypot(x - cx, y - cy) for x, y in zip(X, Y)), D / 2)
    return MAX_TURB_MOVE * 360 / (2 * np.pi * max_dist)


def load_box():
    meta = json.load(open(os.path.join(BOX_DIR, "meta.json")))
    b = meta["box"]
    files = [os.path.join(BOX_DIR, f) for f in b["files"]]
    field = MannTurbulenceField.from_hawc2(files, Nxyz=tuple(b["Nxyz"]), dxyz=tuple(b["dxyz"]),
                                           alphaepsilon=b["alphaepsilon_scaled"], L=b["L"],
                                           Gamma=b["Gamma"], seed=b["seed"],
                                           HighFreqComp=b["HighFreqComp"],
                                           double_xyz=tuple(b["double_xyz"]))
    return field, meta["turbulence_offset"]


def make_farm(wd_lst, turbulence):
    if turbulence == "mann":
        field, offset = load_box()
    else:
        field, offset = NoTurbulenceField(ti=TI), [0, 0, 0]
    site = MetmastSite(WS, field, wd_lst=list(wd_lst), dt=DT, max_wd_step=max_wd_step(),
                       update_interval=DT, turbulence_offset=list(offset))
    wts = PyWakeWindTurbines(x=X, y=Y, windTurbine=V80())
    return DWMFlowSimulation(site, wts, particleDeficitGenerator=jDWMAinslieGenerator(), dt=DT,
                             particleMotionModel=HillVortexParticleMotion(temporal_filter=CutOffFrq(4)),
                             d_particle=0.2, n_particles=None, wind_direction=float(wd_lst[0]),
                             addedTurbulenceModel=None), site


def row(fs, site, n, cmd):
    wts = fs.windTurbines
    u = np.asarray(wts.rotor_avg_windspeed)
    if u.shape[0] != 3:
        u = u.T
    p = np.atleast_1d(wts.power())
    ct = np.atleast_1d(wts.ct())
    yaw = np.atleast_1d(wts.yaw)
    out = {"step": n, "t": float(fs.time), "frame": float(fs.wind_direction),
           "tilt": float(np.interp(fs.time, site.time_lst, site.wd_small))}
    for i in range(2):
        out[f"yawcmd_{i}"] = float(cmd[i])
        out[f"yaw_{i}"] = float(yaw[i])
        for c, name in enumerate("uvw"):
            out[f"{name}_{i}"] = float(u[c, i])
        out[f"power_{i}"] = float(p[i])
        out[f"ct_{i}"] = float(ct[i])
    return out


def run(sched, yaw_case, frame, turbulence):
    t = np.arange(N_STEPS + 2) * DT
    wd_lst = schedule(sched, t)
    fs, site = make_farm(wd_lst, turbulence)
    yaw = np.zeros(2)
    rows = [row(fs, site, 0, yaw)]
    for n in range(1, N_STEPS + 1):
        # The command: the yaw in force (after the last shift) plus this step's increment.
        cmd = yaw.copy()
        cmd[0] += yaw_command(yaw_case, n)
        fs.windTurbines.yaw = cmd.copy()
        before = float(fs.wind_direction)
        fs.step()
        yaw = np.atleast_1d(fs.windTurbines.yaw).astype(float).copy()
        if frame == "ground":
            yaw = np.clip(yaw + (float(fs.wind_direction) - before), -90.0, 90.0)
            fs.windTurbines.yaw = yaw.copy()
        rows.append(row(fs, site, n, cmd))
    assert abs(rows[-1]["t"] - N_STEPS * DT) < 1e-9
    return rows, wd_lst, site


def write_csv(name, rows):
    write_rows(os.path.join(OUT, name), rows)


CASES = [
    # (schedule, yaw, frame, turbulence)
    ("ramp", "yaw0", "wind", "laminar"),
    ("ramp", "ramp20", "wind", "laminar"),
    ("sine", "ramp20", "wind", "laminar"),
    ("step", "yaw0", "wind", "laminar"),
    ("step", "ramp20", "wind", "laminar"),
    ("cross", "yaw0", "wind", "laminar"),
    ("cross", "ramp20", "wind", "laminar"),
    ("cross", "yaw0", "ground", "laminar"),
    ("step", "ramp20", "ground", "laminar"),
    ("cross", "ramp20", "wind", "mann"),
    ("step", "yaw0", "wind", "mann"),
    ("cross", "ramp20", "ground", "mann"),
]


def main():
    os.makedirs(OUT, exist_ok=True)
    meta = {
        "made_by": "tools/reference/dynamiks_wind_direction_reference.py",
        "versions": {p: version(p) for p in ("dynamiks", "py_wake", "hipersim", "jDWM", "numpy", "scipy")},
        "python": platform.python_version(),
        "ws": WS, "ti": TI, "dt": DT, "x": X, "y": Y, "turbine": "py_wake V80 (hornsrev1)",
        "max_wd_step_deg": max_wd_step(), "update_interval_s": DT, "n_steps": N_STEPS,
        "ramp_start_step": RAMP_START, "yaw_max": YAW_MAX,
        "box": "crates/testdata/data/turbulence/dynamiks (its meta.json)",
        "cases": {},
    }
    for sched, yaw_case, frame, turb in CASES:
        name = f"{turb}_{sched}_{yaw_case}_{frame}"
        rows, wd_lst, site = run(sched, yaw_case, frame, turb)
        fname = f"episode_{name}.csv"
        write_csv(fname, rows)
        p = np.array([[r["power_0"], r["power_1"]] for r in rows[1:]])
        meta["cases"][name] = {"file": fname, "schedule": sched, "yaw": yaw_case, "frame": frame,
                               "turbulence": turb, "wd_lst": [float(v) for v in wd_lst],
                               "max_abs_tilt_deg": float(np.abs(site.wd_small).max()),
                               "mean_power_W": p.mean(0).tolist()}
        print(name, "max tilt", meta["cases"][name]["max_abs_tilt_deg"], "mean P", p.mean(0), flush=True)
    with open(os.path.join(OUT, "meta.json"), "w") as f:
        json.dump(meta, f, indent=1)


if __name__ == "__main__":
    main()
