"""Reference episodes of `windarena simulate --wd-series FILE [--yaw-frame ground]` made with
DYNAMIKS 0.0.7: the environment's whole episode (spin-up, warm-up, agent steps of two DWM steps
with the yaw budget, the zero-yaw baseline farm with its tracker, the reward window) rebuilt on
DYNAMIKS' DWMFlowSimulation and MetmastSite, for the test
crates/arena/tests/arena_tests/wind_direction_cli.rs (docs/physics.md#dwm-a-turning-wind).

Run from the repository root in the throw-away virtual environment of
dynamiks_wind_direction_reference.py (its docstring has the pip line):

    /tmp/dynvenv/bin/python tools/reference/dynamiks_env_wind_direction_reference.py

It writes crates/testdata/data/wind_direction/env/: the schedules (<name>.csv, columns
time_s,wd, what the test hands to --wd-series), one episode per case (episode_<case>.csv, the
columns of `simulate --csv`) and meta.json. The farm is the one of that script (its make_farm:
the paper's two V80s, 6.5 m/s, laminar Ainslie TI 0.07, WindGym's rate limit 0.409 deg/step).

What the environment does, as rebuilt here (crates/env/src/twin.rs, farm_env.rs):
  * the series is the file sampled every DWM step (5 s) from the farms' construction, numpy's
    linear interpolation, the last value held, ceil(duration / 5) + 2 samples long, with
    duration = spin-up 173 s + (11 warm-up + N agent steps) * 10 s;
  * spin-up: 35 DWM steps of both farms; warm-up: 11 agent steps without a command; an agent
    step is 2 DWM steps;
  * the controller is `--agent target --yaw-target=T0,T1`: each agent step it orders
    a = float32(clip((T - yaw) / 2, -1, 1)) from the true yaw at the last DWM step, and the
    turbine turns by the budget 2a degrees at 1 degree per DWM step (clip(budget, +-1) each
    DWM step, the yaw clipped to +-90);
  * the baseline farm turns toward zero misalignment at 1 degree per DWM step before each of
    its DWM steps (WindGym's Global tracker: a no-op in the wind frame);
  * ground frame: after each DWM step the yaw grows by the frame's change in that step
    (dynamiks_wind_direction_reference.py's convention), for both farms;
  * a row per agent step (step 0 after the warm-up): true values at the last DWM step:
    ws_i = |U_rot|, wd_i = frame + atan2(v, u) (degrees), yaw_i, power_i, base_power_i; the farm
    sums; the reward mean(P_farm)/mean(P_base) - 1 over the last 10 agent-step means; wd_frame
    (the simulator's frame); sensed_wd_i (the agent-step mean of wd_i wrapped into [0, 360):
    clean sensors).
Nothing here is read by windarena at build or run time except through its tests.
"""
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from dynamiks_wind_direction_reference import ROOT, make_farm, write_csv  # noqa: E402

OUT = os.path.join(ROOT, "wind_direction", "env")
DT, DT_ENV, SUB = 5.0, 10.0, 2
RATE, LIMIT = 1.0, 90.0
SPIN_UP_S = math.ceil(2.0 * 560.0 / 6.5)  # 173 s: two flow-throughs of the 560 m row
WARM_UP = 11
WINDOW = 10
STEPS = 100

SCHEDULES = {
    # 267 deg until 300 s, across the row's axis at 0.05 deg/s to 273 deg, then held.
    "cross": [(0.0, 267.0), (300.0, 267.0), (420.0, 273.0)],
    # 270 deg, then 5 degrees within one DWM step at 600 s: far faster than the frame may turn.
    "step": [(0.0, 270.0), (600.0, 270.0), (605.0, 275.0)],
    # 270 + 5 sin(2 pi t / 600), tabulated every 10 s.
    "sine": [(t, 270.0 + 5.0 * math.sin(2 * math.pi * t / 600.0)) for t in np.arange(0.0, 1401.0, 10.0)],
}

CASES = [
    # (schedule, frame, yaw targets)
    ("cross", "wind", (-20.0, 0.0)),
    ("cross", "ground", (-20.0, 0.0)),
    ("step", "ground", (15.0, 0.0)),
    ("sine", "wind", (20.0, -5.0)),
]


def dwm_step(fs, yaw, frame):
    """One DWM step at yaw `yaw`; the yaw after it (the ground frame's shift added)."""
    fs.windTurbines.yaw = yaw.copy()
    before = float(fs.wind_direction)
    fs.step()
    yaw = np.atleast_1d(fs.windTurbines.yaw).astype(float).copy()
    if frame == "ground":
        yaw = np.clip(yaw + (float(fs.wind_direction) - before), -LIMIT, LIMIT)
        fs.windTurbines.yaw = yaw.copy()
    return yaw


