"""Training from Python: `windarena.train` is `windarena train`; seed replicates on Ray are
bit-identical to local runs."""

import pathlib
import subprocess

import pytest

import windarena

TINY = dict(generations=1, steps=1024, n_envs=2, n_steps=256)


def _models(d):
    return {p.name: p.read_bytes() for p in sorted((d / "models").iterdir())}


def _assert_same_weights(a, b, names):
    """Runs `a` and `b` (from `_models`) hold exactly the weight files `names`, bit for bit."""
    for m in (a, b):
        assert sorted(n for n in m if n.endswith(".safetensors")) == sorted(names)
    for name in names:
        assert a[name] == b[name], name


def test_train_writes_the_models_of_the_cli(cli, tmp_path):
    ps, advs = windarena.train(tmp_path / "py", method="arms-race", seed=4, **TINY)
    assert [p.rsplit("/", 1)[1] for p in ps + advs] == ["P0", "A0"]
    subprocess.run(
        [cli, "train", "--method", "arms-race", "--generations", "1", "--steps", "1024",
         "--seed", "4", "--n-envs", "2", "--n-steps", "256", "--out", str(tmp_path / "cli")],
        check=True, capture_output=True,
    )
    py_models, cli_models = _models(tmp_path / "py"), _models(tmp_path / "cli")
    assert set(py_models) == set(cli_models)
    _assert_same_weights(py_models, cli_models, ["P0.safetensors", "A0.safetensors"])
    p = windarena.Policy.load(ps[0])
    assert (p.observation_dim, p.action_dim) == (88, 2)
    with pytest.raises(ValueError, match="method `chess`"):
        windarena.train(tmp_path / "x", method="chess", **TINY)


def test_sa_ppo_from_python_is_the_cli_flag(cli, tmp_path):
    windarena.train(tmp_path / "py", method="arms-race", seed=4, sa_ppo_kappa=0.5, **TINY)
    subprocess.run(
        [cli, "train", "--method", "arms-race", "--generations", "1", "--steps", "1024",
         "--seed", "4", "--n-envs", "2", "--n-steps", "256", "--sa-ppo-kappa", "0.5",
         "--out", str(tmp_path / "cli")],
        check=True, capture_output=True,
    )
    _assert_same_weights(_models(tmp_path / "py"), _models(tmp_path / "cli"),
                         ["P0.safetensors", "A0.safetensors"])
    with pytest.raises(ValueError, match="sa_ppo_kappa"):
        windarena.train(tmp_path / "x", sa_ppo_kappa=-1.0, **TINY)


def test_memory_from_python_is_the_cli_flag(cli, tmp_path):
    windarena.train(tmp_path / "py", method="arms-race", seed=4, recurrent=True, **TINY)
    subprocess.run(
        [cli, "train", "--method", "arms-race", "--generations", "1", "--steps", "1024",
         "--seed", "4", "--n-envs", "2", "--n-steps", "256", "--recurrent",
         "--out", str(tmp_path / "cli")],
        check=True, capture_output=True,
    )
    _assert_same_weights(_models(tmp_path / "py"), _models(tmp_path / "cli"),
                         ["P0.safetensors", "A0.safetensors"])
    # windarena.Policy has no episode to reset a memory at: the file is refused by name.
    with pytest.raises(ValueError, match="P0.*recurrent"):
        windarena.Policy.load(tmp_path / "py" / "models" / "P0")
    with pytest.raises(ValueError, match="sa_ppo_kappa"):
        windarena.train(tmp_path / "x", recurrent=True, sa_ppo_kappa=0.5, **TINY)
    with pytest.raises(ValueError, match="recurrent"):
        windarena.train(tmp_path / "y", recurrent=True, generations=1, steps=1024, n_envs=2, n_steps=200)
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()


