"""The Python results equal the CLI's `--format json`, key for key and float for float."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

import evenergy as ev


def same(a: Any, b: Any, path: str = "") -> None:
    """Exact equality of JSON values; NaN equals NaN."""
    if isinstance(a, dict):
        assert isinstance(b, dict), path
        assert a.keys() == b.keys(), (path, set(a) ^ set(b))
        for k in a:
            same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        assert math.isnan(b), path
    else:
        assert type(a) is type(b) and a == b, (path, a, b)


VEHICLES = ev.builtin_vehicles()
CYCLES = ev.builtin_cycles()


def test_builtins_listed() -> None:
    assert {"baseline-ev", "iwm-aev"} <= set(VEHICLES)
    assert "udds" in CYCLES and len(CYCLES) >= 5


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_every_cycle_equals_cli(cli: Any, vehicle: str) -> None:
    veh = ev.Vehicle.load(vehicle)
    for cycle in CYCLES:
        want = cli.json("cycle", "--vehicle", vehicle, "--cycle", cycle)
        got = ev.simulate_cycle(veh, ev.Cycle.load(cycle)).to_dict()
        same(got, want, f"{vehicle}/{cycle}")


def test_cycle_with_grade_equals_cli(cli: Any) -> None:
    want = cli.json("cycle", "--vehicle", "iwm-aev", "--cycle", "hwfet", "--grade-pct", "-2.5")
    same(ev.simulate_cycle("iwm-aev", "hwfet", grade_pct=-2.5).to_dict(), want)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_steady_equals_cli(cli: Any, vehicle: str) -> None:
    for speed, grade in [(30, -5), (88.5, 0.3), (120, 0), (5, 10), (60, -10)]:
        want = cli.json(
            "steady", "--vehicle", vehicle, "--speed-kmh", str(speed), "--grade-deg", str(grade)
        )
        same(ev.steady(vehicle, speed_kmh=speed, grade_deg=grade).to_dict(), want)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_optimum_equals_cli(cli: Any, vehicle: str) -> None:
    for grade in [-10, -5, 0, 0.3, 5]:
        want = cli.json("optimum", "--vehicle", vehicle, "--grade-deg", str(grade))
        got = ev.optimum(ev.Vehicle.load(vehicle), grade_deg=grade)
        same(got.to_dict(), want)
        assert len(got.curve) == 120 and got.curve[0].speed_kmh == 1.0
    want = cli.json("optimum", "--vehicle", vehicle, "--grade-deg", "-3", "--speed-kmh", "10:90:2.5")
    same(ev.optimum(vehicle, grade_deg=-3, speed_kmh=(10, 90, 2.5)).to_dict(), want)
    same(ev.optimum(vehicle, grade_deg=-3, speed_kmh="10:90:2.5").to_dict(), want)


@pytest.mark.parametrize("strategy", ["limits", "eco:240", "constant:88.5"])
def test_route_equals_cli(cli: Any, strategy: str) -> None:
    want = cli.json("route", "--vehicle", "iwm-aev", "--route", "la-rosamond", "--strategy", strategy)
    same(ev.drive_route("iwm-aev", "la-rosamond", strategy=strategy).to_dict(), want)


def test_route_options_equal_cli(cli: Any) -> None:
    args = ["--segment-m", "250", "--accel-mps2", "0.8", "--flying", "--max-speed-kmh", "110"]
    want = cli.json("route", "--vehicle", "baseline-ev", "--route", "la-rosamond", *args)
    got = ev.drive_route(
        "baseline-ev", "la-rosamond", segment_m=250, accel_mps2=0.8, flying=True, max_speed_kmh=110
    )
    same(got.to_dict(), want)


def test_route_default_strategy_equals_cli(cli: Any) -> None:
    # No strategy: limits on a route with speed limits, constant:80 on ridge-loop (none).
    for route in ["la-rosamond", "ridge-loop"]:
        want = cli.json("route", "--vehicle", "iwm-aev", "--route", route)
        same(ev.drive_route("iwm-aev", route).to_dict(), want)


def _chargers_file(tmp_path: Any) -> Any:
    """A side file of two chargers on la-rosamond (positions and powers made up for the test)."""
    p = tmp_path / "chargers.csv"
    p.write_text("distance_km,power_kw,name\n80,50,north\n160,120,\n")
    return p


def test_route_charger_options_equal_cli(cli: Any, tmp_path: Any) -> None:
    chargers = _chargers_file(tmp_path)
    base = ["route", "--vehicle", "iwm-aev", "--route", "la-rosamond", "--strategy", "constant:88.5"]
    want = cli.json(*base, "--chargers", str(chargers), "--charge-to", "0.9", "--reserve", "0.15")
    got = ev.drive_route(
        "iwm-aev", "la-rosamond", strategy="constant:88.5",
        chargers=chargers, charge_to=0.9, reserve=0.15,
    ).to_dict()
    same(got, want)
    # The side file's chargers were used: without them the trip stops at an empty battery.
    assert got["completed"] and [c["at_km"] for c in got["charging_stops"]] == [80.0, 160.0]
    assert got["options"]["charge_to_soc"] == 0.9 and got["options"]["reserve_soc"] == 0.15
    opts = ev.RouteOptions(chargers=str(chargers), charge_to=0.9, reserve=0.15)
    got = ev.drive_route("iwm-aev", "la-rosamond", strategy="constant:88.5", options=opts)
    same(got.to_dict(), want)
    # Going on past an empty battery.
    want = cli.json(*base, "--past-empty")
    got = ev.drive_route(
        "iwm-aev", "la-rosamond", strategy="constant:88.5", past_empty=True
    ).to_dict()
    same(got, want)
    assert got["completed"] and got["final_soc"] < 0


def test_compare_charger_options_equal_cli(cli: Any, tmp_path: Any) -> None:
    chargers = _chargers_file(tmp_path)
    want = cli.json(
        "compare", "--vehicles", "baseline-ev,iwm-aev", "--route", "la-rosamond",
        "--strategy", "constant:88.5", "--chargers", str(chargers), "--charge-to", "0.95",
        "--segment-m", "200",
    )
    got = ev.compare(
        ["baseline-ev", "iwm-aev"], route="la-rosamond", strategy="constant:88.5",
        options=ev.RouteOptions(segment_m=200), chargers=chargers, charge_to=0.95,
    )
    same(got.to_dict(), want)


def test_compare_equals_cli(cli: Any) -> None:
    want = cli.json("compare", "--vehicles", "baseline-ev,iwm-aev", "--cycle", "udds")
    same(ev.compare(["baseline-ev", "iwm-aev"], cycle="udds").to_dict(), want)
    want = cli.json(
        "compare", "--vehicles", "baseline-ev,iwm-aev", "--route", "la-rosamond",
        "--strategy", "constant:88.5,paper",
    )
    got = ev.compare(
        [ev.Vehicle.load("baseline-ev"), "iwm-aev"], route="la-rosamond",
        strategy="constant:88.5,paper",
    )
    same(got.to_dict(), want)


ERRORS = [
    (
        lambda: ev.Vehicle.load("no-such-car"),
        ["vehicle", "--vehicle", "no-such-car"],
        ev.VehicleError,
    ),
    (
        lambda: ev.Cycle.load("no-such-cycle"),
        ["cycle", "--vehicle", "iwm-aev", "--cycle", "no-such-cycle"],
        ev.CycleError,
    ),
    (
        lambda: ev.simulate_cycle("iwm-aev", "./missing.csv"),
        ["cycle", "--vehicle", "iwm-aev", "--cycle", "./missing.csv"],
        ev.CycleError,
    ),
    (
        lambda: ev.steady("iwm-aev", speed_kmh=0),
        ["steady", "--vehicle", "iwm-aev", "--speed-kmh", "0"],
        ev.ArgumentError,
    ),
    (
        lambda: ev.steady("iwm-aev", speed_kmh=50, grade_deg=95),
        ["steady", "--vehicle", "iwm-aev", "--speed-kmh", "50", "--grade-deg", "95"],
        ev.ArgumentError,
    ),
    (
        lambda: ev.optimum("iwm-aev", grade_deg=0, speed_kmh="1:x:1"),
        ["optimum", "--vehicle", "iwm-aev", "--grade-deg", "0", "--speed-kmh", "1:x:1"],
        ev.ArgumentError,
    ),
    (
        lambda: ev.optimum("iwm-aev", grade_deg=0, speed_kmh=(50, 10, 1)),
        ["optimum", "--vehicle", "iwm-aev", "--grade-deg", "0", "--speed-kmh", "50:10:1"],
        ev.ArgumentError,
    ),
    (
        lambda: ev.drive_route("iwm-aev", "la-rosamond", strategy="warp:9"),
        ["route", "--vehicle", "iwm-aev", "--route", "la-rosamond", "--strategy", "warp:9"],
        ev.RouteError,
    ),
    (
        lambda: ev.drive_route("iwm-aev", "nowhere"),
        ["route", "--vehicle", "iwm-aev", "--route", "nowhere"],
        ev.RouteError,
    ),
    (
        lambda: ev.drive_route("iwm-aev", "la-rosamond", charge_to=1.2),
        ["route", "--vehicle", "iwm-aev", "--route", "la-rosamond", "--charge-to", "1.2"],
        ev.RouteError,
    ),
    (
        lambda: ev.drive_route("iwm-aev", "la-rosamond", chargers="./missing-chargers.csv"),
        ["route", "--vehicle", "iwm-aev", "--route", "la-rosamond",
         "--chargers", "./missing-chargers.csv"],
        ev.RouteError,
    ),
    (
        lambda: ev.Plan.load("no-such-plan"),
        ["batch", "--plan", "no-such-plan"],
        ev.PlanError,
    ),
    (
        lambda: ev.compare(["iwm-aev"], cycle="udds"),
        ["compare", "--vehicles", "iwm-aev", "--cycle", "udds"],
        ev.ArgumentError,
    ),
]


@pytest.mark.parametrize("case", range(len(ERRORS)))
def test_errors_carry_the_cli_message(cli: Any, case: int) -> None:
    call, args, kind = ERRORS[case]
    with pytest.raises(kind) as info:
        call()
    assert isinstance(info.value, ev.InputError) and isinstance(info.value, ValueError)
    assert str(info.value) == cli.error(*args)


def test_parameter_error_carries_the_cli_message(cli: Any, tmp_path: Any) -> None:
    plan = tmp_path / "bad.toml"
    plan.write_text(
        'vehicles = ["iwm-aev"]\ncycles = ["udds"]\n[parameters]\n"powertrain.gear_ratio" = 2\n'
    )
    with pytest.raises(ev.PlanError) as info:
        ev.Plan.load(str(plan))
    assert str(info.value) == cli.error("batch", "--plan", str(plan))


def test_reproduce_equals_cli(cli: Any, tmp_path: Any) -> None:
    want = cli.json("reproduce", "--out", str(tmp_path / "cli"))
    got = ev.reproduce(out=tmp_path / "py")
    same(got, want)
    assert (tmp_path / "py" / "report.html").exists()
    names = sorted(p.name for p in (tmp_path / "py").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "cli").iterdir())


def small_motor_vehicle(tmp_path: Any, kw_per_motor: float) -> str:
    """The iwm-aev with `kw_per_motor` of peak power per motor (a vehicle file in tmp_path)."""
    root = Path(__file__).resolve().parents[3]
    motors = root / "data" / "motors"
    motor = (motors / "pd18-adjusted.toml").read_text()
    motor = motor.replace("peak_power_kw = 64", f"peak_power_kw = {kw_per_motor}")
    motor = motor.replace('map_csv = "', f'map_csv = "{motors.as_posix()}/')
    (tmp_path / "small.toml").write_text(motor)
    vehicle = (root / "data" / "vehicles" / "iwm-aev.toml").read_text()
    vehicle = vehicle.replace('motor = "pd18-adjusted"', 'motor = "small.toml"')
    path = tmp_path / "iwm-aev-20kw.toml"
    path.write_text(vehicle)
    return str(path)


@pytest.mark.parametrize("limits", ["flag", "enforce"])
@pytest.mark.parametrize("command", ["cycle", "route"])
def test_limits_equal_cli(cli: Any, tmp_path: Any, command: str, limits: str) -> None:
    vehicle = small_motor_vehicle(tmp_path, 10.0)
    if command == "cycle":
        want = cli.json("cycle", "--vehicle", vehicle, "--cycle", "us06", "--limits", limits)
        got = ev.simulate_cycle(vehicle, "us06", limits=limits).to_dict()
    else:
        route = ("--route", "la-rosamond", "--limits", limits)
        want = cli.json("route", "--vehicle", vehicle, *route)
        got = ev.drive_route(vehicle, "la-rosamond", limits=limits).to_dict()
    same(got, want)
    assert ("limits" in got) == (limits == "enforce")
    if command == "cycle" and limits == "enforce":
        # 20 kW of motor power cannot follow US06: the vehicle falls behind, within 20 kW.
        report = got["limits"]
        assert report["trace_missed"] and report["max_speed_deficit_kmh"] > 10.0, report
        assert report["max_motor_power_w"] <= 20_000.0 * (1 + 1e-9), report
        assert got["kernel"] == "general"
    elif command == "cycle":
        assert got["steps_outside_envelope"] > 0


def test_unknown_limits_is_an_argument_error() -> None:
    with pytest.raises(ev.ArgumentError, match="limits: unknown limits `clip`"):
        ev.simulate_cycle("iwm-aev", "udds", limits="clip")
    with pytest.raises(ev.ArgumentError, match="limits"):
        ev.drive_route("iwm-aev", "la-rosamond", limits="clip")
