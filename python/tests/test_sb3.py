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


def _ppo(env, seed=3, **kw):
    import torch

    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=1, device="cpu", seed=seed, **kw)
    # SB3 initialises the action head at gain 0.01: make the actions large enough that some
    # are clipped and some are not.
    torch.manual_seed(seed)
    with torch.no_grad():
        model.policy.action_net.weight.mul_(300.0)
        model.policy.action_net.bias.normal_(0.0, 0.5)
    return model


def test_an_imported_ppo_acts_as_sb3_predicts(tmp_path):
    from windarena.sb3 import import_ppo

    env = windarena.FarmEnv(episode_steps=20)
    model = _ppo(env)
    policy = import_ppo(model)
    obs = np.random.default_rng(0).uniform(-1, 1, (1000, env.observation_space.shape[0])).astype(np.float32)
    want, _ = model.predict(obs, deterministic=True)
    got = policy(obs)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-5)
    assert (np.abs(want) == 1).any() and (np.abs(want) < 0.9).any()
    # From its .zip too, and the same episode gains.
    model.save(tmp_path / "m.zip")
    from_zip = import_ppo(tmp_path / "m.zip")
    np.testing.assert_array_equal(from_zip(obs), got)
    # windarena's own reader of the .zip (no torch; what `windarena audit m.zip` imports): the same
    # weights, so the same actions to the bit.
    np.testing.assert_array_equal(windarena.Policy.from_sb3_zip(tmp_path / "m.zip")(obs), got)

    def episode_gain(act):
        e = windarena.FarmEnv(episode_steps=20)
        o, _ = e.reset(seed=4)
        p = b = 0.0
        done = False
        while not done:
            o, _, term, trunc, info = e.step(act(o))
            p, b, done = p + info["farm_power"], b + info["base_farm_power"], term or trunc
        return p / b - 1.0

    g_sb3 = episode_gain(lambda o: model.predict(o, deterministic=True)[0])
    assert episode_gain(policy) == pytest.approx(g_sb3, rel=0, abs=1e-6)


def test_an_sb3_model_that_cannot_be_imported_or_played_is_refused_naming_why(tmp_path):
    import gymnasium as gym
    import torch

    # (An accepted model's card: test_the_sb3_audit_example_runs.)
    for model, says in [
        (_ppo(windarena.FarmEnv(episode_steps=20), policy_kwargs={"activation_fn": torch.nn.ReLU}), "ReLU"),
        (PPO("MlpPolicy", gym.make("CartPole-v1"), device="cpu"), "not a 1-D Box"),
        (PPO("MlpPolicy", gym.make("Pendulum-v1"), device="cpu"), "observation entries"),
    ]:
        with pytest.raises(ValueError, match=says):
            windarena.audit(model, out=tmp_path / "bad", exploit_steps=0)
    with pytest.raises(ValueError, match="not a Stable-Baselines3 PPO"):
        windarena.audit(tmp_path / "missing.zip", out=tmp_path / "bad")
    assert not (tmp_path / "bad").exists(), "nothing written"


def test_the_sb3_audit_example_runs(tmp_path):
    import pathlib
    import subprocess
    import sys

    example = pathlib.Path(__file__).resolve().parents[2] / "examples" / "sb3_audit.py"
    out = subprocess.run(
        [sys.executable, str(example), "--steps", "512", "--episode-steps", "20", "--exploit-steps", "0",
         "--out", str(tmp_path / "card")],
        check=True, capture_output=True, text=True,
    )
    assert "**worst case found**" in out.stdout, out.stdout
    card = windarena.AuditCard.from_json((tmp_path / "card" / "audit.json").read_text())
    assert card.name == "file-policy" and card.controller == "Stable-Baselines3 PPO"
    assert np.isfinite(card.worst_case_found) and card.worst_case_found <= card.clean.mean
    for f in ("policy.json", "policy.safetensors", "audit.md", "audit.png"):
        assert (tmp_path / "card" / f).is_file(), f
