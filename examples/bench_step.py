"""Python-side cost of `windarena.FarmEnv.step` against the Rust env step (issue 7: <= 2x).

    python examples/bench_step.py [--batches 20] [--steps 100] [--json]

Both measured in this process the same way as `windarena bench`'s `env_step_us`: the paper's
2-turbine farm with procedural noise, one long episode from reset(seed=0), the same varied
action sequence, the median over batches of the mean step time, resets excluded. The Rust
figure is `env::bench::env_step_us` itself; the Python figures time
- `gym`: `windarena.FarmEnv.step` (the Gymnasium env: action conversion, the native step with
  the GIL released, the observation array and the info dict of numpy arrays);
- `vec6`: `windarena.VecFarmEnv(6).step`, per env step (6 copies on Rust threads).
Runs alternate (Rust, Python, Rust, Python) and the lower of each pair is kept, as the host is
shared and noisy.
"""

import argparse
import json
import time

import numpy as np

import windarena
from windarena import _native


def actions(n):
    k = np.arange(n, dtype=np.float32)
    return [np.array(a, dtype=np.float32) for a in zip(np.sin(k * np.float32(0.1)), np.float32(0.3) * np.cos(k * np.float32(0.07)))]


def python_step_us(batches, steps):
    env = windarena.FarmEnv(noise="procedural", episode_steps=batches * steps + 1)
    acts = actions(batches * steps)
    env.reset(seed=0)
    times = []
    for b in range(batches):
        block = acts[b * steps:(b + 1) * steps]
        t0 = time.perf_counter()
        for a in block:
            env.step(a)
        times.append((time.perf_counter() - t0) / steps * 1e6)
    return float(np.median(times))


def vec_step_us(n_envs, steps):
    vec = windarena.VecFarmEnv(n_envs, noise="procedural")
    vec.reset(seed=0)
    acts = [np.tile(a, (n_envs, 1)) for a in actions(steps)]
    t0 = time.perf_counter()
    for a in acts:
        vec.step(a)
    return (time.perf_counter() - t0) / (steps * n_envs) * 1e6


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batches", type=int, default=20)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rust, py = [], []
    for _ in range(2):
        rust.append(_native.rust_env_step_us(args.batches, args.steps))
        py.append(python_step_us(args.batches, args.steps))
    out = {
        "rust_env_step_us": min(rust),
        "python_farmenv_step_us": min(py),
        "overhead_us": min(py) - min(rust),
        "ratio": min(py) / min(rust),
        "vec6_step_us_per_env": vec_step_us(6, 400),
    }
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for k, v in out.items():
            print(f"{k:>24}: {v:9.2f}")


if __name__ == "__main__":
    main()
