"""evenergy: energy use of electric vehicles, from Python.

The model is the evenergy Rust library; this package binds it. Results carry the keys and
values of the CLI's ``--format json`` (``to_dict()``), per-step traces are numpy arrays viewing
Rust memory, and batch plans return ``pyarrow.Table`` objects imported without a copy.

>>> import evenergy as ev
>>> res = ev.simulate_cycle(ev.Vehicle.load("iwm-aev"), ev.Cycle.load("udds"))
>>> round(res.distance_km, 2)
11.99
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _evenergy as _native
from ._evenergy import (
    ArgumentError,
    Cycle,
    CycleError,
    InputError,
    Plan,
    PlanError,
    RouteError,
    Vehicle,
    VehicleError,
    __version__,
)

__all__ = [
    "ArgumentError",
    "Comparison",
    "Cycle",
    "CycleError",
    "CycleResult",
    "InputError",
    "OptimumResult",
    "Plan",
    "PlanError",
    "Result",
    "RouteError",
    "RouteOptions",
    "RouteResult",
    "SteadyResult",
    "Vehicle",
    "VehicleError",
    "builtin_cycles",
    "builtin_plans",
    "builtin_vehicles",
    "compare",
    "drive_route",
    "optimum",
    "reproduce",
    "simulate_cycle",
    "steady",
    "summarize",
    "__version__",
]

VehicleLike = Union[Vehicle, str]
CycleLike = Union[Cycle, str]

_STATES = np.array(["motoring", "balanced", "braking"])


class Result:
    """A result of the model: its values as attributes, and :meth:`to_dict`, which gives the
    keys and values the CLI prints with ``--format json``."""

    __slots__ = ("_data",)

    def __init__(self, data: Dict[str, Any]) -> None:
        self._data = data

    def to_dict(self) -> Dict[str, Any]:
        """The CLI's JSON keys and values (a deep copy)."""
        return copy.deepcopy(self._data)

    def keys(self) -> List[str]:
        """The keys of :meth:`to_dict`."""
        return list(self._data)

    def __getattr__(self, name: str) -> Any:
        try:
            return self._data[name]
        except KeyError:
            raise AttributeError(
                f"{type(self).__name__} has no attribute {name!r}; keys: {', '.join(self._data)}"
            ) from None

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(self._data))

    def __repr__(self) -> str:
        shown = ", ".join(
            f"{k}={v!r}" for k, v in self._data.items() if not isinstance(v, (list, dict))
        )
        return f"{type(self).__name__}({shown})"


class CycleResult(Result):
    """A drive-cycle run (``evenergy cycle``). With ``trace=True``, :attr:`trace` maps each
    trace column (the CLI's ``--trace`` CSV columns plus ``speed_mps``) to a numpy array."""

    __slots__ = ("trace",)

    def __init__(self, data: Dict[str, Any], trace: Optional[Dict[str, np.ndarray]]) -> None:
        super().__init__(data)
        self.trace = trace

    def trace_frame(self) -> Any:
        """The trace as a pandas DataFrame, one row per time step."""
        if self.trace is None:
            raise ValueError("no trace: run simulate_cycle(..., trace=True)")
        import pandas as pd

        return pd.DataFrame(self.trace)


class SteadyResult(Result):
    """One constant-speed operating point on a slope (``evenergy steady``)."""

    __slots__ = ()


class OptimumResult(SteadyResult):
    """The energy-optimal constant speed on a slope and the curve it was picked from
    (``evenergy optimum``)."""

    __slots__ = ()

    @property
    def curve(self) -> List[SteadyResult]:
        """Every point of the speed grid, feasible or not."""
        return [SteadyResult(p) for p in self._data["curve"]]

    def curve_arrays(self) -> Dict[str, np.ndarray]:
        """The curve as numpy arrays, one per numeric key (``speed_kmh``,
        ``energy_wh_per_km``, ``in_envelope``, ...)."""
        points = self._data["curve"]
        keys = [k for k, v in points[0].items() if isinstance(v, (int, float))] if points else []
        return {k: np.array([_nan(p[k]) for p in points]) for k in keys}


class RouteResult(Result):
    """A trip along a route with a speed strategy (``evenergy route``).
    :attr:`segment_columns` maps each per-segment column (those of ``evenergy route --csv``)
    to a numpy array."""

    __slots__ = ("segment_columns",)

    def __init__(self, data: Dict[str, Any], segments: List[Dict[str, Any]]) -> None:
        super().__init__(data)
        keys = list(segments[0]) if segments else []
        self.segment_columns: Dict[str, np.ndarray] = {
            k: np.array([_nan(s[k]) for s in segments]) for k in keys
        }

    def segments_frame(self) -> Any:
        """The segments as a pandas DataFrame, one row per segment."""
        import pandas as pd

        return pd.DataFrame(self.segment_columns)