def test_ray_seed_replicates_equal_local_runs(tmp_path, ray_local):
    from windarena.distributed import ray_train

    dirs = ray_train(tmp_path / "ray", method="arms-race", seeds=[0, 1], num_cpus_per_task=1, **TINY)
    assert [d.rsplit("/", 1)[1] for d in dirs] == ["arms-race-seed0", "arms-race-seed1"]
    for seed, d in zip([0, 1], dirs):
        local = tmp_path / f"local{seed}"
        windarena.train(local, method="arms-race", seed=seed, **TINY)
        remote = _models(tmp_path / "ray" / f"arms-race-seed{seed}")
        mine = _models(local)
        assert set(remote) == set(mine) and len(mine) == 4
        _assert_same_weights(remote, mine, ["P0.safetensors", "A0.safetensors"])
    # different seeds, different models
    assert _models(tmp_path / "ray" / "arms-race-seed0") != _models(tmp_path / "ray" / "arms-race-seed1")
    # SA-PPO's regulariser reaches the workers: the CLI's weights under its run name.
    [d] = ray_train(tmp_path / "ray", method="arms-race", seeds=[0], num_cpus_per_task=1, sa_ppo_kappa=0.5, **TINY)
    assert d.rsplit("/", 1)[1] == "arms-race+sa-ppo-seed0"
    windarena.train(tmp_path / "local-sa", method="arms-race", seed=0, sa_ppo_kappa=0.5, **TINY)
    _assert_same_weights(_models(pathlib.Path(d)), _models(tmp_path / "local-sa"), ["P0.safetensors", "A0.safetensors"])
    assert _models(pathlib.Path(d))["P0.safetensors"] != _models(tmp_path / "ray" / "arms-race-seed0")["P0.safetensors"]
    with pytest.raises(ValueError, match="sa_ppo_kappa"):
        ray_train(tmp_path / "ray", seeds=[0], sa_ppo_kappa=-1.0, **TINY)


TOY = """
name = "Toy100"
diameter_m = 100.0
hub_height_m = 90.0
ws_m_s = [3.0, 4.0, 6.0, 8.0, 10.0, 12.0, 25.0]
power_w = [0.0, 120000.0, 600000.0, 1400000.0, 2500000.0, 3000000.0, 3000000.0]
ct = [0.85, 0.84, 0.82, 0.80, 0.75, 0.60, 0.08]
"""


def test_a_run_on_a_custom_turbine_is_evaluated_on_it(cli, tmp_path):
    toy = tmp_path / "toy.toml"
    toy.write_text(TOY)
    ps, _ = windarena.train(tmp_path / "py", method="arms-race", seed=5, turbine=toy, **TINY)
    subprocess.run(
        [cli, "train", "--method", "arms-race", "--generations", "1", "--steps", "1024",
         "--seed", "5", "--n-envs", "2", "--n-steps", "256", "--turbine", str(toy),
         "--out", str(tmp_path / "cli")],
        check=True, capture_output=True,
    )
    _assert_same_weights(_models(tmp_path / "py"), _models(tmp_path / "cli"), ["P0.safetensors", "A0.safetensors"])
    run = str(tmp_path / "py")
    layout, turbine = windarena._native.run_layout(run), windarena._native.run_turbine(run)
    assert layout == [(0.0, 0.0), (700.0, 0.0)]  # the paper's 7 D, of a 100 m rotor
    assert 'name = "Toy100"' in turbine
    g = windarena.gauntlet(run)
    for agent in ["pywake", ps[0]]:
        row = "PyWake" if agent == "pywake" else "P0"
        cell = windarena._native.episode_gain(agent, "clean", 2, layout, turbine)
        assert cell == g.cell(row, "clean")[2]
        assert cell != windarena._native.episode_gain(agent, "clean", 2)  # not the V80 farm
    with pytest.raises(ValueError, match="manifest.json"):
        (tmp_path / "cli" / "manifest.json").write_text("{ not json")
        windarena.gauntlet(tmp_path / "cli")
