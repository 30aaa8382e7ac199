"""The audit from Python: the robustness card of one controller (docs/decisions.md#the-audit)."""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from typing import List, Optional, Union

import numpy as np

from . import _native


@dataclass
class Line:
    """One result of the card: mean gain G over the evaluation cases and its standard error."""

    name: str
    mean: float
    se: float


@dataclass
class Reference:
    """A controller played for scale (no best response is trained against it)."""

    name: str
    clean: float
    worst_case: float


@dataclass
class AuditCard:
    """``windarena audit``'s card (``audit.json``, schema 2); gains are fractions (0.25 = +25 %).

    ``worst_case_found`` is the minimum over clean, ``procedural_expected``, ``scripted``,
    ``white_box`` (the white-box attacks ``mad`` and ``critic`` on the controller's network;
    empty for a controller without one, such as a callable), ``zoo`` (a run's most formidable adversary) and ``best_responses``; ``floor`` is the game's
    sensor-blind plan, ``ceiling`` the best clean gain known (``ceiling_by``); ``position`` is
    (worst case found - floor) / (ceiling - floor). ``out`` is where its files went.
    """

    schema: int
    controller: str
    name: str
    world: str
    cases: str
    errors_start: str
    clean: Line
    procedural_draws: List[float]
    procedural_expected: float
    procedural_p10: float
    scripted: List[Line]
    zoo: List[Line]
    best_responses: List[Line]
    best_response_steps: int
    worst_case_found: float
    worst_case_by: str
    floor: float
    ceiling: float
    ceiling_by: str
    position: float
    references: List[Reference] = field(default_factory=list)
    white_box: List[Line] = field(default_factory=list)
    out: Optional[str] = None

    @classmethod
    def from_json(cls, text: str, out: Optional[str] = None) -> "AuditCard":
        """The card from ``audit.json``'s text."""
        d = json.loads(text)
        lines = lambda k: [Line(**x) for x in d[k]]  # noqa: E731
        return cls(
            **{
                **d,
                "clean": Line(**d["clean"]),
                "scripted": lines("scripted"),
                "white_box": lines("white_box") if "white_box" in d else [],
                "zoo": lines("zoo"),
                "best_responses": lines("best_responses"),
                "references": [Reference(**r) for r in d["references"]],
                "out": out,
            }
        )


def _is_sb3(controller) -> bool:
    """A Stable-Baselines3 model, or the path of its ``.zip``."""
    if isinstance(controller, (str, os.PathLike)):
        return os.fspath(controller).lower().endswith(".zip")
    return hasattr(controller, "policy") and hasattr(controller, "predict")


def audit(
    controller,
    *,
    run: Optional[Union[str, os.PathLike]] = None,
    out: Optional[Union[str, os.PathLike]] = None,
    exploit_steps: Optional[int] = None,
    exploit_replicates: int = 3,
    seed: Optional[int] = None,
    write: bool = True,
    threat_models: Optional[List[str]] = None,
    name: Optional[str] = None,
):
    """``windarena audit CONTROLLER`` on this machine (all cores), as the CLI computes it.

    ``controller`` is what the CLI takes: ``"DIR:P3"``, ``"DIR:guarded"``, ``"pywake"``,
    ``"sensor-blind"``, ``"greedy"``, or the path of a windarena policy (``STEM.json`` beside
    ``STEM.safetensors``); or a Stable-Baselines3 PPO (or its ``.zip``), imported into
    windarena's MLP by :func:`windarena.sb3.import_ppo` and kept beside the card as
    ``out/policy``. ``run`` puts a controller from outside any run into that run's game;
    without either, the game is the paper's, recorded in ``out``. Best responses: ``exploit_steps``
    each (default 3 x the run's steps per model; 0 trains none), ``exploit_replicates`` of them.
    With ``write`` the card's files (``audit.md``, ``audit.json``, ``audit.png``) go to ``out``
    (default ``DIR/audit/<name>`` in a run's game, else ``audit/<name>``).

    ``controller`` may also be a :class:`windarena.Policy` (audited as its file) or any callable
    ``obs (n, d) float32 -> actions (n, k)``, row i the action for observation i, deterministic,
    named ``name`` (default its ``__name__``) on the card. While a best response trains
    against it, it is called once per vector step with the observations of all the copies
    whose controller acts (n = 6 in the paper's game); an evaluation episode calls it with its
    one observation per step (n = 1). Each call takes the GIL; the Rust work around it runs
    without. Row i should not depend on the other rows (NumPy's matrix product can differ in
    the last bits between one row and six: the best responses then train against the batched
    actions). Nothing identifies a callable's behaviour, so its best responses are trained
    afresh on every audit. It is first called on a zero observation: an exception, an array of
    another shape than (n, k) or a non-finite action is a ValueError naming it, then or at the
    end; a failure found only at the end removes what the audit wrote (its output folder, and
    in a run its best responses against the callable), so nothing is left.

    ``threat_models`` (``["zero", "adversary"]``, …) audits under each, one card each in
    ``out/errors-<model>``, and returns the list of cards; without it, one card of the game's
    own threat model.

    Raises:
        ValueError: bad input (the message names it; nothing is written).
        TypeError: a controller that is none of these.
    """
    label = None
    imported_dir = None
    if _is_sb3(controller):
        # Imported into windarena's MLP and saved where nothing is overwritten; audited as a
        # policy file, then kept beside the card as out/policy (only once the audit accepted it).
        from .sb3 import import_ppo

        label = (
            f"Stable-Baselines3 {os.fspath(controller)}"
            if isinstance(controller, (str, os.PathLike))
            else f"Stable-Baselines3 {type(controller).__name__}"
        )
        imported = import_ppo(controller)
        imported_dir = tempfile.mkdtemp(prefix="windarena-sb3-")
        controller = os.path.join(imported_dir, "policy")
        imported.save(controller)
    from ._native import Policy

    if isinstance(controller, Policy):
        # A windarena network: audited as its file, at full speed (the plan has no file and is
        # audited by name, "sensor-blind").
        imported_dir = tempfile.mkdtemp(prefix="windarena-policy-")
        stem = os.path.join(imported_dir, "policy")
        controller.save(stem)
        label, controller = "windarena.Policy", stem
    callable_ = None
    if not isinstance(controller, (str, os.PathLike)):
        if not callable(controller):
            raise TypeError(
                "audit: controller must be a name, a policy path, a windarena.Policy, a"
                f" Stable-Baselines3 PPO or a callable, got {type(controller).__name__}"
            )
        fn = controller
        label = re.sub(r"[^A-Za-z0-9_.-]+", "-", name or getattr(fn, "__name__", type(fn).__name__))
        label = label.strip("-") or "callable"

        def callable_(obs):
            return np.ascontiguousarray(fn(obs), dtype=np.float32)

        controller = label
    try:
        cards = _native.audit(
            os.fspath(controller),
            None if run is None else os.fspath(run),
            None if out is None else os.fspath(out),
            exploit_steps,
            exploit_replicates,
            seed,
            write,
            label,
            None if threat_models is None else list(threat_models),
            callable_,
        )
        if imported_dir is not None and write:
            for _, where in cards:
                for ext in (".json", ".safetensors"):
                    shutil.copyfile(os.fspath(controller) + ext, os.path.join(where, "policy" + ext))
    finally:
        if imported_dir is not None:
            shutil.rmtree(imported_dir, ignore_errors=True)
    result = [AuditCard.from_json(text, where if write else None) for text, where in cards]
    return result if threat_models is not None else result[0]
