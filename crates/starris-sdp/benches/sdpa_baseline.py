"""SDPA's solve of one SDPA sparse file, for the side-by-side table of `cargo xtask sdpa`.

    python3 crates/starris-sdp/benches/sdpa_baseline.py FILE.dat-s

Needs `pip install sdpa-python` (SDPA 7 behind its Python interface). Prints one JSON line:
SDPA's own solve time (`timeinfo['sdpa']`, the conversions around it excluded), iterations,
its phase value and the objectives in the SDPA file's convention. One thread, SDPA's default
parameters. Exits 3 when sdpa-python is not installed, so that callers can skip.
"""
import json
import os
import sys

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
try:
    import sdpap
except ImportError:
    print("sdpa-python is not installed (pip install sdpa-python)", file=sys.stderr)
    sys.exit(3)

A, b, c, K, J = sdpap.importsdpa(sys.argv[1])
_, _, _, timeinfo, info = sdpap.solve(A, b, c, K, J, {"print": "no"})
# importsdpa flips the sign of the objective into its own (CLP) form; flipped back here.
print(json.dumps({
    "time_s": timeinfo["sdpa"],
    "iterations": info["iteration"],
    "phase": str(info["phasevalue"]),
    "primal_objective": -info["primalObj"],
    "dual_objective": -info["dualObj"],
}))
