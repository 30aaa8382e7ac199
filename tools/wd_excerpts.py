"""Real wind-direction excerpts for windarena's held-out turning-wind evaluation set
(env::wd_schedule, `kind = "excerpt"`; docs/decisions.md#a-turning-wind).

Source: PyWake 2.6.12 (MIT licence), py_wake/examples/data/time_series.npz: one year of
10-minute means (52 559 samples: ws, wd, ws_std) bundled with PyWake's examples. Run in any
environment with py_wake installed (e.g. the DYNAMIKS venv of tools/reference/):

    /tmp/dynvenv/bin/python tools/wd_excerpts.py

It writes crates/env/data/wd_excerpts.csv: five excerpts of five consecutive samples (40 min,
more than an episode's 2 285 s from the farm's construction) in which every ws is within
5-8 m/s (the paper's inflows), chosen as the first windows whose 30-minute change |wd(+30 min) -
wd(0)| is nearest the 30th, 50th, 70th, 90th and 95th percentiles of that change over all such
windows. Directions are unwrapped within an excerpt; windarena applies each relative to its
first sample (the episode's drawn direction plus the excerpt's change), sampled linearly.
"""
import os

import numpy as np
import py_wake

SRC = os.path.join(os.path.dirname(py_wake.__file__), "examples", "data", "time_series.npz")
OUT = os.path.join(os.path.dirname(__file__), "..", "crates", "env", "data", "wd_excerpts.csv")
LEN, DT = 5, 600.0
PERCENTILES = [30, 50, 70, 90, 95]


def main():
    d = np.load(SRC)
    ws, wd = d["ws"], d["wd"]
    starts, change = [], []
    for k in range(len(ws) - LEN + 1):
        w = ws[k:k + LEN]
        if np.all(np.isfinite(w)) and np.all((w >= 5.0) & (w <= 8.0)) and np.all(np.isfinite(wd[k:k + LEN])):
            u = np.rad2deg(np.unwrap(np.deg2rad(wd[k:k + LEN])))
            starts.append(k)
            change.append(abs(u[3] - u[0]))
    change = np.array(change)
    print(f"{len(starts)} windows; 30-min change median {np.median(change):.2f} deg, "
          f"90th {np.percentile(change, 90):.2f} deg")
    rows = []
    for n, p in enumerate(PERCENTILES):
        target = np.percentile(change, p)
        j = int(np.argmin(np.abs(change - target)))
        k = starts[j]
        u = np.rad2deg(np.unwrap(np.deg2rad(wd[k:k + LEN])))
        for i in range(LEN):
            rows.append((f"real-{n + 1}", p, k + i, i * DT, u[i], ws[k + i]))
        print(f"real-{n + 1}: p{p} samples {k}..{k + LEN - 1}, 30-min change {change[j]:.2f} deg")
    with open(OUT, "w") as f:
        f.write("# Made by tools/wd_excerpts.py from PyWake 2.6.12 (MIT) "
                "py_wake/examples/data/time_series.npz (10-minute means); sample = its index there.\n")
        f.write("excerpt,percentile,sample,time_s,wd_deg,ws_m_s\n")
        for r in rows:
            f.write("%s,%d,%d,%.1f,%.6f,%.5f\n" % r)


if __name__ == "__main__":
    main()
