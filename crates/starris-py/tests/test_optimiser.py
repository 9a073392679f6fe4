"""The optimiser from Python: the default scenario gives the CLI's result bit for bit, bad input
raises naming the field, results round-trip and are re-checked, Ctrl-C stops a run."""

import _thread
import json
import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import starris

ROOT = pathlib.Path(__file__).resolve().parents[3]


def cli(*args):
    """The `starris` command: $STARRIS_CLI, or built from this checkout with cargo."""
    binary = os.environ.get("STARRIS_CLI")
    command = [binary] if binary else ["cargo", "run", "--release", "-q", "-p", "starris-cli", "--"]
    subprocess.run(command + list(args), cwd=ROOT, check=True, capture_output=True)


def without_times(data):
    if isinstance(data, dict):
        return {k: without_times(v) for k, v in data.items() if k not in ("time_s", "timings")}
    if isinstance(data, list):
        return [without_times(v) for v in data]
    return data


def test_the_default_scenario_gives_the_clis_result(tmp_path):
    scenario = starris.Scenario.default().validate()
    result = starris.run(scenario, "energy-splitting", threads=2)
    assert starris.evaluate(scenario, result).passed
    path = tmp_path / "paper.toml"
    path.write_text(scenario.to_toml())
    out = tmp_path / "cli.json"
    cli("run", str(path), "--scheme", "energy-splitting", "--threads", "2", "--quiet", "--out", str(out))
    ours, theirs = json.loads(result.to_json()), json.loads(out.read_text())
    # Every number but the wall times, compared as text: bit for bit.
    assert json.dumps(without_times(ours)) == json.dumps(without_times(theirs))
    assert result.trajectory_m.shape == (scenario.uav.slots + 1, 2)
    slots, users, m = scenario.uav.slots, len(scenario.users), scenario.surface.elements
    assert result.power_w.shape == result.rate_bps_hz.shape == (slots, users)
    for side in ("reflection", "transmission"):
        assert result.beta[side].shape == result.theta_rad[side].shape == (slots, m)
    assert result.fading.shape == (users, slots) and result.fading.dtype == complex
    assert result.trajectory_m[0].tolist() == scenario.uav.start_m
    np.testing.assert_allclose(result.rate_bps_hz.sum(), result.objective_bps_hz, rtol=1e-12)
    assert result.beta["reflection"].flags.writeable is False


def test_every_field_is_an_attribute_and_round_trips():
    scenario = starris.Scenario.default()
    assert scenario.fading.coherence == "slot" and scenario.propagation.direct_link is True
    scenario.surface.elements = np.int64(10)
    scenario.users[0].position_m = np.array([31.0, -20.0])
    scenario.propagation.direct_link_loss_db = 10.0
    again = starris.Scenario.from_toml(scenario.to_toml())
    assert again == scenario
    assert starris.Scenario.from_json(scenario.to_json()) == scenario
    with pytest.raises(AttributeError, match="max_step"):
        scenario.uav.max_stepp_m = 3.0


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda s: setattr(s.uav, "max_step_m", -1.0), "uav.max_step_m"),
        (lambda s: setattr(s.propagation, "direct_link_loss_db", -3.0), "propagation.direct_link_loss_db"),
        (lambda s: setattr(s.surface, "elements", 0), "surface.elements"),
        (lambda s: setattr(s.uav, "altitude_m", 10.0), "uav.altitude_m"),
    ],
)
def test_invalid_scenarios_raise_naming_the_field(change, field):
    scenario = starris.Scenario.default()
    change(scenario)
    with pytest.raises(starris.ScenarioError) as error:
        scenario.validate()
    assert error.value.field == field, error.value
    with pytest.raises(starris.ScenarioError):
        starris.run(scenario, "no-surface")


def test_unreadable_scenarios_and_settings_raise():
    with pytest.raises(starris.ScenarioError, match="coherence"):
        starris.Scenario.from_toml(
            starris.Scenario.default().to_toml() + '\n[fading]\ncoherence = "hourly"\n'
        )
    nan = starris.Scenario.default()
    nan.users[2].position_m = [float("nan"), 0.0]
    with pytest.raises(starris.ScenarioError, match="not a number"):
        nan.validate()
    with pytest.raises(starris.ScenarioError, match="unknown field"):
        starris.Scenario.from_json('{"seed": 1, "colour": "red"}')
    scenario = starris.Scenario.default()
    with pytest.raises(starris.SettingsError) as error:
        starris.run(scenario, "no-surface", threads=0)
    assert error.value.field == "threads"
    with pytest.raises(starris.SettingsError) as error:
        starris.run(scenario, "no-surface", settings={"beamforming": {"rank_tolerance": 2.0}})
    assert error.value.field == "rank_tolerance"
    with pytest.raises(starris.SettingsError, match="unknown setting"):
        starris.run(scenario, "no-surface", settings={"trajectori": {}})
    with pytest.raises(starris.SettingsError, match="unknown scheme"):
        starris.run(scenario, "best-scheme")


def test_results_round_trip_and_evaluate_catches_tampering():
    scenario = starris.Scenario.default()
    scenario.surface.elements = 10
    result = starris.run(scenario, "conventional-ris", threads=2)
    again = starris.Result.from_json(result.to_json())
    assert again.to_json() == result.to_json()
    np.testing.assert_array_equal(again.trajectory_m, result.trajectory_m)
    np.testing.assert_array_equal(again.fading, result.fading)
    assert starris.evaluate(scenario, again).passed
    data = result.to_dict()
    data["trajectory_m"][5][0] += 30.0
    tampered = starris.Result.from_json(json.dumps(data))
    assert not starris.evaluate(scenario, tampered).passed
    with pytest.raises(starris.ResultError):
        starris.Result.from_json('{"format": "starris-result/1"}')


