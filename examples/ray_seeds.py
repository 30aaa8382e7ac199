"""Seed replicates on a Ray cluster: K training runs of one method, then their gauntlets.

    python examples/ray_seeds.py --out runs/seeds --method arms-race --seeds 4 \\
        [--generations 10 --steps 250000] [--address auto]

Each run (`windarena train --method M --seed s`) is one Ray task on 2 cores; its models come
back to `OUT/<method>-seed<s>/` bit-identical to a local run with the same seed. Then every
run's gauntlet runs on Ray too (one task per episode), each written to its
`gauntlet.csv` as `windarena gauntlet` would, and the mean gain of every protagonist row over
the seeds is printed.
"""

import argparse
import os
import time

import numpy as np
import ray

from windarena.distributed import ray_gauntlet, ray_train


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--method", default="arms-race", choices=["arms-race", "ssp", "self-play"])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--generations", type=int, default=10)
    ap.add_argument("--steps", type=int, default=250_000)
    ap.add_argument("--address", default=None, help="Ray address (default: a local instance on 127.0.0.1)")
    args = ap.parse_args()
    if args.address:
        ray.init(address=args.address)
    else:
        ray.init(_node_ip_address="127.0.0.1", include_dashboard=False)
    t0 = time.perf_counter()
    dirs = ray_train(args.out, method=args.method, seeds=range(args.seeds),
                     generations=args.generations, steps=args.steps)
    print(f"{len(dirs)} runs trained in {time.perf_counter() - t0:.0f} s")
    gauntlets = []
    for d in dirs:
        g = ray_gauntlet(d)
        with open(os.path.join(d, "gauntlet.csv"), "w") as f:
            f.write(g.to_csv())
        gauntlets.append(g)
    ray.shutdown()
    rows, cols = gauntlets[0].rows, gauntlets[0].cols
    print(f"mean gain over {len(dirs)} seeds (rows x {', '.join(cols)}):")
    for r, row in enumerate(rows):
        means = np.array([[g.mean[r, c] for c in range(len(cols))] for g in gauntlets])
        print(f"{row:>8}: " + "  ".join(f"{100 * m:+7.2f}% ±{100 * s:5.2f}" for m, s in
                                       zip(means.mean(0), means.std(0, ddof=1) if len(dirs) > 1 else 0 * means[0])))


if __name__ == "__main__":
    main()