class Comparison(Result):
    """Two vehicles on a cycle or a route and the attribution of their difference
    (``evenergy compare``)."""

    __slots__ = ()


def _nan(v: Any) -> Any:
    return math.nan if v is None else v


def _trace(columns: Optional[Dict[str, np.ndarray]]) -> Optional[Dict[str, np.ndarray]]:
    if columns is None:
        return None
    columns["state"] = _STATES[columns["state"]]
    return columns


def builtin_vehicles() -> List[str]:
    """Names of the built-in vehicles."""
    return list(_native.builtin_vehicles())


def builtin_cycles() -> List[str]:
    """Names of the built-in drive cycles."""
    return [name for name, _ in _native.builtin_cycles()]


def builtin_plans() -> List[str]:
    """Names of the built-in batch plans."""
    return list(_native.builtin_plans())


def simulate_cycle(
    vehicle: VehicleLike,
    cycle: CycleLike,
    *,
    trace: bool = False,
    grade_pct: Optional[float] = None,
    strict: bool = False,
    limits: str = "flag",
) -> CycleResult:
    """Drive a cycle (``evenergy cycle --vehicle V --cycle C [--grade-pct G] [--strict]
    [--limits L]``).

    ``vehicle`` and ``cycle`` are objects or built-in names or paths. ``grade_pct`` replaces
    the cycle's grade; ``strict`` raises :class:`ArgumentError` when an operating point lies
    outside the motor envelope. ``limits``: ``"flag"`` follows the trace and counts the steps
    outside the envelope; ``"enforce"`` caps motor torque, battery power and tyre force and
    lets the vehicle fall behind the trace (the result's ``limits`` key reports by how
    much). The GIL is released while the model runs.
    """
    text, columns = _native.simulate_cycle_json(vehicle, cycle, trace, grade_pct, strict, limits)
    return CycleResult(json.loads(text), _trace(columns))


def steady(vehicle: VehicleLike, *, speed_kmh: float, grade_deg: float = 0.0) -> SteadyResult:
    """Drive at one constant speed on a slope (``evenergy steady``)."""
    return SteadyResult(json.loads(_native.steady_json(vehicle, speed_kmh, grade_deg)))


SpeedGrid = Union[str, float, Tuple[float, float, float], Sequence[float]]


def optimum(
    vehicle: VehicleLike,
    *,
    grade_deg: float,
    speed_kmh: SpeedGrid = (1.0, 120.0, 1.0),
) -> OptimumResult:
    """The energy-optimal constant speed on a slope over a speed grid (``evenergy optimum``);
    ``speed_kmh`` is ``(min, max, step)`` or the CLI's ``"MIN:MAX:STEP"``."""
    return OptimumResult(json.loads(_native.optimum_json(vehicle, grade_deg, speed_kmh)))


@dataclasses.dataclass(frozen=True)
class RouteOptions:
    """The route options of ``evenergy route`` and ``evenergy compare --route`` (one field per
    CLI flag: ``segment_m`` is ``--segment-m``), with the CLI's defaults. :func:`drive_route`
    and :func:`compare` take them as keyword arguments, or as ``options=RouteOptions(...)``
    with keyword arguments changing some of them."""

    segment_m: float = 100.0
    """Longest simulation segment, m."""
    accel_mps2: float = 1.0
    """Comfortable (and largest) acceleration, m/s^2."""
    decel_mps2: float = 1.5
    """Comfortable (and largest) deceleration, m/s^2 (a positive number)."""
    max_speed_kmh: float = 130.0
    """Speed cap where the route gives no limit, km/h."""
    speed_step_kmh: float = 1.0
    """Speed grid step of the eco optimiser, km/h."""
    flying: bool = False
    """Start and finish at cruising speed instead of at rest."""
    charge_to: float = 0.8
    """At a charger, charge to this state of charge (fraction; more when the next leg needs
    more)."""
    reserve: float = 0.1
    """Reach the next charger (or the destination) with at least this state of charge
    (fraction); a charger is used when the battery would arrive with less."""
    past_empty: bool = False
    """Let the energy model go on past an empty battery (the state of charge goes below 0)
    instead of stopping the trip there."""
    chargers: Union[str, "os.PathLike[str]", None] = None
    """Chargers from a side file (CSV: ``distance_m`` or ``distance_km``, ``power_kw``,
    ``name``), added to the route's own."""
    gpx_sigma_m: float = 50.0
    """GPX smoothing: standard deviation of the Gaussian kernel, m."""
    gpx_hysteresis_m: float = 5.0
    """GPX smoothing: smallest crest or dip kept, m."""
    gpx_median_m: float = 30.0
    """GPX smoothing: width of the spike-removing median window, m."""


_ROUTE_OPTION_NAMES = tuple(f.name for f in dataclasses.fields(RouteOptions))


