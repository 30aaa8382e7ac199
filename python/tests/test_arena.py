"""ArenaEnv: the PettingZoo parallel API, zero-sum rewards, the adversary seeing the truth."""

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
from pettingzoo.test import parallel_api_test  # noqa: E402

import windarena  # noqa: E402


def test_parallel_api_test():
    parallel_api_test(windarena.ArenaEnv(episode_steps=30), num_cycles=100)


def test_zero_sum_and_observations():
    env = windarena.ArenaEnv(episode_steps=10)
    assert env.possible_agents == ["protagonist", "adversary"]
    assert env.action_space("protagonist").shape == (2,)
    assert env.action_space("adversary").shape == (8,)
    obs, infos = env.reset(seed=5)
    np.testing.assert_array_equal(obs["protagonist"], obs["adversary"])  # errors start at 0
    full = {"protagonist": np.zeros(2, np.float32), "adversary": np.ones(8, np.float32)}
    for k in range(10):
        obs, rew, term, trunc, infos = env.step(full)
        assert rew["adversary"] == -rew["protagonist"]
        np.testing.assert_array_equal(obs["adversary"], infos["adversary"]["clean_obs"])
        assert not any(term.values())
        assert all(trunc.values()) == (k == 9)
    # Each adversary move pushes every error up by 0.1 b (ws 0.4 m/s, wd 1 deg, yaw 2 deg,
    # power 50 kW): after 10 moves the bounds b; the yaw sensor reads eps_yaw - eps_wd.
    errors = infos["protagonist"]["errors"]
    np.testing.assert_allclose(errors, [[4.0, 10.0, 10.0, 5e5]] * 2, rtol=1e-9)
    assert not np.array_equal(obs["protagonist"], obs["adversary"])
    assert env.agents == []
    with pytest.raises(RuntimeError):
        env.step(full)


def test_bad_adversary_action_is_a_value_error():
    env = windarena.ArenaEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="adversary action has 3 entries, expected 8"):
        env.step({"protagonist": np.zeros(2), "adversary": np.zeros(3)})
