"""``windarena.FarmEnv``: the farm-control environment as a ``gymnasium.Env``."""

from __future__ import annotations

import os
from typing import Any, Optional, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native

#: Column order of the per-turbine reading arrays in the info dict.
READING_COLUMNS = ("ws", "wd", "yaw", "power")


class FarmEnv(gym.Env):
    """Yaw control of a wind farm simulated with the Dynamic Wake Meandering model.

    The protagonist's action is one value in [-1, 1] per turbine: the turbine turns by
    2a degrees over the 10 s agent step. The observation (88 float32 values for 2 turbines)
    holds per turbine the sensed wind speed, wind direction, yaw and power, each as the
    current and 10 previous agent-step means, scaled to [-1, 1]. The reward is the power gain
    over a zero-yaw baseline farm in the same inflow, mean over the last 10 agent steps:
    r = mean(P_farm) / mean(P_baseline) - 1. Episodes are truncated after ``episode_steps``
    (200) steps and never terminated. All defaults are the paper's
    (docs/decisions.md#the-defaults-the-paper-as-intended).

    Args:
        config: ``None`` (the paper's defaults), a dict, TOML or JSON text, or the path of a
            TOML or JSON file with the keys of ``crates/env/config/paper.toml``. Whatever the
            project writes reads back as it is: a manifest's ``config["env"]`` (its ``null``,
            Python's ``None``, is an optional key left unset), :attr:`config_toml`.
        noise: ``"clean"``, ``"procedural"`` (paper Table 1 noise), or the checkpoint path
            of a trained adversary (e.g. ``"runs/ar/models/A0"``), which moves the sensor
            errors from the true observation of every step.
        layout: ``"paper"`` (two turbines 7 D apart), ``"NXxNY"`` (a 7 D x 5 D grid), a CSV
            path with columns ``x,y`` (m), or a list of ``(x, y)`` positions in metres.
        turbine: ``None`` (Vestas V80) or a turbine TOML/CSV file.
        render_mode: ``None`` or ``"rgb_array"`` (the hub-height flow field of the farm).
        **overrides: configuration keys set on top of ``config``, as in the TOML: top-level
            (``episode_steps=50``), nested dicts (``inflow={"ws": [6.5, 6.5]}``) or dotted
            (``**{"inflow.wd": [270, 270]}``).

    Raises:
        ValueError: a bad configuration, with the Rust message naming the key.

    The info dict of ``reset`` and ``step`` has: ``step`` (actions taken), ``time_s``,
    ``ws``/``wd`` (the episode's inflow, m/s and degrees), ``wd_frame`` (the simulator's frame
    direction now: ``wd`` unless the wind turns, ``inflow.wd_series``), ``truth``, ``sensed`` and
    ``errors`` ((n, 4) arrays of agent-step readings, columns :data:`READING_COLUMNS`: m/s,
    degrees, degrees, W; errors = sensed - truth), ``last`` (the true ws, wd, yaw, power at
    the last 5 s DWM step, (n, 4)), ``own_yaw`` (degrees per turbine where its own commands
    have turned it: the misalignment in the wind frame, the heading change in the ground
    frame, never the true wind), ``yaw_frame`` (``"wind"``, or ``"ground"`` when the wind turns
    under fixed nacelles), ``base_power`` and ``base_power_last`` (the baseline
    farm's turbines, W), ``farm_power`` and ``base_farm_power`` (agent-step means, W),
    ``reward``, ``clean_obs`` (the true observation, what an adversary sees) and
    ``error_model``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        config: Any = None,
        *,
        noise: Any = "clean",
        layout: Any = None,
        turbine: Any = None,
        render_mode: Optional[str] = None,
        **overrides: Any,
    ):
        self._check_render_mode(render_mode)
        self._wrap(
            _native.FarmEnv(config, overrides, noise, layout, turbine, render_mode == "rgb_array"),
            render_mode,
        )

    @classmethod
    def from_run(
        cls,
        run_dir: Union[str, os.PathLike],
        *,
        noise: Any = "clean",
        standard_inflow: Optional[int] = None,
        render_mode: Optional[str] = None,
        **overrides: Any,
    ) -> "FarmEnv":
        """The environment of a run directory (``windarena train --out DIR``) as its
        evaluation uses it: the turbine, layout and environment settings its manifest records
        (threat model, observation options, turbulence, ...), with ``overrides`` checked as
        any configuration key.

        Args:
            run_dir: the run directory.
            noise: as for :class:`FarmEnv`, or one of the run's adversaries by name (``"A0"``).
            standard_inflow: ``k`` for the gauntlet's episode at evaluation case ``k``
                exactly: ``windarena.STANDARD_INFLOWS[k]`` (or, for a run trained in a
                turning wind, case ``k`` of the 25 of the held-out turning set, as the run's
                gauntlet columns name them), its turbulence realisation and the noise seed
                ``k`` (``reset(seed=k)`` replays it; other seeds are other noise draws in the
                same wind). ``None``: the run's training inflows.

        Raises:
            ValueError: ``run_dir`` is no run directory (the message names it), or a bad
            override.
        """
        cls._check_render_mode(render_mode)
        env = cls.__new__(cls)
        env._wrap(
            _native.FarmEnv(
                None, overrides, noise, None, None, render_mode == "rgb_array",
                os.fspath(run_dir), standard_inflow,
            ),
            render_mode,
        )
        return env

    @classmethod
    def _check_render_mode(cls, render_mode):
        if render_mode is not None and render_mode not in cls.metadata["render_modes"]:
            raise ValueError(
                f"render_mode {render_mode!r} is not supported; use None or 'rgb_array'"
            )

    def _wrap(self, native, render_mode):
        self.render_mode = render_mode
        self._env = native
        self.observation_space = spaces.Box(
            -1.0, 1.0, shape=(self._env.observation_len,), dtype=np.float32
        )
        self.action_space = spaces.Box(
            -1.0, 1.0, shape=(self._env.action_len,), dtype=np.float32
        )

    @property
    def n_turbines(self) -> int:
        """Number of turbines (the action dimension)."""
        return self._env.action_len

    @property
    def max_yaw_change_deg(self) -> float:
        """Yaw change of a full action a = +-1 over one agent step (degrees; paper 2)."""
        return self._env.max_yaw_change_deg

    @property
    def config_toml(self) -> str:
        """The resolved configuration (defaults filled in) as TOML."""
        return self._env.config_toml

    @property
    def positions(self) -> np.ndarray:
        """Ground-frame turbine positions, (n, 2) in metres."""
        return self._env.positions

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Start an episode: spin-up and warm-up, then the first observation.

        ``seed`` reseeds every random stream (inflow draw, sensor noise); without it the
        streams continue. No options are defined.
        """
        super().reset(seed=seed)
        if options:
            raise ValueError(f"FarmEnv.reset takes no options, got {sorted(options)}")
        return self._env.reset(seed)

    def step(self, action):
        """One agent step (10 s): ``(obs, reward, terminated, truncated, info)``."""
        a = np.asarray(action, dtype=np.float32)
        if a.ndim != 1:
            a = a.reshape(-1)
        return self._env.step(a)

    def expert_action(self, kind: str = "pywake") -> np.ndarray:
        """The action an expert would take now, from the latest step's information.

        ``"pywake"``: the PyWake-style expert (steady-state wake model and serial-refine yaw
        optimiser, re-optimised every step from the *sensed* free-stream ws and wd, set-points
        tracked at the full yaw rate), as ``windarena simulate --agent pywake`` and the
        gauntlet's PyWake row; ``"greedy"``: aligned with the wind (the baseline). A new
        expert starts at every reset.
        """
        return self._env.expert_action(kind)

    def render(self):
        """The hub-height flow field of the controlled farm, an RGB array (H, W, 3)."""
        if self.render_mode != "rgb_array":
            return None
        return self._env.flow_rgb()
