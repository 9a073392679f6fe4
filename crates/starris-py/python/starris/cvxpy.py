"""starris-sdp as a CVXPY solver: ``problem.solve(solver=starris.cvxpy.STARRIS_SDP)``.

CVXPY hands a conic solver ``minimise cᵀx + d subject to A x + b ∈ K`` with K a product of zero,
nonnegative, second-order and PSD cones (PSD rows as full n × n matrices, column-major; complex
Hermitian constraints arrive through CVXPY's real embedding). Its dual,

    maximise −bᵀz  subject to  Aᵀz = c,  z ∈ K*,

is starris-sdp's primal form (minimise ⟨C, X⟩ subject to ⟨A_j, X⟩ = c_j, X ⪰ 0), one equality
per CVXPY variable:

- a nonnegative row is one entry of a diagonal block;
- a zero row's multiplier is free: the difference of two diagonal entries;
- a second-order cone (t, u) ∈ ℝ × ℝ^{k−1} is the image of a k × k PSD block W under
  t = W₀₀ + Σᵢ Wᵢᵢ, uᵢ = 2 W₀ᵢ (exactly the second-order cone: ‖v‖² ≤ W₀₀ λ_max(B) ≤ W₀₀ tr B);
- a PSD cone of size n is an n × n symmetric block.

The solver's multipliers y give x = −y, its X the dual values z.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import scipy.sparse as sp
import cvxpy.settings as s
from cvxpy.constraints import PSD, SOC, NonNeg, Zero
from cvxpy.reductions.solution import Solution, failure_solution
from cvxpy.reductions.solvers import utilities
from cvxpy.reductions.solvers.conic_solvers.conic_solver import ConicSolver
from cvxpy.reductions.solvers.solver import Solver

from . import _starris, _translated

__all__ = ["STARRIS_SDP", "StarrisSdp"]


class _Layout:
    """Where each CVXPY cone row lands in starris-sdp's blocks: for row r, the targets
    ``targets[start[r]:start[r + 1]]`` as (block, row, col, coefficient)."""

    def __init__(self, dims: Any):
        f, l = dims.zero, dims.nonneg
        self.zero, self.nonneg = f, l
        self.soc, self.psd = list(dims.soc), list(dims.psd)
        self.blocks = []
        targets: list = []  # per CVXPY row, a list of (block, row, col, coefficient)
        if f + l > 0:
            self.blocks.append({"kind": "diagonal", "size": 2 * f + l})
            targets += [[(0, i, i, 1.0), (0, f + i, f + i, -1.0)] for i in range(f)]
            targets += [[(0, 2 * f + i, 2 * f + i, 1.0)] for i in range(l)]
        for k in self.soc:
            b = len(self.blocks)
            self.blocks.append({"kind": "symmetric", "size": k})
            targets.append([(b, i, i, 1.0) for i in range(k)])
            targets += [[(b, 0, i, 1.0)] for i in range(1, k)]
        for n in self.psd:
            b = len(self.blocks)
            self.blocks.append({"kind": "symmetric", "size": n})
            for col in range(n):
                for row in range(n):
                    i, j = min(row, col), max(row, col)
                    targets.append([(b, i, j, 1.0 if i == j else 0.5)])
        counts = np.array([len(t) for t in targets], dtype=np.int64)
        self.start = np.concatenate([[0], np.cumsum(counts)])
        flat = [t for row in targets for t in row]
        table = np.array(flat, dtype=float).reshape(-1, 4)
        self.block = table[:, 0].astype(np.int64)
        self.row = table[:, 1].astype(np.int64)
        self.col = table[:, 2].astype(np.int64)
        self.coefficient = table[:, 3]

    def matrices(self, columns: np.ndarray, rows: np.ndarray, values: np.ndarray, count: int):
        """The entries of ``count`` matrices from the nonzeros (column j, row r, value): a list,
        per j, of [block, row, col, value, 0] with duplicates summed."""
        spans = self.start[rows + 1] - self.start[rows]
        index = np.repeat(self.start[rows], spans) + _ranges(spans)
        j = np.repeat(columns, spans)
        value = np.repeat(values, spans) * self.coefficient[index]
        block, row, col = self.block[index], self.row[index], self.col[index]
        order = np.lexsort((col, row, block, j))
        j, block, row, col, value = j[order], block[order], row[order], col[order], value[order]
        key = np.stack([j, block, row, col])
        first = np.ones(len(j), dtype=bool)
        first[1:] = np.any(key[:, 1:] != key[:, :-1], axis=0)
        starts = np.flatnonzero(first)
        summed = np.add.reduceat(value, starts) if len(starts) else value[:0]
        out: list = [[] for _ in range(count)]
        for jj, bb, rr, cc, vv in zip(
            j[starts].tolist(), block[starts].tolist(), row[starts].tolist(),
            col[starts].tolist(), summed.tolist()
        ):
            if vv != 0.0:
                out[jj].append([bb, rr, cc, vv, 0.0])
        return out

    def dual_values(self, x_blocks: list) -> np.ndarray:
        """z ∈ K* in CVXPY's row order from the solver's X blocks."""
        parts = []
        b = 0
        f, l = self.zero, self.nonneg
        if f + l > 0:
            d = np.asarray(x_blocks[0], dtype=float)
            parts += [d[:f] - d[f : 2 * f], d[2 * f :]]
            b = 1
        for k in self.soc:
            w = np.real(np.asarray(x_blocks[b]))
            parts += [[np.trace(w)], 2.0 * w[0, 1:]]
            b += 1
        for n in self.psd:
            z = np.real(np.asarray(x_blocks[b]))
            parts.append(z.flatten(order="F"))
            b += 1
        return np.concatenate([np.asarray(p, dtype=float).ravel() for p in parts])


def _ranges(lengths: np.ndarray) -> np.ndarray:
    """0 … n−1 for every n in ``lengths``, concatenated."""
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    ends = np.cumsum(lengths)
    offsets = np.repeat(ends - lengths, lengths)
    return np.arange(total, dtype=np.int64) - offsets


def _block_array(block: dict) -> np.ndarray:
    if block["kind"] == "diagonal":
        return np.asarray(block["values"], dtype=float)
    return np.asarray(block["re"], dtype=float)


class StarrisSdp(ConicSolver):
    """CVXPY's conic-solver interface to starris-sdp (zero, nonnegative, SOC and PSD cones)."""

    MIP_CAPABLE = False
    SUPPORTED_CONSTRAINTS = ConicSolver.SUPPORTED_CONSTRAINTS + [SOC, PSD]
    STATUS_MAP = {
        "optimal": s.OPTIMAL,
        "near_optimal": s.OPTIMAL_INACCURATE,
        # starris-sdp's primal is CVXPY's dual, and the other way round.
        "primal_infeasible": s.UNBOUNDED,
        "dual_infeasible": s.INFEASIBLE,
        "iteration_limit": s.USER_LIMIT,
        "numerical_failure": s.SOLVER_ERROR,
    }

    def name(self) -> str:
        return "STARRIS_SDP"

    def cite(self, data) -> str:
        return (
            "@misc{starris, title = {starris: joint optimisation of STAR-RIS assisted UAV "
            "communication systems, and the starris-sdp interior-point solver}}"
        )

    def import_solver(self) -> None:
        from . import _starris  # noqa: F401

    def accepts(self, problem) -> bool:
        if not problem.objective.args[0].is_affine():
            return False
        for constraint in problem.constraints:
            if type(constraint) not in self.SUPPORTED_CONSTRAINTS:
                return False
            if not all(arg.is_affine() for arg in constraint.args):
                return False
        return True

    def apply(self, problem):
        data: dict = {}
        inverse = {self.VAR_ID: problem.x.id}
        if not problem.formatted:
            problem = self.format_constraints(problem, None)
        data[s.PARAM_PROB] = problem
        data[self.DIMS] = problem.cone_dims
        inverse[self.DIMS] = problem.cone_dims
        constr_map = problem.constr_map
        inverse[self.EQ_CONSTR] = constr_map[Zero]
        inverse[self.NEQ_CONSTR] = constr_map[NonNeg] + constr_map[SOC] + constr_map[PSD]
        c, d, A, b = problem.apply_parameters()
        data[s.C], data[s.A], data[s.B] = c, A, np.asarray(b).flatten(order="F")
        inverse[s.OFFSET] = d
        return data, inverse

    def solve_via_data(self, data, warm_start: bool, verbose: bool, solver_opts, solver_cache=None):
        layout = _Layout(data[self.DIMS])
        c = np.asarray(data[s.C], dtype=float).ravel()
        A = sp.coo_array(data[s.A]) if data[s.A] is not None else sp.coo_array((0, c.size))
        b = np.asarray(data[s.B], dtype=float).ravel()
        constraints = layout.matrices(A.col.astype(np.int64), A.row.astype(np.int64), A.data, c.size)
        nonzero = np.flatnonzero(b)
        (objective,) = layout.matrices(
            np.zeros(len(nonzero), dtype=np.int64), nonzero.astype(np.int64), b[nonzero], 1
        )
        problem = {
            "format": "starris-sdp-problem/1",
            "blocks": layout.blocks,
            "rhs": c.tolist(),
            "objective": {"entries": objective, "low_rank": []},
            "constraints": [{"entries": e, "low_rank": []} for e in constraints],
        }
        # Solver options are starris-sdp's settings (tolerance_gap, max_iterations, …).
        with _translated():
            raw = _starris.solve_sdp(json.dumps(problem), False, json.dumps(dict(solver_opts)))
        raw["layout"] = layout
        return raw

    def invert(self, solution, inverse_data):
        status = self.STATUS_MAP[solution["status"]]
        attr = {
            s.SOLVE_TIME: solution["solve_time_s"],
            s.NUM_ITERS: solution["iterations"],
            s.EXTRA_STATS: {
                "status_detail": solution["status_detail"],
                "accuracy": solution["accuracy"],
            },
        }
        if status not in s.SOLUTION_PRESENT:
            return failure_solution(status, attr)
        layout: _Layout = solution["layout"]
        x = -np.asarray(solution["y"], dtype=float)
        z = layout.dual_values([_block_array(blk) for blk in solution["x"]])
        zero = layout.zero
        dual_vars = utilities.get_dual_values(
            z[:zero], utilities.extract_dual_value, inverse_data[Solver.EQ_CONSTR]
        )
        dual_vars.update(
            utilities.get_dual_values(
                z[zero:], utilities.extract_dual_value, inverse_data[Solver.NEQ_CONSTR]
            )
        )
        value = -solution["dual_objective"] + inverse_data[s.OFFSET]
        return Solution(status, value, {inverse_data[self.VAR_ID]: x}, dual_vars, attr)


#: The solver instance to pass to ``problem.solve(solver=...)``.
STARRIS_SDP = StarrisSdp()
