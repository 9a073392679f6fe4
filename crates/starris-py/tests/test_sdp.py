"""starris-sdp from Python and CVXPY: optimal values agree with Clarabel and SCS to 1e-6 on a
max-cut relaxation, a Lovász theta, a complex Hermitian problem and an SOC + PSD problem;
infeasible and unbounded problems are reported as such."""

import pathlib

import numpy as np
import pytest

cp = pytest.importorskip("cvxpy")

from starris import sdp  # noqa: E402
from starris.cvxpy import STARRIS_SDP  # noqa: E402


def reference(problem):
    """Clarabel's optimal value, checked against SCS's (run to high accuracy)."""
    clarabel = problem.solve(solver="CLARABEL")
    scs = problem.solve(solver="SCS", eps=1e-10, max_iters=200000)
    assert abs(clarabel - scs) <= 1e-5 * (1 + abs(clarabel)), (clarabel, scs)
    return clarabel


def solved(problem):
    value = problem.solve(solver=STARRIS_SDP)
    assert problem.status == cp.OPTIMAL, problem.status
    return value


def close(a, b):
    assert abs(a - b) <= 1e-6 * (1 + abs(b)), (a, b)


def test_max_cut_relaxation():
    n = 12
    rng = np.random.default_rng(7)
    w = np.triu(rng.random((n, n)) < 0.4, 1) * rng.uniform(0.5, 2.0, (n, n))
    w = w + w.T
    laplacian = np.diag(w.sum(1)) - w
    x = cp.Variable((n, n), symmetric=True)
    problem = cp.Problem(cp.Maximize(cp.trace(laplacian @ x) / 4), [x >> 0, cp.diag(x) == 1])
    ours = solved(problem)
    assert np.linalg.eigvalsh(x.value).min() >= -1e-7
    np.testing.assert_allclose(np.diag(x.value), 1.0, atol=1e-7)
    close(ours, reference(problem))


def test_lovasz_theta_of_the_five_cycle_is_sqrt_five():
    n = 5
    x = cp.Variable((n, n), symmetric=True)
    edges = [(i, (i + 1) % n) for i in range(n)]
    constraints = [x >> 0, cp.trace(x) == 1] + [x[i, j] == 0 for i, j in edges]
    problem = cp.Problem(cp.Maximize(cp.sum(x)), constraints)
    ours = solved(problem)
    close(ours, np.sqrt(5.0))
    close(ours, reference(problem))


def test_complex_hermitian_problem():
    rng = np.random.default_rng(3)
    n = 4
    a = rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))
    c = a + a.conj().T
    x = cp.Variable((n, n), hermitian=True)
    problem = cp.Problem(cp.Minimize(cp.real(cp.trace(c @ x))), [x >> 0, cp.real(cp.trace(x)) == 1])
    ours = solved(problem)
    close(ours, np.linalg.eigvalsh(c).min())
    close(ours, reference(problem))


def test_second_order_and_psd_cones_together():
    rng = np.random.default_rng(5)
    m, n = 6, 3
    a, b = rng.normal(size=(m, n)), rng.normal(size=m)
    x = cp.Variable(n)
    t = cp.Variable()
    s = cp.Variable((2, 2), symmetric=True)
    constraints = [
        cp.SOC(t, a @ x - b),
        s >> 0,
        s[0, 0] == 1 + x[0],
        s[1, 1] == 2 - x[1],
        s[0, 1] == x[2],
        cp.sum(x) >= -1,
    ]
    problem = cp.Problem(cp.Minimize(t + 0.5 * x[2]), constraints)
    ours = solved(problem)
    close(ours, reference(problem))
    assert np.linalg.norm(a @ x.value - b) <= t.value + 1e-7


def test_infeasible_and_unbounded_problems():
    x = cp.Variable((2, 2), symmetric=True)
    infeasible = cp.Problem(cp.Minimize(cp.trace(x)), [x >> 0, x[0, 0] == -1])
    infeasible.solve(solver=STARRIS_SDP)
    assert infeasible.status == cp.INFEASIBLE
    y = cp.Variable(2)
    unbounded = cp.Problem(cp.Minimize(y[0]), [y[1] >= 0, y[0] <= y[1]])
    unbounded.solve(solver=STARRIS_SDP)
    assert unbounded.status == cp.UNBOUNDED


def test_solve_sdpa_reads_a_file(tmp_path):
    # SDPA's (P): minimise x s.t. x·I − diag(1, 2) ⪰ 0, so x = 2.
    path = tmp_path / "tiny.dat-s"
    path.write_text("1\n1\n2\n1.0\n0 1 1 1 1.0\n0 1 2 2 2.0\n1 1 1 1 1.0\n1 1 2 2 1.0\n")
    solution = sdp.solve_sdpa(path)
    assert solution.status == "optimal" and solution.solved
    assert abs(solution.primal_objective - 2.0) < 1e-7
    assert abs(solution.dual_objective - 2.0) < 1e-7
    with pytest.raises(sdp.SdpInputError):
        sdp.solve_sdpa(path, settings={"tolerance_gap": -1.0})
    path.write_text("1\n1\n2\n")
    with pytest.raises(sdp.SdpInputError):
        sdp.solve_sdpa(path)


@pytest.mark.parametrize("name, status", [("infp1", "primal_infeasible"), ("infd1", "dual_infeasible")])
def test_sdpa_files_report_infeasibility_in_sdpas_naming(name, status):
    # SDPLIB's infp1 has an infeasible (P) in SDPA's form, infd1 an infeasible (D).
    data = pathlib.Path(__file__).resolve().parents[2] / "starris-sdp/tests/data/sdplib"
    solution = sdp.solve_sdpa(data / f"{name}.dat-s")
    assert solution.status == status and not solution.solved


def test_the_cvxpy_submodule_loads_on_first_use_only():
    """`import starris` leaves CVXPY alone; `starris.cvxpy.STARRIS_SDP` then works (PEP 562)."""
    import subprocess
    import sys

    code = (
        "import sys, starris\n"
        "assert 'cvxpy' not in sys.modules, 'import starris imported cvxpy'\n"
        "print(type(starris.cvxpy.STARRIS_SDP).__name__)\n"
        "try:\n"
        "    starris.no_such_module\n"
        "except AttributeError as error:\n"
        "    print(error)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    lines = done.stdout.splitlines()
    assert lines[0] == type(STARRIS_SDP).__name__, done.stdout
    assert "has no attribute 'no_such_module'" in lines[1], done.stdout
