"""A run back in Python: `FarmEnv.from_run` is the run's environment as its evaluation uses it,
`Policy.from_run` its deployed controller (a network or the sensor-blind plan); replayed
together they give `windarena gauntlet`'s gains bit for bit. Configurations the project writes
(a manifest's `config.env` with its nulls, `config_toml`) read back as they are."""

import json
import shutil

import numpy as np
import pytest

import windarena


def _gauntlet(run):
    """The matrix `windarena gauntlet` stored for `run`: rows, cols, gains[r][c][k]."""
    g = json.loads((run / "gauntlet.json").read_text())
    return g["rows"], g["cols"], g["gains"]


def _episode_gain(env, policy, seed):
    """One episode of `policy` in `env` from `reset(seed)`: G = sum(P_farm) / sum(P_base) - 1."""
    obs, info = env.reset(seed=seed)
    power = base = 0.0
    done = False
    while not done:
        obs, _, term, trunc, info = env.step(policy.act(obs, info))
        power, base, done = power + info["farm_power"], base + info["base_farm_power"], term or trunc
    return power / base - 1.0


def test_the_guarded_controller_replays_the_gauntlet_bit_for_bit(guarded_run):
    rows, cols, gains = _gauntlet(guarded_run)
    assert cols == ["clean", "procedural", "A0"]
    guard = json.loads((guarded_run / "guard.json").read_text())
    guarded = windarena.Policy.from_run(guarded_run, "guarded")
    assert guarded.name == guard["chosen"]
    # The deployed controller and both candidates (a network, the plan), each against every
    # environment of the gauntlet at every standard inflow.
    for policy in [guarded, windarena.Policy.from_run(guarded_run, "P0"),
                   windarena.Policy.from_run(guarded_run, "sensor-blind")]:
        r = rows.index(policy.name)
        for c, noise in enumerate(cols):
            for k in range(len(windarena.STANDARD_INFLOWS)):
                env = windarena.FarmEnv.from_run(guarded_run, noise=noise, standard_inflow=k)
                assert _episode_gain(env, policy, k) == gains[r][c][k], (policy.name, noise, k)


def test_the_run_environment_is_the_recorded_one(guarded_run):
    env = windarena.FarmEnv.from_run(guarded_run)
    # --robust-observation: proprioception (one more value per turbine), sensing once, the wd
    # scaled around the axis.
    assert env.observation_space.shape == (90,)
    assert "proprioception = true" in env.config_toml and "sense_once = true" in env.config_toml
    _, info = env.reset(seed=1)
    assert 6.0 <= info["ws"] <= 7.0 and 267.0 <= info["wd"] <= 273.0  # training inflows
    k = 3
    ws, wd = windarena.STANDARD_INFLOWS[k]
    _, info = windarena.FarmEnv.from_run(guarded_run, standard_inflow=k).reset(seed=k)
    assert (info["ws"], info["wd"]) == (ws, wd)
    # Overrides are checked as every key is.
    short = windarena.FarmEnv.from_run(guarded_run, episode_steps=3, noise="A0")
    assert "episode_steps = 3" in short.config_toml and "proprioception = true" in short.config_toml
    with pytest.raises(ValueError, match="episode_step"):
        windarena.FarmEnv.from_run(guarded_run, episode_step=3)
    with pytest.raises(ValueError, match="evaluation case 5"):
        windarena.FarmEnv.from_run(guarded_run, standard_inflow=5)
    with pytest.raises(ValueError, match="layout"):
        windarena.FarmEnv.from_run(guarded_run, layout="3x3")  # the run's farm only
    # The vector and two-player forms play the same farm and settings.
    vec = windarena.VecFarmEnv.from_run(guarded_run, 2, noise="procedural", standard_inflow=k)
    obs, _ = vec.reset(seed=[k, k])
    one, _ = windarena.FarmEnv.from_run(guarded_run, noise="procedural", standard_inflow=k).reset(seed=k)
    np.testing.assert_array_equal(obs[0], one)
    np.testing.assert_array_equal(obs[1], one)
    pytest.importorskip("pettingzoo")
    arena = windarena.ArenaEnv.from_run(guarded_run, standard_inflow=k)
    obs, _ = arena.reset(seed=k)
    assert obs["protagonist"].shape == (90,) and arena.action_space("adversary").shape == (8,)


