"""Gauntlets and seed replicates on a Ray cluster.

:func:`ray_gauntlet`: every (protagonist, environment, inflow) episode of a gauntlet is one
task. :func:`ray_train`: every training run (one method, one seed) is one task.

The episodes of a gauntlet are independent and deterministic (fixed inflows, noise seed k
for inflow k, deterministic actions), so spreading them over machines gives exactly the
local matrix, cell by cell. The models are shipped with the tasks (read once by the driver,
put in Ray's object store), so workers need the ``windarena`` package but not the run
directory.

    import ray, windarena.distributed as wd
    ray.init(address="auto")               # or ray.init() for a local instance
    g = wd.ray_gauntlet("runs/ar")         # == windarena.gauntlet("runs/ar")
    dirs = wd.ray_train("runs/seeds", seeds=range(4))   # == windarena.train per seed

Training runs are deterministic given their seed (whatever the thread count), so a run
trained on a worker is bit-identical to the same run trained locally.
"""

from __future__ import annotations

import hashlib
import math
import os
import shutil
import tempfile
from typing import Dict, Iterable, List, Optional, Tuple, Union

import numpy as np

from . import _native
from .gauntlet import Gauntlet

_BUILTIN = {"pywake", "greedy", "clean", "procedural"}

# Per worker process: model digest -> checkpoint stem materialised in a temp directory.
_MATERIALISED: Dict[str, str] = {}


def _read_model(stem: str) -> Tuple[bytes, bytes]:
    with open(stem + ".json", "rb") as f:
        js = f.read()
    with open(stem + ".safetensors", "rb") as f:
        st = f.read()
    return js, st


def _materialise(name: str, files: Tuple[bytes, bytes]) -> str:
    """Write a shipped model into this worker's temp directory once; its stem."""
    digest = hashlib.sha256(files[0] + files[1]).hexdigest()[:16]
    stem = _MATERIALISED.get(digest)
    if stem is None:
        d = tempfile.mkdtemp(prefix=f"windarena-{digest}-")
        stem = os.path.join(d, name)
        with open(stem + ".json", "wb") as f:
            f.write(files[0])
        with open(stem + ".safetensors", "wb") as f:
            f.write(files[1])
        _MATERIALISED[digest] = stem
    return stem


def _episode(
    agent: Tuple[str, object], opponent: Tuple[str, object], k: int, layout, turbine: str, env: str
) -> float:
    """One gauntlet episode on the run's farm: ``layout`` (``[(x, y)]``), ``turbine`` (its
    TOML text) and ``env`` (its environment settings, JSON); a player is ``(spec, None)`` or
    ``(name, model files)``."""
    specs = []
    for name, files in (agent, opponent):
        specs.append(name if files is None else _materialise(name, files))
    return _native.episode_gain(specs[0], specs[1], k, layout, turbine, env)


def ray_gauntlet(
    run_dir: Union[str, os.PathLike],
    *,
    address: Optional[str] = None,
    num_cpus_per_task: float = 1.0,
) -> Gauntlet:
    """The gauntlet of ``run_dir`` computed on Ray, equal cell by cell to :func:`windarena.gauntlet`.

    Uses the Ray connection of this process if there is one; otherwise ``ray.init(address)``
    (``None`` starts a local instance, ``"auto"`` joins a running cluster). The file names
    in the plan refer to the driver's disk; models travel through the object store.
    """
    import ray

    if not ray.is_initialized():
        ray.init(address=address)
    rows, cols = _native.gauntlet_plan(os.fspath(run_dir))
    layout = _native.run_layout(os.fspath(run_dir))
    turbine = _native.run_turbine(os.fspath(run_dir))
    env = _native.run_env(os.fspath(run_dir))
    cases = _native.run_case_columns(os.fspath(run_dir))

    def player(name: str, spec: str):
        if spec in _BUILTIN or spec.startswith("blind:"):
            return (spec, None)
        return (name, _read_model(spec))

    agents = [ray.put(player(n, s)) for n, s in rows]
    opponents = [ray.put(player(n, s)) for n, s in cols]
    task = ray.remote(num_cpus=num_cpus_per_task)(_episode)
    refs = {
        (r, c, k): task.remote(agents[r], opponents[c], k, layout, turbine, env)
        for r in range(len(rows))
        for c in range(len(cols))
        for k in range(len(cases))
    }
    values = ray.get(list(refs.values()))
    gains = np.zeros((len(rows), len(cols), len(cases)))
    for (r, c, k), g in zip(refs, values):
        gains[r, c, k] = g
    return Gauntlet([n for n, _ in rows], [n for n, _ in cols], gains, list(cases))


def _train_task(
    method: str, seed: int, generations: int, steps: int, n_envs: int, n_steps: int, sa_ppo_kappa: float
) -> Dict[str, bytes]:
    """One training run in a worker's temp directory; every file of the run directory."""
    d = tempfile.mkdtemp(prefix="windarena-train-")
    try:
        _native.train(d, method, generations, steps, seed, n_envs, n_steps, sa_ppo_kappa=sa_ppo_kappa)
        files = {}
        for root, _, names in os.walk(d):
            for n in names:
                p = os.path.join(root, n)
                with open(p, "rb") as f:
                    files[os.path.relpath(p, d)] = f.read()
        return files
    finally:
        shutil.rmtree(d, ignore_errors=True)


def ray_train(
    out: Union[str, os.PathLike],
    *,
    method: str = "arms-race",
    seeds: Iterable[int] = (0,),
    generations: int = 10,
    steps: int = 250_000,
    n_envs: int = 6,
    n_steps: int = 512,
    num_cpus_per_task: float = 2.0,
    address: Optional[str] = None,
    sa_ppo_kappa: float = 0.0,
) -> List[str]:
    """Seed replicates of one method on Ray: run ``out/<method>-seed<s>`` for each seed
    (``out/<method>+sa-ppo-seed<s>`` with SA-PPO's regulariser, ``sa_ppo_kappa`` > 0, on every
    protagonist, as ``windarena.train``'s).

    Each run is one task (``windarena.train`` on a worker, which uses ``num_cpus_per_task``
    cores); its files come back through the object store and are written under ``out``.
    Returns the run directories, ready for :func:`ray_gauntlet` or ``windarena gauntlet``.
    """
    if not (math.isfinite(sa_ppo_kappa) and sa_ppo_kappa >= 0.0):
        raise ValueError(f"sa_ppo_kappa must be finite and >= 0, got {sa_ppo_kappa}")
    import ray

    if not ray.is_initialized():
        ray.init(address=address)
    seeds = [int(s) for s in seeds]
    task = ray.remote(num_cpus=num_cpus_per_task)(_train_task)
    refs = [task.remote(method, s, generations, steps, n_envs, n_steps, sa_ppo_kappa) for s in seeds]
    name = f"{method}+sa-ppo" if sa_ppo_kappa > 0.0 else method
    dirs = []
    for s, files in zip(seeds, ray.get(refs)):
        d = os.path.join(os.fspath(out), f"{name}-seed{s}")
        for rel, data in files.items():
            p = os.path.join(d, rel)
            os.makedirs(os.path.dirname(p), exist_ok=True)
            with open(p, "wb") as f:
                f.write(data)
        dirs.append(d)
    return dirs
