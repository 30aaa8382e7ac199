"""VecFarmEnv: the same episodes as FarmEnv copies, same-step autoreset with final_obs."""

import numpy as np
import pytest

import windarena


def test_copies_equal_single_envs_through_an_autoreset():
    n, steps = 3, 4
    vec = windarena.VecFarmEnv(n, noise="procedural", episode_steps=steps)
    singles = [windarena.FarmEnv(noise="procedural", episode_steps=steps) for _ in range(n)]
    assert vec.observation_space.shape == (n, 88) and vec.action_space.shape == (n, 2)
    obs, _ = vec.reset(seed=10)
    for k, e in enumerate(singles):
        np.testing.assert_array_equal(obs[k], e.reset(seed=10 + k)[0])
    rng = np.random.default_rng(0)
    for t in range(1, 2 * steps + 1):
        actions = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        obs, rew, term, trunc, info = vec.step(actions)
        assert obs.dtype == np.float32 and rew.shape == (n,)
        assert not term.any() and trunc.all() == (t % steps == 0)
        for k, e in enumerate(singles):
            o, r, _, tr, i = e.step(actions[k])
            assert r == rew[k] and info["farm_power"][k] == i["farm_power"]
            assert tr == trunc[k]  # so that the autoreset below is checked at t = 4 and 8
            if tr:
                assert info["_final_obs"][k]
                np.testing.assert_array_equal(info["final_obs"][k], o)
                o, _ = e.reset()
            np.testing.assert_array_equal(obs[k], o)


def test_actions_of_the_wrong_shape():
    vec = windarena.VecFarmEnv(2)
    vec.reset(seed=0)
    with pytest.raises(ValueError):
        vec.step(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="num_envs"):
        windarena.VecFarmEnv(0)