def test_a_manifest_config_with_nulls_reads_back_as_it_is(guarded_run, tmp_path):
    manifest = json.loads((guarded_run / "manifest.json").read_text())
    env_cfg = manifest["config"]["env"]
    assert env_cfg["twin"]["dwm"]["particles_per_turbine"] is None  # as `train` writes it
    run = windarena.FarmEnv.from_run(guarded_run)
    (tmp_path / "env.json").write_text(json.dumps(env_cfg))
    for config in [env_cfg, json.dumps(env_cfg), tmp_path / "env.json", run.config_toml]:
        assert windarena.FarmEnv(config).config_toml == run.config_toml
    a, b = windarena.FarmEnv(env_cfg, noise="procedural"), windarena.FarmEnv.from_run(
        guarded_run, noise="procedural")
    np.testing.assert_array_equal(a.reset(seed=2)[0], b.reset(seed=2)[0])
    # None is an optional key left unset, as null is in JSON; any other key, or an unknown
    # one, refuses it by name.
    seeded = windarena.FarmEnv.from_run(guarded_run, standard_inflow=1, inflow_seed=None)
    assert "inflow_seed" not in seeded.config_toml
    with pytest.raises(ValueError, match="episode_steps"):
        windarena.FarmEnv(env_cfg, episode_steps=None)
    with pytest.raises(ValueError, match="episode_step"):
        windarena.FarmEnv({"episode_step": None})
    with pytest.raises(ValueError, match="particles"):
        windarena.FarmEnv(**{"twin.dwm.particles_per_turbine": "many"})


def test_the_policy_interface_is_one_for_networks_and_the_plan(guarded_run):
    env = windarena.FarmEnv.from_run(guarded_run, episode_steps=5)
    obs, info = env.reset(seed=0)
    plan = windarena.Policy.from_run(guarded_run, "sensor-blind")
    stored = json.loads((guarded_run / "blind_plan.json").read_text())
    assert plan.plan == stored["targets"] and plan.name == "sensor-blind"
    net = windarena.Policy.from_run(guarded_run, "P0")
    assert net.plan is None and (net.observation_dim, net.action_dim) == (90, 2)
    np.testing.assert_array_equal(net.act(obs), windarena.Policy.load(guarded_run / "models" / "P0")(obs))
    for p in (plan, net):
        a = p.act(obs, info)
        assert a.shape == (2,) and a.dtype == np.float32
        action, state = p.predict(obs, info=info)
        np.testing.assert_array_equal(action, a)
        assert state is None
        np.testing.assert_array_equal(p.act(np.stack([obs, obs]), [info, info]), [a, a])
    # The plan turns toward its targets at the full rate from the actuators' yaw (zero now).
    np.testing.assert_array_equal(
        plan.act(obs, info), np.clip(np.asarray(stored["targets"]) / 2.0, -1, 1).astype(np.float32))
    with pytest.raises(ValueError, match="pass the step's info"):
        plan.act(obs)
    with pytest.raises(TypeError, match="no network"):
        plan.value(obs)


def test_bad_runs_and_controllers_are_value_errors_naming_them(guarded_run, tmp_path):
    empty = tmp_path / "not-a-run"
    empty.mkdir()
    for make in [lambda: windarena.FarmEnv.from_run(empty),
                 lambda: windarena.VecFarmEnv.from_run(empty, 2),
                 lambda: windarena.Policy.from_run(empty, "guarded"),
                 lambda: windarena.FarmEnv.from_run(tmp_path / "missing")]:
        with pytest.raises(ValueError, match="not-a-run|missing"):
            make()
    for name in ["P7", "A0", "PyWake", "best"]:
        with pytest.raises(ValueError, match=f"controller `{name}`"):
            windarena.Policy.from_run(guarded_run, name)
    unguarded = tmp_path / "unguarded"
    shutil.copytree(guarded_run, unguarded, ignore=shutil.ignore_patterns("guard.json"))
    with pytest.raises(ValueError, match="guard.json"):
        windarena.Policy.from_run(unguarded, "guarded")
