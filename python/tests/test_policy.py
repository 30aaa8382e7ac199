"""Policy: checkpoints as deterministic callables, and as frozen adversaries in FarmEnv."""

import numpy as np
import pytest

import windarena


def test_load_and_call(run_dir):
    p = windarena.Policy.load(run_dir / "models" / "P0")
    assert (p.observation_dim, p.action_dim) == (88, 2)
    same = windarena.Policy.load(str(run_dir / "models" / "P0.json"))
    env = windarena.FarmEnv(noise="procedural")
    obs, _ = env.reset(seed=0)
    a = p(obs)
    assert a.shape == (2,) and a.dtype == np.float32 and np.all(np.abs(a) <= 1)
    np.testing.assert_array_equal(a, same(obs))
    np.testing.assert_array_equal(a, windarena.Policy.random(88, 2, seed=1)(obs))
    batch = np.stack([obs, -obs, obs])
    out = p(batch)
    assert out.shape == (3, 2)
    np.testing.assert_array_equal(out[0], a)
    np.testing.assert_array_equal(out[2], a)
    assert p.value(batch).shape == (3, 1)
    with pytest.raises(ValueError, match="expects"):
        p(np.zeros(5, np.float32))
    with pytest.raises(FileNotFoundError):
        windarena.Policy.load(run_dir / "models" / "P7")


def test_policy_drives_an_episode(run_dir):
    # Each step turns every turbine by 2a degrees for the policy's action a (within the 2 deg a
    # 10 s step allows), and the episode ends by truncation after its 5 steps.
    p = windarena.Policy.load(run_dir / "models" / "P0")
    env = windarena.FarmEnv(episode_steps=5)
    obs, info = env.reset(seed=0)
    yaw = info["last"][:, 2].copy()
    steps, done = 0, False
    while not done:
        a = p(obs)
        assert np.any(a != 0)
        obs, r, term, trunc, info = env.step(a)
        steps, done = steps + 1, term or trunc
        yaw += 2.0 * a.astype(np.float64)
        np.testing.assert_allclose(info["last"][:, 2], yaw, rtol=0, atol=1e-9)
        assert np.isfinite(r)
    assert steps == 5 and trunc and not term


def test_adversary_checkpoint_as_noise(run_dir):
    env = windarena.FarmEnv(noise=run_dir / "models" / "A0", episode_steps=5)
    _, info = env.reset(seed=0)
    assert info["error_model"] == "adversary"
    with pytest.raises(ValueError, match="not an adversary for this farm"):
        windarena.FarmEnv(noise=run_dir / "models" / "P0")  # 2 actions, not 8


def test_python_episode_equals_the_gauntlet_episode(run_dir):
    # P0 acting from Python against A0 as FarmEnv noise is the gauntlet's (P0, A0) episode.
    models = run_dir / "models"
    p = windarena.Policy.load(models / "P0")
    k = 1
    ws, wd = windarena.STANDARD_INFLOWS[k]
    env = windarena.FarmEnv(noise=models / "A0", seed=k, inflow={"ws": [ws, ws], "wd": [wd, wd]})
    obs, _ = env.reset(seed=k)
    power = base = 0.0
    done = False
    while not done:
        obs, _, term, trunc, info = env.step(p(obs))
        power, base, done = power + info["farm_power"], base + info["base_farm_power"], term or trunc
    gain = windarena._native.episode_gain(str(models / "P0"), str(models / "A0"), k)
    assert power / base - 1.0 == gain
