"""CVXPY with starris-sdp against CVXPY with SCS and Clarabel on the same SDPs, back to back.

    python crates/starris-py/benches/cvxpy_solvers.py [--repeats 3]

Prints one row per problem and solver: CVXPY's reported solve time (`solver_stats.solve_time`,
the solver's own time without CVXPY's canonicalisation; the median over the repeats, the
solvers alternating), the status and the optimal value. Needs cvxpy (with its SCS and Clarabel).
"""

import argparse
import statistics

import cvxpy as cp
import numpy as np

from starris.cvxpy import STARRIS_SDP

SOLVERS = (("starris-sdp", STARRIS_SDP, {}), ("Clarabel", "CLARABEL", {}), ("SCS", "SCS", {"eps": 1e-8}))


def max_cut(n, seed=1):
    rng = np.random.default_rng(seed)
    w = np.triu(rng.random((n, n)) < 0.3, 1) * rng.uniform(0.5, 2.0, (n, n))
    w = w + w.T
    x = cp.Variable((n, n), symmetric=True)
    laplacian = np.diag(w.sum(1)) - w
    return cp.Problem(cp.Maximize(cp.trace(laplacian @ x) / 4), [x >> 0, cp.diag(x) == 1])


def theta(n, seed=2):
    rng = np.random.default_rng(seed)
    edges = [(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < 0.2]
    x = cp.Variable((n, n), symmetric=True)
    constraints = [x >> 0, cp.trace(x) == 1] + [x[i, j] == 0 for i, j in edges]
    return cp.Problem(cp.Maximize(cp.sum(x)), constraints)


def hermitian(n, seed=3):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
    c = a + a.conj().T
    x = cp.Variable((n, n), hermitian=True)
    constraints = [x >> 0, cp.real(cp.trace(x)) == 1, cp.real(x[0, 0]) >= 0.1]
    return cp.Problem(cp.Minimize(cp.real(cp.trace(c @ x))), constraints)


def soc_psd(n, seed=4):
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(3 * n, n)), rng.normal(size=3 * n)
    x, t = cp.Variable(n), cp.Variable()
    s = cp.Variable((n, n), symmetric=True)
    constraints = [cp.SOC(t, a @ x - b), s >> 0, cp.diag(s) == 1 + x, cp.sum(x) >= -1]
    return cp.Problem(cp.Minimize(t + cp.trace(s) / n), constraints)


PROBLEMS = (
    ("max-cut n=20", lambda: max_cut(20)),
    ("max-cut n=50", lambda: max_cut(50)),
    ("theta n=30", lambda: theta(30)),
    ("hermitian n=16", lambda: hermitian(16)),
    ("soc+psd n=20", lambda: soc_psd(20)),
)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print("| problem | solver | solve time (ms) | iterations | status | optimal value |")
    print("|---|---|---:|---:|---|---:|")
    for name, make in PROBLEMS:
        problem = make()
        times = {label: [] for label, _, _ in SOLVERS}
        last = {}
        for _ in range(args.repeats):
            for label, solver, options in SOLVERS:
                value = problem.solve(solver=solver, **options)
                times[label].append(problem.solver_stats.solve_time)
                last[label] = (problem.solver_stats.num_iters, problem.status, value)
        for label, _, _ in SOLVERS:
            iterations, status, value = last[label]
            milliseconds = 1e3 * statistics.median(times[label])
            print(f"| {name} | {label} | {milliseconds:.1f} | {iterations} | {status} | {value:.9f} |")


if __name__ == "__main__":
    main()
