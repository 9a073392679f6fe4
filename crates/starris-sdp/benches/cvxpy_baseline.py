"""Baseline timings of established solvers on the criterion `p3` instances (solver time only).

    cargo run --release -p starris-sdp --example p3_fixtures -- --bench target/p3-bench
    python3 crates/starris-sdp/benches/cvxpy_baseline.py target/p3-bench

Prints, per instance, CVXPY's `solver_stats.solve_time` (median of 3) for Clarabel (through its
real embedding, M <= 30) and SCS at eps 1e-5 and 1e-8, with the optimal values.
"""
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "fixtures"))
import cvxpy as cp  # noqa: E402
import json  # noqa: E402
from reference import build  # noqa: E402


def timed(problem, solver, **options):
    times, value = [], None
    for _ in range(3):
        p = build(problem)
        p.solve(solver=solver, **options)
        times.append(p.solver_stats.solve_time)
        value = p.value
    return statistics.median(times), value, p.status


for path in sorted(Path(sys.argv[1]).glob("bench_m*.json")):
    problem = json.loads(path.read_text())
    elements = int(path.stem.split("_m")[1])
    rows = []
    if elements <= 30:
        rows.append(("clarabel", timed(problem, cp.CLARABEL)))
    rows.append(("scs 1e-5", timed(problem, cp.SCS, eps=1e-5, max_iters=100000)))
    if elements <= 40:
        rows.append(("scs 1e-8", timed(problem, cp.SCS, eps=1e-8, max_iters=200000)))
    for name, (seconds, value, status) in rows:
        print(f"M={elements:2d} {name:9s} {seconds * 1e3:10.1f} ms  value {value:.9f}  {status}", flush=True)
