"""windarena: wind-farm yaw control under (adversarial) sensor errors, on a Rust DWM simulator.

A thin Python skin over the Rust crates of the windarena repository:

- :class:`FarmEnv`: a ``gymnasium.Env``; the protagonist yaws the turbines, the sensors are
  clean, procedurally noisy (paper Table 1) or corrupted by a trained adversary.
- :class:`ArenaEnv`: a ``pettingzoo.ParallelEnv`` with agents ``protagonist`` and
  ``adversary`` (zero-sum, the adversary sees the truth), for Self-Play.
- :class:`VecFarmEnv`: ``n`` copies of :class:`FarmEnv` stepped in parallel on Rust threads
  (Gymnasium's vector API, same-step autoreset).
- :class:`Policy`: a checkpoint of ``windarena train`` as a deterministic callable;
  ``Policy.from_run(DIR, "guarded")`` is a run's deployed controller (a network or the
  sensor-blind plan) behind the same ``act(obs, info)``, and ``FarmEnv.from_run(DIR)`` the
  run's environment as its evaluation plays it.
- :func:`audit`: ``windarena audit CONTROLLER``'s robustness card as an :class:`AuditCard`;
- :func:`gauntlet`: ``windarena gauntlet DIR`` from Python; :func:`train`: ``windarena
  train``; :mod:`windarena.distributed` runs both on a Ray cluster with identical results.

Units: m, s, W; angles in degrees at this boundary (as in the TOML configuration and the CLI).
"""

from ._native import Policy, __version__, adversary_action_len, standard_inflows, train
from .audit import AuditCard, audit
from .envs import FarmEnv
from .gauntlet import Gauntlet, gauntlet
from .vector import VecFarmEnv

import gymnasium as _gym

#: The Gymnasium id: ``gymnasium.make("windarena/FarmEnv-v0", noise="procedural")``.
FARM_ENV_ID = "windarena/FarmEnv-v0"
if FARM_ENV_ID not in _gym.registry:
    _gym.register(id=FARM_ENV_ID, entry_point="windarena.envs:FarmEnv")

#: The five standard evaluation inflows ``(ws m/s, wd deg)`` (docs/decisions.md#evaluation).
STANDARD_INFLOWS = tuple(standard_inflows())

__all__ = [
    "ArenaEnv",
    "AuditCard",
    "FARM_ENV_ID",
    "FarmEnv",
    "Gauntlet",
    "Policy",
    "STANDARD_INFLOWS",
    "VecFarmEnv",
    "__version__",
    "adversary_action_len",
    "audit",
    "gauntlet",
    "train",
]


def __getattr__(name):
    # ArenaEnv needs pettingzoo, an optional dependency: import it only when asked for.
    if name == "ArenaEnv":
        from .arena import ArenaEnv

        return ArenaEnv
    raise AttributeError(f"module 'windarena' has no attribute {name!r}")
