"""Train Stable-Baselines3 PPO on windarena's FarmEnv, and measure its steps/s.

    pip install ./python stable-baselines3      # SB3 brings torch
    python examples/sb3_train.py --steps 20480 [--n-envs 1] [--noise procedural] [--out runs/sb3] [--eval]
    python examples/sb3_train.py --n-envs 6 --rust-vec    # 6 copies stepped on Rust threads

The set-up of the Python original's timing (docs/performance.md#the-python-original: SB3
PPO, 1 env, n_steps 512, batch 64, 5.3 env steps/s) with the paper's PPO settings
(docs/decisions.md#ppo: 2 x 128 tanh MLPs, lr 3e-4, 10 epochs, gamma 0.99, GAE 0.95, clip 0.2,
entropy 0.01) on windarena's environment (paper defaults, procedural noise). Prints env
steps/s including updates, then evaluates the trained policy deterministically on the five
standard inflows (power gain G).
"""

import argparse
import json
import time

import numpy as np

import windarena


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=20480, help="total env steps")
    ap.add_argument("--n-envs", type=int, default=1)
    ap.add_argument("--rust-vec", action="store_true",
                    help="step the copies in parallel on Rust threads (windarena.sb3.SB3VecFarmEnv)")
    ap.add_argument("--noise", default="procedural", help="clean, procedural or an adversary checkpoint")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None, help="save the SB3 model here (zip)")
    ap.add_argument("--eval", action="store_true", help="evaluate on the five standard inflows")
    args = ap.parse_args()

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    if args.rust_vec:
        from stable_baselines3.common.vec_env import VecMonitor

        from windarena.sb3 import SB3VecFarmEnv

        venv = VecMonitor(SB3VecFarmEnv(args.n_envs, noise=args.noise))
        venv.seed(args.seed)
    else:
        venv = make_vec_env(lambda: windarena.FarmEnv(noise=args.noise), n_envs=args.n_envs, seed=args.seed)
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=512,
        batch_size=64,
        n_epochs=10,
        learning_rate=3e-4,
        gamma=0.99,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.01,
        vf_coef=0.5,
        max_grad_norm=0.5,
        policy_kwargs=dict(net_arch=dict(pi=[128, 128], vf=[128, 128]), activation_fn=torch.nn.Tanh),
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    wall = time.perf_counter() - t0
    result = {"env_steps": model.num_timesteps, "wall_s": wall, "steps_per_s": model.num_timesteps / wall,
              "n_envs": args.n_envs, "rust_vec": args.rust_vec, "torch": torch.__version__}
    if args.out:
        model.save(args.out)
    if args.eval:
        gains = []
        for k, (ws, wd) in enumerate(windarena.STANDARD_INFLOWS):
            env = windarena.FarmEnv(noise=args.noise, seed=k, inflow={"ws": [ws, ws], "wd": [wd, wd]})
            obs, _ = env.reset(seed=k)
            p = b = 0.0
            done = False
            while not done:
                action, _ = model.predict(obs, deterministic=True)
                obs, _, term, trunc, info = env.step(action)
                p, b, done = p + info["farm_power"], b + info["base_farm_power"], term or trunc
            gains.append(p / b - 1.0)
        result["gain_mean"] = float(np.mean(gains))
        result["gains"] = gains
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
