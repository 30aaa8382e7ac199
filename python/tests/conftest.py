"""Shared fixtures: the `windarena` CLI (for comparisons with the Rust side), a small run
directory of untrained models (for policies and gauntlets) and a tiny guarded run trained by
the CLI (for `from_run`)."""

import os
import pathlib
import shutil
import subprocess

import pytest

import windarena

REPO = pathlib.Path(__file__).resolve().parents[2]


def _find_cli():
    candidates = [os.environ.get("WINDARENA_BIN")]
    if os.environ.get("CARGO_TARGET_DIR"):
        candidates.append(os.path.join(os.environ["CARGO_TARGET_DIR"], "release", "windarena"))
    candidates += [str(REPO / "target" / "release" / "windarena"), shutil.which("windarena")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


@pytest.fixture(scope="session")
def cli():
    """Path of the `windarena` binary; skips (or fails with WINDARENA_REQUIRE_CLI=1) without it."""
    path = _find_cli()
    if path is None:
        if os.environ.get("WINDARENA_REQUIRE_CLI") == "1":
            pytest.fail("the windarena binary was not found (set WINDARENA_BIN)")
        pytest.skip("the windarena binary was not found (cargo build --release; or set WINDARENA_BIN)")
    return path


@pytest.fixture(scope="session")
def run_dir(tmp_path_factory):
    """A run directory laid out as `windarena train` writes it: models P0, A0, P1 (untrained,
    seeded), enough for a 4 x 3 gauntlet."""
    d = tmp_path_factory.mktemp("run")
    (d / "models").mkdir()
    n_obs = 88
    windarena.Policy.random(n_obs, 2, seed=1).save(d / "models" / "P0")
    windarena.Policy.random(n_obs, windarena.adversary_action_len(2), seed=2).save(d / "models" / "A0")
    windarena.Policy.random(n_obs, 2, seed=3).save(d / "models" / "P1")
    return d


@pytest.fixture(scope="session")
def guarded_run(cli, tmp_path_factory):
    """A run trained by the CLI as the README's headline table is, on a tiny budget: Arms Race,
    one generation of 1024 steps, `--robust-observation --guard` (so `guard.json` and
    `blind_plan.json` are there), then `windarena gauntlet` on it (`gauntlet.json`)."""
    d = tmp_path_factory.mktemp("guarded") / "run"
    subprocess.run(
        [cli, "train", "--method", "arms-race", "--generations", "1", "--steps", "1024",
         "--seed", "4", "--n-envs", "2", "--n-steps", "256", "--robust-observation", "--guard",
         "--out", str(d)],
        check=True, capture_output=True,
    )
    subprocess.run([cli, "gauntlet", str(d)], check=True, capture_output=True)
    return d


@pytest.fixture(scope="session")
def ray_local():
    """A local Ray instance on loopback, started and ended by this test session
    (ray.shutdown stops the processes ray.init started); skips without Ray."""
    ray = pytest.importorskip("ray")
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(_node_ip_address="127.0.0.1", num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()
