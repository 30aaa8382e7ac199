#!/usr/bin/env python3
"""What holding a plan is worth in the held-out turning set (docs/results.md#a-turning-wind-the-first-learned-controllers).

For every case of the set (`simulate --wd-case`, clean sensors, the wind frame, 200 agent steps)
and every plan "upstream turbine at Y°, downstream aligned" on a grid, the episode's gain G.
It prints, per standard inflow, the best plan held through all five of its schedules (what a
controller can keep that senses the starting inflow once and cannot trust later readings, as when
an attacker within ±10° hides the turn) and the best plan per case in hindsight, and over the
whole set: the best single plan (a sensor-blind plan chosen on this set), the best per-inflow held
plans and the best per-case plans.

    tools/turning-held-plans.py [--bin target/release/windarena] [--step 2] [--jobs 2]
"""
import argparse
import concurrent.futures as cf
import json
import subprocess
import sys

INFLOWS = ["6.1/267.5", "6.3/272.5", "6.5/270", "6.7/268.5", "6.9/271.5"]
KINDS = ["constant", "cross", "sine", "step"]  # and real-k for inflow k


def gain(binary: str, case: str, yaw: float) -> float:
    out = subprocess.run(
        [binary, "simulate", "--wd-case", case, "--agent", "target", f"--yaw-target={yaw},0", "--steps", "200", "--json"],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out)["power_gain"]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bin", default="target/release/windarena")
    p.add_argument("--step", type=float, default=2.0, help="the plan grid's spacing (deg), over ±30°")
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args()
    n = int(round(30 / a.step))
    yaws = [a.step * k for k in range(-n, n + 1)]
    cases = [f"{kind}@{inflow}" for k, inflow in enumerate(INFLOWS) for kind in KINDS + [f"real-{k + 1}"]]
    with cf.ThreadPoolExecutor(a.jobs) as ex:
        futures = {(c, y): ex.submit(gain, a.bin, c, y) for c in cases for y in yaws}
        g = {key: f.result() for key, f in futures.items()}
    mean = lambda v: sum(v) / len(v)
    print("| inflow | best held plan (upstream °) | its mean over the 5 schedules | best per case, mean |")
    print("|---|---|---|---|")
    held_all, hind_all = [], []
    for inflow in INFLOWS:
        mine = [c for c in cases if c.endswith("@" + inflow)]
        best = max(yaws, key=lambda y: mean([g[(c, y)] for c in mine]))
        held = [g[(c, best)] for c in mine]
        hind = [max(g[(c, y)] for y in yaws) for c in mine]
        held_all += held
        hind_all += hind
        print(f"| {inflow} | {best:+.0f} | {100 * mean(held):+.1f} % | {100 * mean(hind):+.1f} % |")
    single = max(yaws, key=lambda y: mean([g[(c, y)] for c in cases]))
    print()
    print(f"Over the 25 cases: one plan for all ({single:+.0f}°) {100 * mean([g[(c, single)] for c in cases]):+.1f} %; "
          f"the best plan per starting inflow, held {100 * mean(held_all):+.1f} %; the best plan per case "
          f"(hindsight) {100 * mean(hind_all):+.1f} %.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
