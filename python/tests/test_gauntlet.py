"""The gauntlet from Python equals `windarena gauntlet`, and on Ray equals the local one."""

import shutil
import subprocess

import numpy as np
import pytest

import windarena


@pytest.fixture(scope="module")
def local(run_dir):
    return windarena.gauntlet(run_dir)


def test_gauntlet_shape_and_names(local):
    assert local.rows == ["P0", "P1", "PyWake", "sensor-blind", "Greedy"]
    assert local.cols == ["clean", "procedural", "A0"]
    assert local.gains.shape == (5, 3, 5)
    np.testing.assert_array_equal(local.gains[4], 0.0)  # Greedy is the baseline
    # The sensor-blind plan reads no sensor: the same gains in every environment.
    np.testing.assert_array_equal(local.gains[3], local.gains[3][[0, 0, 0]])
    assert local.mean[2, 0] > 0.3  # the PyWake expert gains in clean conditions


def test_gauntlet_equals_cli(cli, local, run_dir, tmp_path):
    # The CLI evaluates a copy of the run without the results `local` stored (it would reuse
    # them), so both sides compute the plan and the matrix.
    stored = ("gauntlet.json", "blind_plan.json", "inflow_plans.json")
    fresh = tmp_path / "run"
    shutil.copytree(run_dir, fresh, ignore=shutil.ignore_patterns(*stored))
    subprocess.run([cli, "gauntlet", str(fresh)], check=True, capture_output=True)
    assert (fresh / "gauntlet.json").is_file()
    assert (fresh / "gauntlet.csv").read_text() == local.to_csv()


def test_episode_gain_is_the_cell(local, run_dir):
    g = windarena._native.episode_gain(str(run_dir / "models" / "P0"), "procedural", 2)
    assert g == local.cell("P0", "procedural")[2]


def test_ray_gauntlet_equals_local_cell_by_cell(local, run_dir, ray_local):
    from windarena.distributed import ray_gauntlet

    remote = ray_gauntlet(run_dir)
    assert remote.rows == local.rows and remote.cols == local.cols
    np.testing.assert_array_equal(remote.gains, local.gains)
    assert remote.to_csv() == local.to_csv()
