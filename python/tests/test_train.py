"""Training from Python: `windarena.train` is `windarena train`; seed replicates on Ray are
bit-identical to local runs."""

import subprocess

import pytest

import windarena

TINY = dict(generations=1, steps=1024, n_envs=2, n_steps=256)


def _models(d):
    return {p.name: p.read_bytes() for p in sorted((d / "models").iterdir())}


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
    for name in py_models:
        if name.endswith(".safetensors"):
            assert py_models[name] == cli_models[name], name
    p = windarena.Policy.load(ps[0])
    assert (p.observation_dim, p.action_dim) == (88, 2)
    with pytest.raises(ValueError, match="method `chess`"):
        windarena.train(tmp_path / "x", method="chess", **TINY)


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
        for name in mine:
            if name.endswith(".safetensors"):
                assert remote[name] == mine[name], name
    # different seeds, different models
    assert _models(tmp_path / "ray" / "arms-race-seed0") != _models(tmp_path / "ray" / "arms-race-seed1")
