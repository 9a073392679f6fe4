"""starris from Python: the STAR-RIS assisted UAV NOMA optimiser with NumPy results.

A thin layer over the Rust crates: scenarios, settings and results cross as the crates' own
JSON, so a result here is the one ``starris run`` writes, number for number.

    import starris
    scenario = starris.Scenario.default()
    scenario.surface.elements = 20
    result = starris.run(scenario, scheme="energy-splitting", threads=2)
    result.trajectory_m          # (N + 1, 2) array
    starris.evaluate(scenario, result).passed

The SDP solver is in :mod:`starris.sdp`, and as a CVXPY solver in :mod:`starris.cvxpy`.
"""

from __future__ import annotations

import contextlib
import json
import os
from typing import Any, Callable, Iterator, Optional, Union

import numpy as np

from . import _starris

__all__ = [
    "SCHEMES",
    "Evaluation",
    "GuaranteesUnmetError",
    "Result",
    "ResultError",
    "Scenario",
    "ScenarioError",
    "SettingsError",
    "StarrisInputError",
    "default_settings",
    "evaluate",
    "run",
]

#: The schemes of ``starris run --scheme``.
SCHEMES = tuple(_starris.schemes())

#: Submodules loaded on first use (PEP 562): ``starris.cvxpy`` needs CVXPY, an optional
#: dependency, so ``import starris`` does not import it; ``starris.cvxpy.STARRIS_SDP`` works
#: after ``import starris`` all the same.
_LAZY_SUBMODULES = ("cvxpy", "sdp")


def __getattr__(name: str) -> Any:
    if name in _LAZY_SUBMODULES:
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


class StarrisInputError(ValueError):
    """Input the Rust crates refused; ``field`` names the offending field when there is one."""

    def __init__(self, message: str, field: Optional[str] = None):
        super().__init__(message)
        self.field = field


class ScenarioError(StarrisInputError):
    """A scenario that cannot be read or validated (``field``: e.g. ``uav.max_step_m``)."""


class SettingsError(StarrisInputError):
    """Optimiser settings (or a scheme name) out of range."""


class ResultError(StarrisInputError):
    """A result that is not ``starris-result/1``."""


class GuaranteesUnmetError(Exception):
    """A run whose rate guarantees do not hold at its end (MODEL.md §9): not a solution.
    ``users`` names the users short of their guarantee; ``result`` is the best point found
    (status ``guarantees-unmet``), with every user's flight-average rate in
    ``result.objective["flight_rates_bps_hz"]``."""

    def __init__(self, message: str, users: list, result: "Result"):
        super().__init__(message)
        self.users = users
        self.result = result


_KINDS = {"scenario": ScenarioError, "settings": SettingsError, "result": ResultError}


@contextlib.contextmanager
def _translated() -> Iterator[None]:
    """Re-raises the compiled layer's ``InputError(kind, message, field)`` as its own class."""
    try:
        yield
    except _starris.InputError as error:
        kind, message, field = error.args
        if kind in _KINDS:
            raise _KINDS[kind](message, field) from None
        from .sdp import SdpInputError

        raise SdpInputError(message, field) from None


def _scenario_json(data: dict) -> str:
    try:
        return json.dumps(data, allow_nan=False)
    except ValueError:
        raise ScenarioError("a field is not a number (NaN or infinite)", None) from None


def _plain(value: Any) -> Any:
    """A value as JSON can hold it (NumPy arrays and scalars, tuples)."""
    if isinstance(value, _Fields):
        return value._data
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


class _Fields:
    """Attribute access to a JSON object's fields (reads and writes go to the shared dict)."""

    __slots__ = ("_data", "_path")

    def __init__(self, data: dict, path: str):
        object.__setattr__(self, "_data", data)
        object.__setattr__(self, "_path", path)

    def _name(self, field: str) -> str:
        return f"{self._path}.{field}" if self._path else field

    def __getattr__(self, field: str) -> Any:
        data = object.__getattribute__(self, "_data")
        if field not in data:
            raise AttributeError(
                f"{self._path or 'the scenario'} has no field {field!r}; "
                f"its fields: {', '.join(data)}"
            )
        return _wrap(data[field], self._name(field))

    def __setattr__(self, field: str, value: Any) -> None:
        if field not in self._data:
            raise AttributeError(
                f"{self._path or 'the scenario'} has no field {field!r}; "
                f"its fields: {', '.join(self._data)}"
            )
        self._data[field] = _plain(value)

    def __dir__(self) -> list:
        return list(self._data)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Fields) and self._data == other._data

    def __repr__(self) -> str:
        return f"<{self._path or 'scenario'} {json.dumps(self._data)}>"


class _Records(list):
    """A list of JSON objects (the users), each with attribute access."""


def _wrap(value: Any, path: str) -> Any:
    if isinstance(value, dict):
        return _Fields(value, path)
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        return _Records(_Fields(v, f"{path}[{i}]") for i, v in enumerate(value))
    return value


