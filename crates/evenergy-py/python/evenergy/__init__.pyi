# The public API of the evenergy package (hand-written; checked by `python -m mypy.stubtest
# evenergy`). Keyword arguments mirror the CLI's flags; result keys are the CLI's JSON keys.
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

from typing_extensions import TypedDict, Unpack

import numpy as np
import numpy.typing as npt

from ._evenergy import (
    ArgumentError as ArgumentError,
    Cycle as Cycle,
    CycleError as CycleError,
    InputError as InputError,
    Plan as Plan,
    PlanError as PlanError,
    RouteError as RouteError,
    Vehicle as Vehicle,
    VehicleError as VehicleError,
    __version__ as __version__,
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
SpeedGrid = Union[str, float, Tuple[float, float, float], Sequence[float]]

class Result:
    def __init__(self, data: Dict[str, Any]) -> None: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def keys(self) -> List[str]: ...
    def __getattr__(self, name: str) -> Any: ...

class CycleResult(Result):
    trace: Optional[Dict[str, npt.NDArray[Any]]]
    cycle: str
    vehicle: str
    distance_km: float
    duration_s: float
    energy_wh: float
    energy_wh_per_km: float
    terminal_energy_wh_per_km: float
    wall_energy_wh_per_km: float
    traction_wh_per_km: float
    aux_wh_per_km: float
    regen_wh_per_km: float
    friction_brake_wh_per_km: float
    wheel_positive_wh_per_km: float
    wheel_negative_wh_per_km: float
    aero_wh_per_km: float
    rolling_wh_per_km: float
    grade_wh_per_km: float
    inertia_wh_per_km: float
    steps_outside_envelope: int
    max_torque_excess_nm: float
    max_speed_excess_rpm: float
    provisional_map: bool
    def __init__(
        self, data: Dict[str, Any], trace: Optional[Dict[str, npt.NDArray[Any]]]
    ) -> None: ...
    def trace_frame(self) -> Any: ...

class SteadyResult(Result):
    state: str
    speed_kmh: float
    grade_deg: float
    tractive_force_n: float
    torque_per_motor_nm: float
    motor_speed_rpm: float
    motor_efficiency: float
    energy_wh_per_km: float
    terminal_energy_wh_per_km: float
    wall_energy_wh_per_km: float
    traction_wh_per_km: float
    regen_wh_per_km: float
    aux_wh_per_km: float
    in_envelope: bool
    torque_excess_nm: float
    speed_excess_rpm: float

class OptimumResult(SteadyResult):
    objective: str
    infeasible_points: int
    provisional_map: bool
    @property
    def curve(self) -> List[SteadyResult]: ...
    def curve_arrays(self) -> Dict[str, npt.NDArray[Any]]: ...

class RouteResult(Result):
    segment_columns: Dict[str, npt.NDArray[Any]]
    def __init__(self, data: Dict[str, Any], segments: List[Dict[str, Any]]) -> None: ...
    def segments_frame(self) -> Any: ...
class Comparison(Result): ...

def builtin_vehicles() -> List[str]: ...
def builtin_cycles() -> List[str]: ...
def builtin_plans() -> List[str]: ...
def simulate_cycle(
    vehicle: VehicleLike,
    cycle: CycleLike,
    *,
    trace: bool = False,
    grade_pct: Optional[float] = None,
    strict: bool = False,
    limits: str = "flag",
) -> CycleResult: ...
def steady(vehicle: VehicleLike, *, speed_kmh: float, grade_deg: float = 0.0) -> SteadyResult: ...
def optimum(
    vehicle: VehicleLike, *, grade_deg: float, speed_kmh: SpeedGrid = (1.0, 120.0, 1.0)
) -> OptimumResult: ...
@dataclass(frozen=True)
class RouteOptions:
    segment_m: float = 100.0
    accel_mps2: float = 1.0
    decel_mps2: float = 1.5
    max_speed_kmh: float = 130.0
    speed_step_kmh: float = 1.0
    flying: bool = False
    charge_to: float = 0.8
    reserve: float = 0.1
    past_empty: bool = False
    chargers: Union[str, os.PathLike[str], None] = None
    gpx_sigma_m: float = 50.0
    gpx_hysteresis_m: float = 5.0
    gpx_median_m: float = 30.0

class _RouteOptionArgs(TypedDict, total=False):
    """The fields of RouteOptions as keyword arguments."""

    segment_m: float
    accel_mps2: float
    decel_mps2: float
    max_speed_kmh: float
    speed_step_kmh: float
    flying: bool
    charge_to: float
    reserve: float
    past_empty: bool
    chargers: Union[str, os.PathLike[str], None]
    gpx_sigma_m: float
    gpx_hysteresis_m: float
    gpx_median_m: float

def drive_route(
    vehicle: VehicleLike,
    route: str,
    *,
    strategy: Optional[str] = None,
    options: Optional[RouteOptions] = None,
    limits: str = "flag",
    **overrides: Unpack[_RouteOptionArgs],
) -> RouteResult: ...
def compare(
    vehicles: Sequence[VehicleLike],
    *,
    cycle: Optional[CycleLike] = None,
    route: Optional[str] = None,
    strategy: str = "limits",
    options: Optional[RouteOptions] = None,
    **overrides: Unpack[_RouteOptionArgs],
) -> Comparison: ...
def summarize(table: Any, output_columns: Optional[Sequence[str]] = None) -> List[Dict[str, Any]]: ...
def reproduce(out: Union[str, os.PathLike[str]] = "report") -> List[Dict[str, Any]]: ...
