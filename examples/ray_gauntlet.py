"""`windarena gauntlet DIR` on a Ray cluster: every episode a task, results identical to local.

    python examples/ray_gauntlet.py runs/ar                     # a local Ray instance
    python examples/ray_gauntlet.py runs/ar --address auto      # join a running cluster
    python examples/ray_gauntlet.py runs/ar --check             # also run locally and compare

Writes DIR/gauntlet_ray.csv (the format of DIR/gauntlet.csv) and prints the matrix.
Workers need `pip install windarena` (the same build); the models travel with the tasks.
"""

import argparse
import os
import time

import numpy as np
import ray

import windarena
from windarena.distributed import ray_gauntlet


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--address", default=None, help="Ray address (default: start a local instance on 127.0.0.1)")
    ap.add_argument("--check", action="store_true", help="compare with the local gauntlet cell by cell")
    args = ap.parse_args()
    if args.address:
        ray.init(address=args.address)
    else:
        ray.init(_node_ip_address="127.0.0.1", include_dashboard=False)
    t0 = time.perf_counter()
    g = ray_gauntlet(args.run_dir)
    print(f"Ray gauntlet: {len(g.rows)} x {len(g.cols)} cells x 5 inflows in {time.perf_counter() - t0:.1f} s")
    ray.shutdown()
    out = os.path.join(args.run_dir, "gauntlet_ray.csv")
    with open(out, "w") as f:
        f.write(g.to_csv())
    print(f"{'':>10}" + "".join(f"{c:>18}" for c in g.cols))
    for r, row in enumerate(g.rows):
        print(f"{row:>10}" + "".join(f"{100 * g.mean[r, c]:>+9.2f}% ±{100 * g.se[r, c]:5.2f}" for c in range(len(g.cols))))
    if args.check:
        t0 = time.perf_counter()
        local = windarena.gauntlet(args.run_dir)
        same = np.array_equal(local.gains, g.gains) and local.rows == g.rows and local.cols == g.cols
        print(f"local gauntlet in {time.perf_counter() - t0:.1f} s: {'identical' if same else 'DIFFERENT'}")
        if not same:
            raise SystemExit(1)
    print(out)


if __name__ == "__main__":
    main()