class Scenario(_Fields):
    """A scenario (MODEL.md §1): every field as an attribute, ``scenario.uav.slots``,
    ``scenario.users[0].position_m``; :meth:`validate` checks it as ``starris check`` does."""

    __slots__ = ()

    def __init__(self, data: dict):
        super().__init__(data, "")

    @classmethod
    def default(cls) -> "Scenario":
        """The letter's setup (the CLI's ``scenarios/paper.toml``)."""
        return cls(json.loads(_starris.default_scenario_json()))

    @classmethod
    def from_toml(cls, text: str) -> "Scenario":
        """Reads TOML; unknown, missing or mistyped fields raise :class:`ScenarioError`."""
        with _translated():
            return cls(json.loads(_starris.read_scenario(text, True, True)))

    @classmethod
    def from_json(cls, text: str) -> "Scenario":
        """Reads JSON (as in a result's ``scenario``)."""
        with _translated():
            return cls(json.loads(_starris.read_scenario(text, False, True)))

    @classmethod
    def load(cls, path: Union[str, os.PathLike]) -> "Scenario":
        """Reads a file: JSON when it ends in ``.json``, TOML otherwise."""
        path = os.fspath(path)
        with open(path, encoding="utf-8") as file:
            text = file.read()
        return cls.from_json(text) if path.endswith(".json") else cls.from_toml(text)

    def to_dict(self) -> dict:
        """A deep copy of every field."""
        return json.loads(json.dumps(self._data))

    def copy(self) -> "Scenario":
        return Scenario(self.to_dict())

    def to_json(self) -> str:
        """The JSON ``starris`` writes (fields at their defaults left out, as in results)."""
        with _translated():
            return _starris.read_scenario(_scenario_json(self._data), False, False)

    def to_toml(self) -> str:
        with _translated():
            return _starris.scenario_to_toml(_scenario_json(self._data))

    def validate(self) -> "Scenario":
        """Raises :class:`ScenarioError` naming the first field out of range; returns self."""
        with _translated():
            _starris.validate_scenario(_scenario_json(self._data))
        return self


def default_settings() -> dict:
    """The optimiser's default settings (``JointSettings``, one thread per core) as a dict."""
    return json.loads(_starris.default_settings_json())


def _merged(base: dict, changes: dict, path: str = "") -> dict:
    for key, value in changes.items():
        if key not in base:
            raise SettingsError(f"unknown setting {path}{key!r}; known: {', '.join(base)}", path + key)
        if isinstance(base[key], dict) and isinstance(value, dict):
            _merged(base[key], value, f"{path}{key}.")
        else:
            base[key] = _plain(value)
    return base


class Result:
    """A run's result (``starris-result/1``) with its arrays as NumPy (read-only):

    ``trajectory_m`` (N + 1, 2); ``power_w``, ``rate_bps_hz`` (N, K); ``order`` (N, K), the
    decoding order of each slot; ``beta`` and ``theta_rad``, dicts by side (``"reflection"``,
    ``"transmission"``) of (N, M); ``fading`` complex (K, N). ``trace`` is a list of dicts, one
    per block; ``to_json()`` gives back the JSON exactly.
    """

    def __init__(self, text: str):
        self._json = text
        data = json.loads(text)
        self._data = data
        self.format = data["format"]
        self.version = data["version"]
        self.scheme = data["scheme"]
        self.status = data["status"]
        self.objective_bps_hz = data["objective_bps_hz"]
        self.average_sum_rate_bps_hz = data["average_sum_rate_bps_hz"]
        self.initial_objective_bps_hz = data["initial_objective_bps_hz"]
        self.outer_iterations = data["outer_iterations"]
        self.resorted_slots = data["resorted_slots"]
        self.trace = data["trace"]
        self.timings = data["timings"]
        self.settings = data["settings"]
        self.scenario = Scenario.from_json(json.dumps(data["scenario"]))
        # The run's own objective (kind, value, initial_value, flight_rates_bps_hz,
        # shortfall_bps_hz, unmet_users) when it is not the letter's sum rate, else None.
        self.objective = data.get("objective")
        slots = data["slots"]

        def frozen(values: Any, dtype: Any = float) -> np.ndarray:
            array = np.asarray(values, dtype=dtype)
            array.flags.writeable = False
            return array

        self.trajectory_m = frozen(data["trajectory_m"]).reshape(-1, 2)
        self.power_w = frozen([s["power_w"] for s in slots])
        self.rate_bps_hz = frozen([s["rate_bps_hz"] for s in slots])
        self.order = frozen([s["order"] for s in slots], dtype=np.int64)
        sides = ("reflection", "transmission")
        self.beta = {p: frozen([s[p]["beta"] for s in slots]) for p in sides}
        self.theta_rad = {p: frozen([s[p]["theta_rad"] for s in slots]) for p in sides}
        fading = np.asarray(data["fading"], dtype=float)
        self.fading = frozen(fading[..., 0] + 1j * fading[..., 1], dtype=complex)

    @classmethod
    def from_json(cls, text: str) -> "Result":
        """Reads ``starris-result/1`` (checked by the Rust reader; :class:`ResultError` if not)."""
        with _translated():
            _starris.check_result(text)
        return cls(text)

    @classmethod
    def load(cls, path: Union[str, os.PathLike]) -> "Result":
        with open(os.fspath(path), encoding="utf-8") as file:
            return cls.from_json(file.read())

    def to_json(self) -> str:
        """The result's JSON, exactly as the optimiser wrote it."""
        return self._json

    def to_dict(self) -> dict:
        return json.loads(self._json)

    def __repr__(self) -> str:
        return (
            f"<starris.Result {self.scheme}: {self.objective_bps_hz:.4f} bit/s/Hz, "
            f"{self.status}, {self.outer_iterations} outer iterations>"
        )


