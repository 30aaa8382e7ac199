"""Cost of auditing an imported Stable-Baselines3 PPO against a windarena policy of the same size.

    python examples/bench_audit.py [--exploit-steps 6144] [--pairs 2] [--json]

Issue "Audit any controller" asks that auditing an imported SB3 policy cost at most 1.2x
auditing a windarena protagonist of the same size. Both audits here play the paper's game with
best responses of --exploit-steps steps (one replicate) from a fresh output directory each time:
- `sb3`: `windarena.audit(model)` of an SB3 PPO with the paper's network (2 x 128 tanh),
  including its import (`windarena.sb3.import_ppo`) and the policy file it keeps;
- `native`: `windarena.audit(stem)` of that network saved as a windarena policy first (the same
  weights, so the same episodes: the ratio is the import's and the bindings' overhead alone).
Runs alternate (native, sb3, native, sb3, ...) on the shared host; the lower of each is kept.

With --callable it also audits a NumPy MLP of the same size behind a Python function (the
generic callable path: one call per vector step for the best response's six copies, one per
step of each evaluation episode, each taking the GIL) and reports the env steps/s of its best
response (steps over the best response's wall time, its checkpoint evaluations included;
target >= 2 000 on 2 cores).
"""

import argparse
import json
import os
import tempfile
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exploit-steps", type=int, default=6144)
    ap.add_argument("--pairs", type=int, default=2)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--callable", action="store_true", help="also time the generic callable path")
    args = ap.parse_args()

    import torch
    from stable_baselines3 import PPO

    import windarena
    from windarena.sb3 import import_ppo

    torch.set_num_threads(1)
    model = PPO("MlpPolicy", windarena.FarmEnv(), device="cpu", seed=0,
                policy_kwargs=dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), activation_fn=torch.nn.Tanh))
    root = tempfile.mkdtemp(prefix="windarena-bench-audit-")
    stem = os.path.join(root, "native-policy")
    import_ppo(model).save(stem)
    times = {"native": [], "sb3": []}
    cards = {}
    for k in range(args.pairs):
        for kind, controller in (("native", stem), ("sb3", model)):
            t0 = time.perf_counter()
            cards[kind] = windarena.audit(controller, out=os.path.join(root, f"{kind}-{k}"),
                                          exploit_steps=args.exploit_steps, exploit_replicates=1)
            times[kind].append(time.perf_counter() - t0)
    same = cards["native"].worst_case_found == cards["sb3"].worst_case_found
    result = {
        "exploit_steps": args.exploit_steps,
        "native_s": min(times["native"]),
        "sb3_s": min(times["sb3"]),
        "ratio": min(times["sb3"]) / min(times["native"]),
        "same_card": same,
        "runs": times,
    }
    if args.callable:
        import glob

        import numpy as np

        rng = np.random.default_rng(0)
        sizes = [windarena.FarmEnv().observation_space.shape[0], 128, 128, 2]
        ws = [rng.normal(0, 1 / np.sqrt(i), (i, o)).astype(np.float32) for i, o in zip(sizes, sizes[1:])]

        def numpy_mlp(obs):
            h = obs
            for w in ws[:-1]:
                h = np.tanh(h @ w)
            return np.clip(h @ ws[-1], -1, 1)

        out = os.path.join(root, "callable")
        windarena.audit(numpy_mlp, out=out, exploit_steps=args.exploit_steps, exploit_replicates=1)
        br = json.load(open(glob.glob(os.path.join(out, "exploit", "external-numpy_mlp.json"))[0]))
        result["callable_best_response_steps"] = br["steps"]
        result["callable_best_response_wall_s"] = br["wall_s"]
        result["callable_steps_per_s"] = br["steps"] / br["wall_s"]
    print(json.dumps(result, indent=2) if args.json else
          f"native {result['native_s']:.1f} s, SB3 {result['sb3_s']:.1f} s: {result['ratio']:.2f}x (same card: {same})")


if __name__ == "__main__":
    main()
