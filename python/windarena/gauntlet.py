"""The gauntlet from Python: every protagonist of a run against every environment of it."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import List, Optional, Union

import numpy as np

from . import _native


@dataclass
class Gauntlet:
    """The evaluation matrix of a run (docs/decisions.md#evaluation).

    ``gains[r, c, k]`` is the power gain G = mean(P_agent)/mean(P_base) - 1 of protagonist
    ``rows[r]`` against environment ``cols[c]`` at evaluation case k (200 agent steps,
    deterministic actions): the five standard inflows, or for a run trained in a turning
    wind the 25 cases of the held-out turning set, named by ``case_columns``; a cell is the
    mean +- standard error (ddof 1) over the cases.
    """

    rows: List[str]
    cols: List[str]
    gains: np.ndarray
    case_columns: Optional[List[str]] = None

    @property
    def mean(self) -> np.ndarray:
        """Mean gain per cell, (rows, cols)."""
        return self.gains.mean(axis=2)

    @property
    def se(self) -> np.ndarray:
        """Standard error (ddof 1) per cell, (rows, cols)."""
        return self.gains.std(axis=2, ddof=1) / np.sqrt(self.gains.shape[2])

    def to_csv(self) -> str:
        """The CSV that ``windarena gauntlet DIR`` writes to ``DIR/gauntlet.csv``."""
        return _native.gauntlet_csv(self.rows, self.cols, self.gains.tolist(), self.case_columns)

    def cell(self, row: str, col: str) -> np.ndarray:
        """The per-case gains of one cell, by names."""
        return self.gains[self.rows.index(row), self.cols.index(col)]


def gauntlet(run_dir: Union[str, os.PathLike]) -> Gauntlet:
    """``windarena gauntlet DIR`` on this machine (all cores), without its CSV or figure.

    As the CLI, it stores and reuses the run's ``gauntlet.json`` (reused while the run's
    weights, game and plan are those it was computed from) and ``blind_plan.json``.

    Rows: the run's protagonists P0 ..., then PyWake and Greedy; columns: clean,
    procedural and the run's adversaries A0 ....
    """
    rows, cols, gains, cases = _native.gauntlet(os.fspath(run_dir))
    return Gauntlet(list(rows), list(cols), np.asarray(gains, dtype=np.float64), list(cases))
