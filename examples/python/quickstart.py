"""starris from Python in a page: two schemes on the letter's scenario, their trajectories plotted.

    pip install ./crates/starris-py      # from the repository root; Rust toolchain and pip only
    python examples/python/quickstart.py [--quick]

--quick uses M = 10 elements instead of 40 (seconds instead of about a minute). The plot is
written to quickstart.png when matplotlib is installed.
"""

import argparse

import starris


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="M = 10 instead of 40")
    args = parser.parse_args()

    scenario = starris.Scenario.default()
    if args.quick:
        scenario.surface.elements = 10
    scenario.validate()
    print(
        f"{scenario.uav.slots} slots, M = {scenario.surface.elements}, "
        f"{len(scenario.users)} users, surface at {scenario.surface.position_m} m"
    )

    results = {}
    for scheme in ("energy-splitting", "conventional-ris"):
        result = starris.run(
            scenario,
            scheme=scheme,
            progress=lambda p: print(
                f"  {scheme}: iteration {p['iteration']}, {p['block']} done, "
                f"{p['objective_bps_hz']:.3f} bit/s/Hz"
            ),
        )
        check = starris.evaluate(scenario, result)
        print(f"{result}; evaluate passed: {check.passed}")
        results[scheme] = result

    es = results["energy-splitting"]
    print("mean β^r per slot (energy splitting):", es.beta["reflection"].mean(axis=1).round(3))

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    figure, axes = plt.subplots(figsize=(5, 6))
    for scheme, result in results.items():
        axes.plot(result.trajectory_m[:, 0], result.trajectory_m[:, 1], marker=".", label=scheme)
    for user in scenario.users:
        axes.plot(*user.position_m, "k^")
        axes.annotate(user.name, user.position_m)
    axes.plot(*scenario.surface.position_m, "rs", label="surface")
    axes.set_xlabel("x (m)")
    axes.set_ylabel("y (m)")
    axes.legend()
    figure.savefig("quickstart.png", dpi=120, bbox_inches="tight")
    print("wrote quickstart.png")


if __name__ == "__main__":
    main()