def _route_options(
    caller: str, options: Optional[RouteOptions], overrides: Dict[str, Any]
) -> Dict[str, Any]:
    """The options the native functions take: ``options`` (default :class:`RouteOptions()`)
    with ``overrides`` applied, every key present."""
    unknown = sorted(set(overrides) - set(_ROUTE_OPTION_NAMES))
    if unknown:
        raise TypeError(
            f"{caller}() got an unexpected keyword argument '{unknown[0]}' "
            f"(route options: {', '.join(_ROUTE_OPTION_NAMES)})"
        )
    if options is not None and not isinstance(options, RouteOptions):
        raise TypeError(f"{caller}(): options must be a RouteOptions, not {type(options).__name__}")
    o = dataclasses.replace(options or RouteOptions(), **overrides)
    d = {name: getattr(o, name) for name in _ROUTE_OPTION_NAMES}
    if d["chargers"] is not None:
        d["chargers"] = os.fspath(d["chargers"])
    return d


def drive_route(
    vehicle: VehicleLike,
    route: str,
    *,
    strategy: Optional[str] = None,
    options: Optional[RouteOptions] = None,
    limits: str = "flag",
    **overrides: Any,
) -> RouteResult:
    """Drive a route (built-in name or ``.csv``/``.gpx`` path) with a speed strategy:
    ``constant:KMH``, ``limits``, ``paper``, ``eco:MINUTES`` or ``eco`` (``evenergy route``);
    ``None``, as the CLI: ``limits`` on a route with speed limits, else ``constant:80``. The
    route options are the fields of :class:`RouteOptions` (e.g. ``segment_m=250``,
    ``chargers="chargers.csv"``, ``charge_to=0.9``, ``past_empty=True``). ``limits``:
    ``"flag"`` or ``"enforce"``, as in :func:`simulate_cycle` (``route --limits``)."""
    opts = _route_options("drive_route", options, overrides)
    text, segments = _native.route_json(vehicle, route, strategy, opts, limits)
    return RouteResult(json.loads(text), json.loads(segments))


def compare(
    vehicles: Sequence[VehicleLike],
    *,
    cycle: Optional[CycleLike] = None,
    route: Optional[str] = None,
    strategy: str = "limits",
    options: Optional[RouteOptions] = None,
    **overrides: Any,
) -> Comparison:
    """Two vehicles ``[A, B]`` on a cycle or a route, and the difference attributed to mass,
    road load, drivetrain, motors, auxiliaries (and speed strategy on a route), one change at
    a time (``evenergy compare``). On a route ``strategy`` may be a pair ``"A,B"``, and the
    route options are those of :func:`drive_route` (a comparison goes on past an empty
    battery, as the CLI's does)."""
    opts = _route_options("compare", options, overrides)
    text = _native.compare_json(list(vehicles), cycle, route, strategy, opts)
    return Comparison(json.loads(text))


def summarize(table: Any, output_columns: Optional[Sequence[str]] = None) -> List[Dict[str, Any]]:
    """The summary the CLI prints for a batch (``evenergy batch --format json``, key
    ``summary``), recomputed from a result table: per output column the number of finite
    runs, their mean and the 5th, 50th and 95th percentiles, computed as the CLI does (mean
    summed in run-id order; percentiles by linear interpolation between order statistics of
    the values rounded to float32). ``table`` is a ``pyarrow.Table`` (or anything
    ``pyarrow.table()`` accepts) with a ``run_id`` column; ``output_columns`` defaults to
    every column but ``run_id``."""
    import pyarrow as pa
    import pyarrow.compute as pc

    t = table if isinstance(table, pa.Table) else pa.table(table)
    t = t.take(pc.sort_indices(t["run_id"]))
    names = [c for c in t.column_names if c != "run_id"] if output_columns is None else output_columns
    out = []
    for name in names:
        x = t[name].to_numpy()
        x = x[np.isfinite(x)]
        n = len(x)
        if n == 0:
            mean = p5 = p50 = p95 = math.nan
        else:
            mean = float(np.cumsum(x)[-1]) / n
            v = np.sort(x.astype(np.float32))

            def q(p: float) -> float:
                h = (n - 1) * p
                lo = math.floor(h)
                hi = min(lo + 1, n - 1)
                a, b = float(v[lo]), float(v[hi])
                return a + (h - lo) * (b - a)

            p5, p50, p95 = q(0.05), q(0.5), q(0.95)
        out.append(
            {"output": name, "finite_runs": n, "mean": mean, "p5": p5, "p50": p50, "p95": p95}
        )
    return out


def reproduce(out: Union[str, "os.PathLike[str]"] = "report") -> List[Dict[str, Any]]:
    """Regenerate the reference paper into the folder ``out`` (HTML, Markdown, figures, CSV;
    ``evenergy reproduce --out OUT``) and return the summary rows the CLI prints with
    ``--format json``: every published number next to the model's."""
    return list(json.loads(_native.reproduce_json(os.fspath(out))))
