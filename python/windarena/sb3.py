"""Stable-Baselines3 adapter: :class:`windarena.VecFarmEnv` as an SB3 ``VecEnv``.

SB3 does not take Gymnasium vector environments; ``make_vec_env(windarena.FarmEnv, n)``
works but steps the copies one after another in Python. This adapter steps them in parallel
on Rust threads:

    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor
    from windarena.sb3 import SB3VecFarmEnv

    venv = VecMonitor(SB3VecFarmEnv(6, noise="procedural"))
    PPO("MlpPolicy", venv, n_steps=512).learn(250_000)

Episode ends follow SB3's conventions: ``dones`` is terminated or truncated, the finished
episode's last observation is ``infos[i]["terminal_observation"]`` and a time-limit end
sets ``infos[i]["TimeLimit.truncated"]`` (every farm episode ends so), so PPO bootstraps.
"""

from __future__ import annotations

from typing import Any, List, Optional

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from .vector import VecFarmEnv


class SB3VecFarmEnv(VecEnv):
    """``num_envs`` farm environments for SB3 (arguments as :class:`windarena.FarmEnv`)."""

    def __init__(self, num_envs: int, config: Any = None, **kwargs: Any):
        self.venv = VecFarmEnv(num_envs, config, **kwargs)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions: Optional[np.ndarray] = None

    def reset(self):
        """Reset every copy (with the seeds of ``seed()``, once); the observations."""
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        obs, _ = self.venv.reset(seed=seeds)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        """Remember the actions (the step happens in ``step_wait``)."""
        self._actions = actions

    def step_wait(self):
        """Step every copy in parallel: ``(obs, rewards, dones, infos)``."""
        obs, rew, term, trunc, info = self.venv.step(self._actions)
        dones = term | trunc
        infos: List[dict] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
        return obs, rew.astype(np.float32), dones, infos

    def close(self) -> None:
        """Nothing to release."""

    def get_attr(self, attr_name: str, indices=None) -> List[Any]:
        """An attribute of the vector, once per selected copy."""
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        """Set an attribute of the vector."""
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> List[Any]:
        """Not supported: the copies live in Rust."""
        raise NotImplementedError("SB3VecFarmEnv copies live in Rust; they have no Python methods")

    def env_is_wrapped(self, wrapper_class, indices=None) -> List[bool]:
        """No copy is wrapped."""
        return [False for _ in self._get_indices(indices)]
