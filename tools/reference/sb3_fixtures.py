"""Stable-Baselines3 models for the Rust importer's tests (`crates/rl/tests/rl_tests/sb3_import.rs`).

Writes into `crates/rl/tests/data/sb3/`:

- `ppo_mlp.zip`: PPO `MlpPolicy` (tanh, net_arch [16, 16]) on `windarena.FarmEnv`'s default
  spaces (88 observations, 2 actions), its action head scaled up so that actions span the box
  and some are clipped; `ppo_mlp.json`: SB3's `predict(deterministic=True)` and value
  estimate of each of 200 observations (`observations()`, which the test recomputes).
- `ppo_relu.zip` (ReLU activations), `ppo_sde.zip` (gSDE), `ppo_pendulum.zip` (3
  observations), `ppo_cartpole.zip` (a discrete action space): what must be refused.

Run in a throw-away venv with stable-baselines3 and windarena installed
(`WINDARENA_RAY=0 bash python/ci.sh` makes one): `python tools/reference/sb3_fixtures.py`.
The models are untrained (SB3's initialisation with seed 0): the importer's tests need
weights, not skill. Made with stable-baselines3 2.9.2, torch 2.16.
"""

import json
import os
import sys

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO

OUT = os.path.join(os.path.dirname(__file__), "..", "..", "crates", "rl", "tests", "data", "sb3")


def farm_env():
    import windarena

    return windarena.FarmEnv()


def observations(n, d):
    """`n` observations of `d` entries in [-1, 1] that the Rust test computes the same way
    (exact IEEE operations), so that only SB3's answers need storing."""
    i, j = np.meshgrid(np.arange(n), np.arange(d), indexing="ij")
    k = (i * 37 + j * 11 + (i * j) % 7) % 201
    return (k / 100.0 - 1.0).astype(np.float32)


def main():
    os.makedirs(OUT, exist_ok=True)
    env = farm_env()
    model = PPO("MlpPolicy", env, policy_kwargs=dict(net_arch=[16, 16]), seed=0, device="cpu")
    with torch.no_grad():
        model.policy.action_net.weight.mul_(400.0)
        model.policy.action_net.bias.uniform_(-0.5, 0.5)
        model.policy.log_std.uniform_(-1.0, 0.0)
    model.save(os.path.join(OUT, "ppo_mlp.zip"))
    obs = observations(200, env.observation_space.shape[0])
    actions, _ = model.predict(obs, deterministic=True)
    with torch.no_grad():
        values = model.policy.predict_values(torch.as_tensor(obs)).numpy()[:, 0]
    with open(os.path.join(OUT, "ppo_mlp.json"), "w") as f:
        json.dump(
            {
                "actions": np.asarray(actions, np.float32).tolist(),
                "values": values.astype(np.float32).tolist(),
            },
            f,
        )
    PPO("MlpPolicy", env, policy_kwargs=dict(net_arch=[8], activation_fn=torch.nn.ReLU), seed=0, device="cpu").save(
        os.path.join(OUT, "ppo_relu.zip")
    )
    PPO("MlpPolicy", env, policy_kwargs=dict(net_arch=[8]), use_sde=True, seed=0, device="cpu").save(
        os.path.join(OUT, "ppo_sde.zip")
    )
    PPO("MlpPolicy", gym.make("Pendulum-v1"), policy_kwargs=dict(net_arch=[8]), seed=0, device="cpu").save(
        os.path.join(OUT, "ppo_pendulum.zip")
    )
    PPO("MlpPolicy", gym.make("CartPole-v1"), policy_kwargs=dict(net_arch=[8]), seed=0, device="cpu").save(
        os.path.join(OUT, "ppo_cartpole.zip")
    )
    print("wrote", sorted(os.listdir(OUT)), file=sys.stderr)


if __name__ == "__main__":
    main()