def run(
    scenario: Scenario,
    scheme: str = "energy-splitting",
    settings: Optional[dict] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[dict], Any]] = None,
    objective: Union[None, str, dict] = None,
) -> Result:
    """Runs the joint optimiser (Algorithm 4) of ``scheme`` on ``scenario``.

    ``objective`` replaces the scenario's ``objective`` section for this run (MODEL.md §9): a
    kind (``"sum-rate"``, ``"weighted-sum-rate"``, ``"proportional-fairness"``, ``"max-min"``)
    or a dict with ``kind``, ``weights`` (per user) and ``guarantee`` (``{"rate_bps_hz": r or
    [r_1, …], "over": "flight" or "slot"}``); the result's scenario records it, so evaluate
    the result against ``result.scenario``. A run whose guarantees do not hold raises
    :class:`GuaranteesUnmetError` carrying the best point found.

    ``settings``: changes to :func:`default_settings` (nested dicts, e.g.
    ``{"beamforming": {"method": "gradient"}}``); ``threads``: threads over the slots (default:
    the settings', one per core). ``progress`` is called after every step of a block and after
    every block with a dict: ``iteration``, ``max_iterations``, ``block``, ``objective_bps_hz``
    (the sum rate), ``objective`` and ``objective_value`` (the run's own objective) and ``stage``, which is ``"step"`` (with ``slot``, ``done`` and ``slots`` for the beamforming
    and power blocks, ``step`` and ``max_steps`` for the trajectory block and, on an objective
    other than the sum rate, the power block) or ``"finished"`` (with ``accepted``). The GIL is released while it runs; Ctrl-C stops it at the next step of
    whichever block runs (a slot or SDP, a P6 solve, a slot or P8 solve) and raises
    ``KeyboardInterrupt``.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a starris.Scenario, not {type(scenario).__name__}")
    merged = _merged(default_settings(), settings or {})
    if threads is not None:
        merged["threads"] = int(threads)
    data = scenario._data
    if objective is not None:
        section = {"kind": objective} if isinstance(objective, str) else dict(objective)
        data = dict(data, objective={"weights": None, "guarantee": None, **_plain(section)})
    with _translated():
        text = _starris.run(_scenario_json(data), scheme, json.dumps(merged), progress)
    result = Result(text)
    if result.status == "guarantees-unmet":
        users = [result.scenario.users[k].name for k in result.objective["unmet_users"]]
        reached = result.objective["flight_rates_bps_hz"]
        detail = ", ".join(
            f"{name} (flight average {reached[k]:.6f} bit/s/Hz)"
            for name, k in zip(users, result.objective["unmet_users"])
        )
        raise GuaranteesUnmetError(
            f"guarantees unmet after {result.outer_iterations} outer iterations: {detail}",
            users,
            result,
        )
    return result


class Evaluation:
    """What :func:`evaluate` found: ``passed``, ``checks`` (dicts with ``name``, ``value``,
    ``tolerance``, ``passed``), the recomputed ``objective_bps_hz`` and
    ``average_sum_rate_bps_hz``."""

    def __init__(self, data: dict):
        self.passed = data["passed"]
        self.checks = data["checks"]
        self.objective_bps_hz = data["objective_bps_hz"]
        self.average_sum_rate_bps_hz = data["average_sum_rate_bps_hz"]

    def __repr__(self) -> str:
        failed = [c["name"] for c in self.checks if not c["passed"]]
        return f"<starris.Evaluation passed={self.passed} failed={failed}>"


def evaluate(scenario: Scenario, result: Result) -> Evaluation:
    """Re-checks ``result`` against ``scenario`` with the channel model alone (as
    ``starris evaluate``): constraints, the fading redrawn from the seed, rates recomputed."""
    with _translated():
        text = _starris.evaluate(_scenario_json(scenario._data), result.to_json())
    return Evaluation(json.loads(text))