def state(fs):
    """Per turbine (ws, wd, power) at the current time."""
    u = np.asarray(fs.windTurbines.rotor_avg_windspeed)
    if u.shape[0] != 3:
        u = u.T
    p = np.atleast_1d(fs.windTurbines.power())
    frame = float(fs.wind_direction)
    return [(float(np.sqrt(u[0, i] ** 2 + u[1, i] ** 2 + u[2, i] ** 2)),
             frame + math.degrees(math.atan2(u[1, i], u[0, i])), float(p[i])) for i in range(2)]


def episode(table, frame, target):
    duration = SPIN_UP_S + (WARM_UP + STEPS) * DT_ENV
    n = math.ceil(duration / DT) + 2
    tt, ww = zip(*table)
    wd_lst = np.interp(np.arange(n) * DT, tt, ww)
    fa, _ = make_farm(wd_lst, "laminar")
    fb, _ = make_farm(wd_lst, "laminar")
    ya, yb = np.zeros(2), np.zeros(2)

    def base_step(yb):
        yb = np.clip(yb + np.clip(-yb, -RATE, RATE), -LIMIT, LIMIT)
        return dwm_step(fb, yb, frame)

    for _ in range(math.ceil(SPIN_UP_S / DT)):
        ya = dwm_step(fa, ya, frame)
        yb = base_step(yb)
    farm_w, base_w, rows = [], [], []
    for k in range(WARM_UP + STEPS):
        step = k - (WARM_UP - 1)  # the agent step this row ends (< 0: warm-up; 0: its last)
        budget = np.zeros(2)
        if step > 0:
            a = np.float32(np.clip((np.array(target) - ya) / (SUB * RATE), -1.0, 1.0))
            budget = a.astype(np.float64) * (SUB * RATE)
        sums = np.zeros((2, 2))  # per turbine: wd, power
        base_sum = np.zeros(2)
        for _ in range(SUB):
            delta = np.clip(budget, -RATE, RATE)
            ya = np.clip(ya + delta, -LIMIT, LIMIT)
            budget = budget - delta
            ya = dwm_step(fa, ya, frame)
            yb = base_step(yb)
            s = state(fa)
            pb = np.atleast_1d(fb.windTurbines.power())
            for i in range(2):
                sums[i] += [s[i][1], s[i][2]]
                base_sum[i] += float(pb[i])
        farm_w.append(sum(sums[i, 1] / SUB for i in range(2)))
        base_w.append(sum(base_sum[i] / SUB for i in range(2)))
        farm_w, base_w = farm_w[-WINDOW:], base_w[-WINDOW:]
        if step < 0:
            continue
        f, b = sum(farm_w) / len(farm_w), sum(base_w) / len(base_w)
        s = state(fa)
        pb = np.atleast_1d(fb.windTurbines.power())
        row = {"step": step, "time_s": float(fa.time)}
        for i in range(2):
            row[f"ws_{i}"], row[f"wd_{i}"] = s[i][0], s[i][1]
            row[f"yaw_{i}"], row[f"power_{i}"] = float(ya[i]), s[i][2]
            row[f"base_power_{i}"] = float(pb[i])
        row["farm_power"] = s[0][2] + s[1][2]
        row["base_farm_power"] = float(pb[0]) + float(pb[1])
        row["reward"] = f / b - 1.0 if b > 0 else 0.0
        row["wd_frame"] = float(fa.wind_direction)
        for i in range(2):
            row[f"sensed_wd_{i}"] = (sums[i, 0] / SUB) % 360.0
        rows.append(row)
    return rows, wd_lst


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, table in SCHEDULES.items():
        with open(os.path.join(OUT, f"{name}.csv"), "w") as f:
            f.write("time_s,wd\n")
            for t, w in table:
                f.write("%.12g,%.12g\n" % (t, w))
    meta = {"made_by": "tools/reference/dynamiks_env_wind_direction_reference.py",
            "farm": "dynamiks_wind_direction_reference.py make_farm (laminar)",
            "steps": STEPS, "cases": {}}
    for sched, frame, target in CASES:
        name = f"{sched}_{frame}"
        rows, wd_lst = episode(SCHEDULES[sched], frame, target)
        write_csv(os.path.join("env", f"episode_{name}.csv"), rows)  # under wind_direction/
        meta["cases"][name] = {"file": f"episode_{name}.csv", "schedule": f"{sched}.csv",
                               "frame": frame, "yaw_target": list(target),
                               "n_series": len(wd_lst),
                               "gain": sum(r["farm_power"] for r in rows[1:])
                               / sum(r["base_farm_power"] for r in rows[1:]) - 1.0}
        print(name, meta["cases"][name], flush=True)
    with open(os.path.join(OUT, "meta.json"), "w") as f:
        json.dump(meta, f, indent=1)


if __name__ == "__main__":
    main()
