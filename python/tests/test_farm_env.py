"""FarmEnv: the Gymnasium contract, the info dict, errors with the Rust messages, rendering."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import windarena


def _check(env):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=False)
    return [str(w.message) for w in caught]


@pytest.mark.parametrize("noise", ["clean", "procedural"])
def test_check_env_passes_without_warnings(noise):
    # Through gymnasium.make, so that check_env can also test the rgb_array render mode.
    env = gym.make(windarena.FARM_ENV_ID, noise=noise, episode_steps=20)
    assert _check(env.unwrapped) == []


def test_check_env_on_a_direct_instance_and_with_rendering():
    # Without a spec check_env cannot re-create the env in other render modes; that note is
    # the only message.
    for env in (windarena.FarmEnv(episode_steps=20),
                windarena.FarmEnv(render_mode="rgb_array", episode_steps=20)):
        assert all("not having a spec" in m for m in _check(env)), _check(env)


def test_spaces_and_episode_contract():
    env = windarena.FarmEnv(episode_steps=3)
    assert env.observation_space == gym.spaces.Box(-1, 1, (88,), np.float32)
    assert env.action_space == gym.spaces.Box(-1, 1, (2,), np.float32)
    obs, info = env.reset(seed=7)
    assert obs.dtype == np.float32 and obs.shape == (88,)
    assert 6.0 <= info["ws"] <= 7.0 and 267.0 <= info["wd"] <= 273.0
    assert info["step"] == 0 and info["reward"] == 0.0
    for k in range(1, 4):
        obs, r, term, trunc, info = env.step(np.array([5.0, 0.0]))  # clipped to a = 1
        assert obs.dtype == np.float32 and env.observation_space.contains(obs)
        assert isinstance(r, float) and term is False and trunc == (k == 3)
        assert info["last"][0, 2] == pytest.approx(2.0 * k)  # 2 degrees per agent step
    with pytest.raises(RuntimeError, match="step called after the episode ended"):
        env.step(np.zeros(2))
    env.reset()
    env.step([0.0, 0.0])  # lists are fine too


def test_seeded_resets_are_identical():
    a, b = windarena.FarmEnv(noise="procedural"), windarena.FarmEnv(noise="procedural")
    oa, ia = a.reset(seed=11)
    ob, ib = b.reset(seed=11)
    np.testing.assert_array_equal(oa, ob)
    for _ in range(5):
        ra, rb = a.step([0.3, -0.2]), b.step([0.3, -0.2])
        np.testing.assert_array_equal(ra[0], rb[0])
        assert ra[1] == rb[1]
    oc, _ = a.reset(seed=12)
    assert not np.array_equal(oa, oc)


def test_info_holds_truth_sensed_errors_and_both_farms():
    env = windarena.FarmEnv(noise="procedural")
    _, info = env.reset(seed=3)
    _, r, _, _, info = env.step([0.0, 0.0])
    for key in ("truth", "sensed", "errors", "last"):
        assert info[key].shape == (2, 4) and info[key].dtype == np.float64
    # sensed = truth + errors (wd wrapped into [0, 360))
    s, t, e = info["sensed"], info["truth"], info["errors"]
    np.testing.assert_allclose(s[:, [0, 2, 3]], (t + e)[:, [0, 2, 3]], rtol=0, atol=1e-9)
    np.testing.assert_allclose(s[:, 1], np.mod(t[:, 1] + e[:, 1], 360.0), atol=1e-9)
    assert np.abs(e).sum() > 0  # procedural noise is on
    assert info["base_power"].shape == (2,) and info["base_power_last"].shape == (2,)
    # in a constant wind the own yaw is the misalignment, whatever the frame
    assert info["yaw_frame"] == "wind"
    np.testing.assert_array_equal(info["own_yaw"], info["last"][:, 2])
    assert info["farm_power"] > 0 and info["base_farm_power"] > 0
    assert info["reward"] == r
    assert info["clean_obs"].shape == (88,) and info["clean_obs"].dtype == np.float32
    assert info["error_model"] == "procedural"


def test_bad_configuration_is_a_value_error_with_the_rust_message():
    with pytest.raises(ValueError) as e:
        windarena.FarmEnv(inflow={"ws": [7.0, 6.0]})
    assert str(e.value) == (
        "invalid `inflow.ws`: must be a finite range [lo, hi] with lo ≤ hi (lo ≥ 0), got [7, 6]"
    )
    with pytest.raises(ValueError, match=r"invalid `history`: must be at least 1 previous step"):
        windarena.FarmEnv(history=0)
    with pytest.raises(ValueError, match=r"invalid `errors.power.bias`: must be finite and ≥ 0"):
        windarena.FarmEnv(errors={"power": {"sigma": 0.0, "bias": -5e5}})
    with pytest.raises(ValueError, match="missing field `sigma`"):  # as in a TOML file
        windarena.FarmEnv(**{"errors.power.bias": 1e5})
    with pytest.raises(ValueError, match=r"invalid `twin.dt_env_s`"):
        windarena.FarmEnv({"twin": {"dt_env_s": 7.0}})
    with pytest.raises(ValueError, match="pitch"):
        windarena.FarmEnv("[errors.pitch]\nsigma = 1.0\nbias = 1.0\n")
    with pytest.raises(ValueError, match="episode_step"):
        windarena.FarmEnv(episode_step=10)  # a typo of episode_steps
    with pytest.raises(TypeError, match="noise must be"):
        windarena.FarmEnv(noise=3)
    with pytest.raises(ValueError, match="layout"):
        windarena.FarmEnv(layout=[(0.0, 0.0), (0.0, 0.0)])  # two turbines in one spot
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        windarena.FarmEnv(noise="/nonexistent/models/A0")
    env = windarena.FarmEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="protagonist action has 3 entries, expected 2"):
        env.step([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="non-finite entry at 1"):
        env.step([0.0, np.nan])


def test_configuration_from_a_toml_file_and_overrides(tmp_path):
    path = tmp_path / "farm.toml"
    path.write_text("episode_steps = 5\n[inflow]\nws = [6.5, 6.5]\nwd = [270.0, 270.0]\n")
    env = windarena.FarmEnv(path, **{"inflow.wd": [268.0, 268.0]})
    _, info = env.reset(seed=0)
    assert (info["ws"], info["wd"]) == (6.5, 268.0)
    assert "episode_steps = 5" in env.config_toml
    with pytest.raises(ValueError, match=r"invalid `inflow.ws`"):
        windarena.FarmEnv(str(path), inflow={"ws": [-1.0, 6.0]})
    bad = tmp_path / "bad.toml"
    bad.write_text("[inflow]\nws = [6.5, 6.5]\ngust = 3\n")
    with pytest.raises(ValueError, match="gust"):
        windarena.FarmEnv(bad)
    with pytest.raises(FileNotFoundError):
        windarena.FarmEnv(str(tmp_path / "missing.toml"))


def test_layouts():
    env = windarena.FarmEnv(layout="2x2")
    assert env.action_space.shape == (4,) and env.observation_space.shape == (176,)
    env = windarena.FarmEnv(layout=[(0.0, 0.0), (560.0, 0.0), (1120.0, 0.0)], episode_steps=2)
    assert env.positions.shape == (3, 2)
    env.reset(seed=0)
    env.step(np.zeros(3))


def test_render_is_the_flow_field():
    env = windarena.FarmEnv(render_mode="rgb_array", inflow={"ws": [6.5, 6.5], "wd": [270, 270]})
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    h, w, _ = img.shape
    assert w > h > 50
    # the wake behind the first turbine is slower (darker in viridis) than the free stream
    row = img[h // 2]
    assert row[w // 2].sum() < row[5].sum()
    assert windarena.FarmEnv().render() is None


def test_turbulence_from_the_configuration():
    # A small Mann box covering the paper's farm (docs/turbulence.md#turbulence-in-the-environment).
    box = {"kind": "mann", "ti": 0.07, "n": [512, 80, 16], "spacing": [8.0, 8.0, 8.0]}
    env = windarena.FarmEnv(episode_steps=20, **{"twin.dwm.turbulence": box})
    _, info = env.reset(seed=4)
    ws = [info["truth"][0, 0]]
    for _ in range(20):
        _, reward, _, truncated, info = env.step(np.zeros(2, dtype=np.float32))
        assert reward == 0.0  # the baseline is in the same turbulence
        ws.append(info["truth"][0, 0])
    assert truncated and max(ws) - min(ws) > 0.05
    assert 'kind = "mann"' in env.config_toml
    with pytest.raises(ValueError, match=r"invalid `twin.dwm.turbulence.n`"):
        windarena.FarmEnv(**{"twin.dwm.turbulence": dict(box, n=[512, 40, 16])})
    # 2^40 points (16 TiB to make): refused before anything is allocated.
    with pytest.raises(ValueError, match=r"`twin.dwm.turbulence.n`.*memory"):
        windarena.FarmEnv(**{"twin.dwm.turbulence": dict(box, n=[1 << 20, 1 << 10, 1 << 10])})
    with pytest.raises(ValueError, match="kaimal"):
        windarena.FarmEnv(**{"twin.dwm.turbulence": {"kind": "kaimal"}})
