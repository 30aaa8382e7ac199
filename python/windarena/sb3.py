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


def import_ppo(model: Any, name: str = "sb3-ppo"):
    """A Stable-Baselines3 PPO policy as a :class:`windarena.Policy` (windarena's MLP, full speed).

    ``model`` is a ``stable_baselines3.PPO`` or the path of its ``.zip``. What can be imported is
    what windarena's network is: an ``MlpPolicy`` (``ActorCriticPolicy`` with a flatten features
    extractor and an ``MlpExtractor``) with tanh activations and separate actor and critic layers (SB3's since 1.8), a
    state-independent Gaussian (no gSDE, no squashing), Box observations (1-D) and Box actions.
    Its deterministic action is SB3's ``predict(deterministic=True)``: the mean clipped to the
    action box (``python/tests/test_sb3.py`` checks both to 1e-5). Anything else is a
    ``ValueError`` naming what cannot be imported.
    """
    import os

    import torch
    from gymnasium import spaces
    from stable_baselines3 import PPO
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.torch_layers import FlattenExtractor, MlpExtractor

    from ._native import Policy

    if isinstance(model, (str, os.PathLike)):
        path = os.fspath(model)
        try:
            model = PPO.load(path, device="cpu")
        except Exception as e:  # SB3 raises whatever the zip or pickle does
            raise ValueError(f"{path}: not a Stable-Baselines3 PPO model ({e})") from e
    policy = getattr(model, "policy", None)
    if not isinstance(policy, ActorCriticPolicy):
        raise ValueError(f"import_ppo: {type(policy).__name__} is not an actor-critic policy")
    for what, space in (("observation", policy.observation_space), ("action", policy.action_space)):
        if not isinstance(space, spaces.Box) or len(space.shape) != 1:
            raise ValueError(f"import_ppo: the {what} space {space} is not a 1-D Box")
    if getattr(policy, "use_sde", False) or policy.squash_output:
        raise ValueError("import_ppo: gSDE or squashed actions cannot be imported (windarena's policy is a plain Gaussian)")
    extractors = [policy.features_extractor, getattr(policy, "pi_features_extractor", None),
                  getattr(policy, "vf_features_extractor", None)]
    if not all(e is None or isinstance(e, FlattenExtractor) for e in extractors):
        raise ValueError(f"import_ppo: features extractor {type(policy.features_extractor).__name__} is not an MLP's")
    mlp = policy.mlp_extractor
    if not isinstance(mlp, MlpExtractor):
        raise ValueError(f"import_ppo: {type(mlp).__name__} is not an MlpExtractor")

    def layers(what, body, head):
        out = []
        mods = list(body)
        for k, m in enumerate(mods):
            if isinstance(m, torch.nn.Linear):
                after = type(mods[k + 1]).__name__ if k + 1 < len(mods) else "nothing"
                if after != "Tanh":
                    raise ValueError(
                        f"import_ppo: {what} layer {len(out)} is followed by {after}; windarena's MLP is tanh only"
                    )
                out.append(m)
            elif not isinstance(m, torch.nn.Tanh):
                raise ValueError(f"import_ppo: {what} has a {type(m).__name__}; windarena's MLP is linear layers with tanh")
        out.append(head)
        return [
            (np.ascontiguousarray(l.weight.detach().cpu().numpy(), np.float32),
             np.ascontiguousarray(l.bias.detach().cpu().numpy(), np.float32))
            for l in out
        ]

    actor = layers("the actor", mlp.policy_net, policy.action_net)
    critic = layers("the critic", mlp.value_net, policy.value_net)
    obs, act = policy.observation_space, policy.action_space
    return Policy.from_layers(
        actor, critic,
        policy.log_std.detach().cpu().numpy().astype(np.float32).tolist(),
        obs.low.astype(np.float32).tolist(), obs.high.astype(np.float32).tolist(),
        act.low.astype(np.float32).tolist(), act.high.astype(np.float32).tolist(),
        name,
    )
