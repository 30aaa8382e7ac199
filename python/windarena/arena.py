"""``windarena.ArenaEnv``: the protagonist/adversary game as a ``pettingzoo.ParallelEnv``."""

from __future__ import annotations

import os
from typing import Any, Optional, Union

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import _native

PROTAGONIST = "protagonist"
ADVERSARY = "adversary"


class ArenaEnv(ParallelEnv):
    """Both players of the paper's game, moving simultaneously (Self-Play).

    - ``protagonist``: observes the *sensed* observation (88 values for 2 turbines), acts
      with one yaw action in [-1, 1] per turbine, is rewarded r (the power gain over the
      zero-yaw baseline, as in :class:`windarena.FarmEnv`).
    - ``adversary``: observes the *clean* (true) observation, acts with one error change in
      [-1, 1] per turbine and signal (ws, wd, yaw, power; 8 for 2 turbines), each moving
      that sensor's error by at most 0.1 b per step within +-b (paper Table 1), and is
      rewarded -r (zero-sum).

    The errors start at zero each episode, so the reset observations of both agents are
    equal. A step advances the farms with the protagonist's action, then moves the errors
    with the adversary's and senses the next reading with them: the adversary's move reaches
    the protagonist one reading later (inherent to simultaneous moves; the sequential game
    is what ``windarena train`` uses for Arms Race). Episodes are truncated after
    ``episode_steps`` (200) steps, for both agents at once.

    Args: ``config``, ``layout``, ``turbine`` and ``**overrides`` as for
    :class:`windarena.FarmEnv`. ``reset`` accepts and ignores ``options``.
    """

    metadata = {"name": "windarena_arena_v0", "render_modes": [], "is_parallelizable": True}

    def __init__(self, config: Any = None, *, layout: Any = None, turbine: Any = None, **overrides: Any):
        self._wrap(_native.ArenaEnv(config, overrides, layout, turbine))

    @classmethod
    def from_run(
        cls,
        run_dir: Union[str, os.PathLike],
        *,
        standard_inflow: Optional[int] = None,
        **overrides: Any,
    ) -> "ArenaEnv":
        """The game of a run directory as its evaluation plays it (its turbine, layout and
        settings, the adversary's bounds and threat model among them), with ``overrides``;
        ``standard_inflow`` as for :meth:`windarena.FarmEnv.from_run`. A directory that is no
        run is a ``ValueError`` naming it."""
        env = cls.__new__(cls)
        env._wrap(
            _native.ArenaEnv(None, overrides, None, None, os.fspath(run_dir), standard_inflow)
        )
        return env

    def _wrap(self, game):
        self._game = game
        self.render_mode = None
        self.possible_agents = [PROTAGONIST, ADVERSARY]
        self.agents = []
        n_obs = self._game.observation_len
        self._observation_spaces = {
            a: spaces.Box(-1.0, 1.0, shape=(n_obs,), dtype=np.float32)
            for a in self.possible_agents
        }
        self._action_spaces = {
            PROTAGONIST: spaces.Box(
                -1.0, 1.0, shape=(self._game.protagonist_action_len,), dtype=np.float32
            ),
            ADVERSARY: spaces.Box(
                -1.0, 1.0, shape=(self._game.adversary_action_len,), dtype=np.float32
            ),
        }

    def observation_space(self, agent: str) -> spaces.Box:
        """The observation space of ``agent`` (the same object on every call)."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        """The action space of ``agent`` (the same object on every call)."""
        return self._action_spaces[agent]

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        """Start an episode: ``(observations, infos)`` keyed by agent."""
        if seed is not None:
            for i, a in enumerate(self.possible_agents):
                self._action_spaces[a].seed(seed + i)
        p, a, info = self._game.reset(seed)
        self.agents = list(self.possible_agents)
        return {PROTAGONIST: p, ADVERSARY: a}, {PROTAGONIST: info, ADVERSARY: dict(info)}

    def step(self, actions: dict):
        """Both players act: ``(observations, rewards, terminations, truncations, infos)``."""
        if not self.agents:
            raise RuntimeError("step called after the episode ended: call reset")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ValueError(f"ArenaEnv.step needs an action for every agent, missing {missing}")
        p = np.asarray(actions[PROTAGONIST], dtype=np.float32).reshape(-1)
        a = np.asarray(actions[ADVERSARY], dtype=np.float32).reshape(-1)
        po, ao, r, truncated, info = self._game.step(p, a)
        obs = {PROTAGONIST: po, ADVERSARY: ao}
        rewards = {PROTAGONIST: r, ADVERSARY: -r}
        terminations = {PROTAGONIST: False, ADVERSARY: False}
        truncations = {PROTAGONIST: truncated, ADVERSARY: truncated}
        infos = {PROTAGONIST: info, ADVERSARY: dict(info)}
        if truncated:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def render(self):
        """No rendering (use :class:`windarena.FarmEnv` with ``render_mode="rgb_array"``)."""
        return None

    def close(self):
        """Nothing to release."""