def test_progress_is_reported_after_every_step_and_every_block():
    scenario = starris.Scenario.default()
    scenario.surface.elements = 10
    seen = []
    result = starris.run(scenario, "conventional-ris", threads=2, progress=seen.append)
    finished = [e for e in seen if e["stage"] == "finished"]
    assert [e["block"] for e in finished] == [r["block"] for r in result.trace]
    assert [e["accepted"] for e in finished] == [r["accepted"] for r in result.trace]
    assert finished[-1] is seen[-1]
    assert seen[-1]["objective_bps_hz"] == result.objective_bps_hz
    # Every slot of every per-slot block, and every P6 solve of the trajectory block.
    for record in result.trace:
        steps = [
            e for e in seen
            if e["stage"] == "step" and e["iteration"] == record["iteration"]
            and e["block"] == record["block"]
        ]
        if record["block"] == "trajectory":
            assert [e["step"] for e in steps] == list(range(1, record["status"]["steps"] + 1))
        else:
            assert sorted(e["slot"] for e in steps) == list(range(scenario.uav.slots))
            assert sorted(e["done"] for e in steps) == list(range(1, scenario.uav.slots + 1))


def test_an_exception_in_the_progress_callback_stops_the_run():
    scenario = starris.Scenario.default()
    scenario.surface.elements = 10

    def fail(_event):
        raise RuntimeError("from the callback")

    with pytest.raises(RuntimeError, match="from the callback"):
        starris.run(scenario, "conventional-ris", threads=2, progress=fail)


@pytest.mark.parametrize("block", ["beamforming", "trajectory", "power"])
def test_ctrl_c_in_any_block_stops_the_run_there(block):
    scenario = starris.Scenario.default()
    scenario.surface.elements = 10
    seen = []

    def interrupt_in_block(event):
        seen.append(event)
        if event["block"] == block and event["stage"] == "step":
            _thread.interrupt_main()

    with pytest.raises(KeyboardInterrupt):
        starris.run(scenario, "energy-splitting", threads=1, progress=interrupt_in_block)
    # The interrupt was raised at the first step of that block, in the first iteration; no
    # later block finished.
    steps = [e for e in seen if e["stage"] == "step" and e["block"] == block]
    assert len(steps) == 1 and seen[-1] is steps[0], seen[-3:]
    assert all(e["iteration"] == 1 for e in seen)


def test_ctrl_c_stops_a_long_run_within_a_second():
    scenario = starris.Scenario.default()
    scenario.propagation.direct_link = False  # one beamforming block takes tens of seconds
    timer = threading.Timer(0.5, _thread.interrupt_main)
    started = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        starris.run(scenario, "energy-splitting", threads=2)
    stopped = time.monotonic() - started - 0.5
    timer.join()
    assert stopped < 1.0, f"took {stopped:.2f} s after Ctrl-C"


def small_scenario():
    scenario = starris.Scenario.default()
    scenario.uav.slots = 6
    scenario.uav.start_m = [10.0, -50.0]
    scenario.uav.end_m = [10.0, 50.0]
    scenario.surface.elements = 8
    return scenario


def test_an_objective_is_a_scenario_field_and_a_run_argument():
    scenario = small_scenario()
    assert scenario.objective.kind == "sum-rate" and scenario.objective.guarantee is None
    settings = {"beamforming": {"method": "gradient"}}
    letters = starris.run(scenario, settings=settings, threads=1)
    assert letters.objective is None
    seen = []
    fair = starris.run(
        scenario, settings=settings, threads=1, objective="max-min", progress=seen.append
    )
    assert fair.objective["kind"] == "max-min" and fair.scenario.objective.kind == "max-min"
    # Progress reports the run's own objective, and every step of the power block.
    assert seen[-1]["objective"] == "max-min"
    np.testing.assert_allclose(seen[-1]["objective_value"], fair.objective["value"], rtol=1e-12)
    for record in fair.trace:
        if record["block"] == "power":
            steps = [
                e["step"] for e in seen
                if e["stage"] == "step" and e["block"] == "power"
                and e["iteration"] == record["iteration"]
            ]
            assert steps == list(range(1, record["status"]["steps"] + 1))
    assert starris.evaluate(fair.scenario, fair).passed
    # Judged against the scenario without the objective, the result fails named checks.
    failed = {c["name"] for c in starris.evaluate(scenario, fair).checks if not c["passed"]}
    assert {"scenario matches", "objective kind"} <= failed
    least = lambda r: r.rate_bps_hz.mean(axis=0).min()
    assert least(fair) > least(letters)
    np.testing.assert_allclose(fair.objective["value"], least(fair), rtol=1e-12)
    # The same through the scenario's own section, with a guarantee.
    scenario.objective.kind = "proportional-fairness"
    scenario.objective.guarantee = {"rate_bps_hz": 0.5 * least(letters), "over": "slot"}
    guaranteed = starris.run(scenario, settings=settings, threads=1)
    assert guaranteed.rate_bps_hz.min() >= 0.5 * least(letters)
    assert starris.evaluate(scenario, guaranteed).passed


def test_a_guarantee_no_point_meets_raises_with_the_best_point():
    scenario = small_scenario()
    settings = {"beamforming": {"method": "gradient"}}
    with pytest.raises(starris.GuaranteesUnmetError) as raised:
        starris.run(
            scenario,
            settings=settings,
            threads=1,
            objective={"kind": "max-min", "guarantee": {"rate_bps_hz": 50.0}},
        )
    error = raised.value
    assert error.result.status == "guarantees-unmet" and len(error.users) == len(scenario.users)
    assert error.result.objective["shortfall_bps_hz"] > 0 and "R1" in str(error)
