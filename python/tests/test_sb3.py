"""Stable-Baselines3 on windarena (skipped without SB3, which needs torch; python/ci.sh installs
both unless WINDARENA_SB3=0)."""

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.env_checker import check_env  # noqa: E402

import windarena  # noqa: E402
from windarena.sb3 import SB3VecFarmEnv  # noqa: E402


def test_sb3_check_env():
    check_env(windarena.FarmEnv(episode_steps=20), warn=True)


def test_sb3_vec_env_equals_vecfarmenv_and_trains():
    a = SB3VecFarmEnv(2, noise="procedural", episode_steps=3)
    b = windarena.VecFarmEnv(2, noise="procedural", episode_steps=3)
    a.seed(5)
    np.testing.assert_array_equal(a.reset(), b.reset(seed=5)[0])
    for t in range(1, 7):
        act = np.full((2, 2), 0.5, np.float32)
        obs, rew, dones, infos = a.step(act)
        o, r, term, trunc, info = b.step(act)
        np.testing.assert_array_equal(obs, o)
        np.testing.assert_array_equal(rew, r.astype(np.float32))
        assert dones.all() == (t % 3 == 0)
        if dones.all():
            assert infos[0]["TimeLimit.truncated"]
            np.testing.assert_array_equal(infos[1]["terminal_observation"], info["final_obs"][1])
    model = PPO("MlpPolicy", SB3VecFarmEnv(2, episode_steps=20), n_steps=64, batch_size=64, n_epochs=1, device="cpu")
    model.learn(128)
    assert model.num_timesteps == 128
