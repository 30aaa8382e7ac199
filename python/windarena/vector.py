"""``windarena.VecFarmEnv``: n farm environments stepped in parallel on Rust threads."""

from __future__ import annotations

import os
from typing import Any, Optional, Sequence, Union

import numpy as np
from gymnasium import spaces
from gymnasium.vector import VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native

try:  # Gymnasium >= 1.1
    from gymnasium.vector import AutoresetMode

    _SAME_STEP = AutoresetMode.SAME_STEP
except ImportError:  # pragma: no cover
    _SAME_STEP = "SameStep"


class VecFarmEnv(VectorEnv):
    """``num_envs`` copies of :class:`windarena.FarmEnv`, stepped in parallel in Rust.

    Gymnasium's vector API with same-step autoreset: a copy whose episode ends is reset
    within the same ``step``; its last observation is ``info["final_obs"][i]`` (with the mask
    ``info["_final_obs"]``), and the returned observation is the new episode's first. The
    info holds per-copy arrays ``step``, ``ws``, ``wd``, ``farm_power``, ``base_farm_power``
    (of the finished episode for copies that ended one).

    ``reset(seed=s)`` seeds copy k with ``s + k`` (a list gives one seed per copy); without a
    seed every copy's streams continue. Arguments as for :class:`windarena.FarmEnv`.
    """

    metadata = {"autoreset_mode": _SAME_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int,
        config: Any = None,
        *,
        noise: Any = "clean",
        layout: Any = None,
        turbine: Any = None,
        **overrides: Any,
    ):
        self._wrap(_native.VecFarmEnv(num_envs, config, overrides, noise, layout, turbine))

    @classmethod
    def from_run(
        cls,
        run_dir: Union[str, os.PathLike],
        num_envs: int,
        *,
        noise: Any = "clean",
        standard_inflow: Optional[int] = None,
        **overrides: Any,
    ) -> "VecFarmEnv":
        """``num_envs`` copies of :meth:`windarena.FarmEnv.from_run` (same arguments)."""
        env = cls.__new__(cls)
        env._wrap(
            _native.VecFarmEnv(
                num_envs, None, overrides, noise, None, None, os.fspath(run_dir), standard_inflow
            )
        )
        return env

    def _wrap(self, envs):
        self._envs = envs
        num_envs = envs.num_envs
        self.num_envs = num_envs
        self.render_mode = None
        self.single_observation_space = spaces.Box(
            -1.0, 1.0, shape=(self._envs.observation_len,), dtype=np.float32
        )
        self.single_action_space = spaces.Box(
            -1.0, 1.0, shape=(self._envs.action_len,), dtype=np.float32
        )
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

    def reset(
        self,
        *,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
        options: Optional[dict] = None,
    ):
        """Reset every copy: ``(obs (n, obs_len), info)``."""
        if seed is None:
            seeds = None
        elif isinstance(seed, (int, np.integer)):
            self._np_random, self._np_random_seed = np.random.default_rng(int(seed)), int(seed)
            seeds = [int(seed) + k for k in range(self.num_envs)]
        else:
            seeds = [None if s is None else int(s) for s in seed]
        if options:
            raise ValueError(f"VecFarmEnv.reset takes no options, got {sorted(options)}")
        return self._envs.reset(seeds), {}

    def step(self, actions):
        """Step every copy: ``(obs, rewards, terminations, truncations, info)``."""
        a = np.ascontiguousarray(actions, dtype=np.float32).reshape(
            self.num_envs, self._envs.action_len
        )
        obs, rew, term, trunc, final_obs, info = self._envs.step(a)
        done = term | trunc
        if done.any():
            fo = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(done):
                fo[i] = final_obs[i]
            info["final_obs"] = fo
            info["_final_obs"] = done
        return obs, rew, term, trunc, info

    def close_extras(self, **kwargs):
        """Nothing to release."""
