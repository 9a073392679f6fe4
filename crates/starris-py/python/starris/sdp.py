"""starris-sdp from Python: solve an SDPA sparse file or a ``starris-sdp-problem/1`` JSON problem.

    from starris import sdp
    solution = sdp.solve_sdpa("control1.dat-s")
    solution.status, solution.primal_objective      # SDPA's sign convention for SDPA files

``settings`` are starris-sdp's ``Settings`` fields (``tolerance_gap``, ``tolerance_feasibility``,
``max_iterations``, ``threads``, …); the GIL is released while the solver runs.
"""

from __future__ import annotations

import json
import os
from typing import Optional, Union

import numpy as np

from . import StarrisInputError, _starris, _translated

__all__ = ["SdpInputError", "SdpSolution", "solve_json", "solve_sdpa"]


class SdpInputError(StarrisInputError):
    """An SDP file or settings the solver refused (the message names the line or field)."""


def _block(block: dict) -> np.ndarray:
    if block["kind"] == "diagonal":
        return np.asarray(block["values"], dtype=float)
    re = np.asarray(block["re"], dtype=float)
    im = np.asarray(block["im"], dtype=float)
    return re if not im.any() else re + 1j * im


class SdpSolution:
    """How a solve ended: ``status`` (``optimal``, ``near_optimal``, ``primal_infeasible``,
    ``dual_infeasible``, ``iteration_limit``, ``numerical_failure``) with ``status_detail``,
    the objectives, ``accuracy`` (relative gap and residuals), ``iterations``, ``solve_time_s``,
    and the iterates: ``x`` and ``z`` as lists of blocks (2-D arrays, real when the block is,
    or 1-D for diagonal blocks), ``y`` as an array."""

    def __init__(self, data: dict):
        self.status = data["status"]
        self.status_detail = data["status_detail"]
        self.primal_objective = data["primal_objective"]
        self.dual_objective = data["dual_objective"]
        self.iterations = data["iterations"]
        self.solve_time_s = data["solve_time_s"]
        self.accuracy = data["accuracy"]
        self.x = [_block(b) for b in data["x"]]
        self.y = np.asarray(data["y"], dtype=float)
        self.z = [_block(b) for b in data["z"]]
        self.removed_constraints = list(data["removed_constraints"])

    @property
    def solved(self) -> bool:
        """Optimal or near optimal: the iterates can be used as a solution."""
        return self.status in ("optimal", "near_optimal")

    def __repr__(self) -> str:
        return (
            f"<starris.sdp.SdpSolution {self.status}: primal {self.primal_objective:.9g}, "
            f"dual {self.dual_objective:.9g}, {self.iterations} iterations>"
        )


def _solve(text: str, sdpa: bool, settings: Optional[dict]) -> SdpSolution:
    settings_json = None if settings is None else json.dumps(settings)
    with _translated():
        return SdpSolution(_starris.solve_sdp(text, sdpa, settings_json))


def solve_sdpa(path: Union[str, os.PathLike], settings: Optional[dict] = None) -> SdpSolution:
    """Solves an SDPA sparse file (``.dat-s``); objectives and infeasibility statuses in SDPA's
    convention, whose (P) is the solver's dual (as the ``starris sdp`` command prints them)."""
    with open(os.fspath(path), encoding="utf-8") as file:
        return _solve(file.read(), True, settings)


def solve_json(text: str, settings: Optional[dict] = None) -> SdpSolution:
    """Solves a ``starris-sdp-problem/1`` problem (given as JSON text): minimise ⟨C, X⟩ subject
    to ⟨A_i, X⟩ = b_i, X ⪰ 0, with Hermitian, symmetric and diagonal blocks."""
    return _solve(text, False, settings)
