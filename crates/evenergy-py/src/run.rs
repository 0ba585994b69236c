//! The simulations, each returning the JSON the CLI prints for `--format json` (built here
//! from the same library result types and the same keys, so `to_dict()` equals the CLI's
//! output key for key and float for float). The GIL is released while the model runs.

use crate::errors;
use crate::objects::{cycle_arg, vehicle_arg};
use crate::trace::TraceColumns;
use evenergy::cycle::Cycle;
use evenergy::route::{Charger, GpxOptions, Route, RouteError, RouteOptions, Strategy};
use evenergy::sim::{
    optimum, run_route_limited, simulate_cycle_checked, speed_range, steady, CycleOptions, Drive,
    KernelRequest, Limits, Trace,
};
use evenergy::study::compare::{compare_cycle, compare_route_split, VEHICLE_STEPS};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use serde_json::{json, Value};
use std::path::PathBuf;

fn to_json(v: &Value) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// A result as JSON, after the finite-output invariant ([`evenergy::finite`]).
fn value<T: serde::Serialize>(v: &T) -> PyResult<Value> {
    evenergy::finite::check_finite(v, || "result".into()).map_err(errors::sim)?;
    serde_json::to_value(v).map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// `limits` as `--limits` takes it (`flag` or `enforce`).
fn limits_arg(limits: &str) -> PyResult<Limits> {
    limits
        .parse()
        .map_err(|e: String| errors::argument(format!("limits: {e}")))
}

/// `cycle --format json [--limits L]`, and the trace as numpy columns when asked.
#[pyfunction]
#[pyo3(signature = (vehicle, cycle, trace=false, grade_pct=None, strict=false, limits="flag"))]
pub fn simulate_cycle_json<'py>(
    py: Python<'py>,
    vehicle: &Bound<'py, PyAny>,
    cycle: &Bound<'py, PyAny>,
    trace: bool,
    grade_pct: Option<f64>,
    strict: bool,
    limits: &str,
) -> PyResult<(String, Option<Bound<'py, PyDict>>)> {
    let limits = limits_arg(limits)?;
    let v = vehicle_arg(py, vehicle)?;
    let c = cycle_arg(py, cycle)?;
    let opts = match grade_pct {
        Some(g) => CycleOptions::with_grade(g / 100.0).map_err(errors::sim)?,
        None => CycleOptions::default(),
    };
    let (r, report, steps, choice) = py.detach(|| {
        let drive = Drive::from_arc(v.clone());
        let mut steps = Trace::default();
        let (r, report, choice) = simulate_cycle_checked(
            &drive,
            &c,
            opts,
            limits,
            KernelRequest::Auto,
            trace.then_some(&mut steps),
        );
        (r, report, trace.then(|| TraceColumns::new(steps)), choice)
    });
    if strict && r.steps_outside_envelope > 0 {
        return Err(errors::argument(format!(
            "{} steps of {} on {} are outside the motor envelope (worst {:.1} N·m, {:.0} rpm over)",
            r.steps_outside_envelope,
            v.name(),
            c.name(),
            r.max_torque_excess_nm,
            r.max_speed_excess_rpm
        )));
    }
    let trace = steps.map(|t| t.into_numpy(py)).transpose()?;
    // The CLI's `cycle --format json` keys: the kernel and why it fell back.
    let mut j = value(&r)?;
    j["kernel"] = choice.kernel.as_str().into();
    if let Some(why) = &choice.fallback {
        j["kernel_fallback"] = why.as_str().into();
    }
    if let Some(report) = report {
        j["limits"] = value(&report)?;
    }
    Ok((to_json(&j)?, trace))
}

/// `steady --format json`.
#[pyfunction]
#[pyo3(signature = (vehicle, speed_kmh, grade_deg=0.0))]
pub fn steady_json(
    py: Python<'_>,
    vehicle: &Bound<'_, PyAny>,
    speed_kmh: f64,
    grade_deg: f64,
) -> PyResult<String> {
    let v = vehicle_arg(py, vehicle)?;
    let r = py
        .detach(|| steady(&Drive::from_arc(v.clone()), speed_kmh, grade_deg))
        .map_err(errors::sim)?;
    let mut j = value(&r)?;
    j["provisional_map"] = v.is_provisional().into();
    to_json(&j)
}

/// A speed grid as the CLI reads `--speed-kmh`: `"MIN:MAX:STEP"`, or a tuple of one to
/// three numbers.
fn speed_grid(obj: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
    if let Ok(s) = obj.cast::<PyString>() {
        let s: String = s.extract()?;
        let s = s.as_str();
        let parts: Vec<&str> = s.split(':').collect();
        let num = |p: &str| -> PyResult<f64> {
            p.trim().parse::<f64>().map_err(|_| {
                errors::argument(format!("`{p}` in speed range `{s}` is not a number"))
            })
        };
        return match parts.as_slice() {
            [a] => {
                let v = num(a)?;
                Ok((v, v, 1.0))
            }
            [a, b] => Ok((num(a)?, num(b)?, 1.0)),
            [a, b, c] => Ok((num(a)?, num(b)?, num(c)?)),
            _ => Err(errors::argument(format!(
                "speed range `{s}` must be MIN:MAX:STEP"
            ))),
        };
    }
    if let Ok(v) = obj.extract::<f64>() {
        return Ok((v, v, 1.0));
    }
    let v: Vec<f64> = obj.extract()?;
    match v.as_slice() {
        [a] => Ok((*a, *a, 1.0)),
        [a, b] => Ok((*a, *b, 1.0)),
        [a, b, c] => Ok((*a, *b, *c)),
        _ => Err(errors::argument(format!(
            "speed range {v:?} must be (MIN, MAX, STEP)"
        ))),
    }
}

/// `optimum --format json`.
#[pyfunction]
#[pyo3(signature = (vehicle, grade_deg, speed_kmh=None))]
pub fn optimum_json(
    py: Python<'_>,
    vehicle: &Bound<'_, PyAny>,
    grade_deg: f64,
    speed_kmh: Option<&Bound<'_, PyAny>>,
) -> PyResult<String> {
    let (lo, hi, step) = match speed_kmh {
        Some(s) => speed_grid(s)?,
        None => (1.0, 120.0, 1.0),
    };
    let v = vehicle_arg(py, vehicle)?;
    let range = speed_range(lo, hi, step).map_err(errors::sim)?;
    let r = py
        .detach(|| optimum(&Drive::from_arc(v.clone()), grade_deg, range))
        .map_err(errors::sim)?;
    let mut j = value(&r.best)?;
    j["objective"] = r.objective.into();
    j["infeasible_points"] = r.infeasible_points.into();
    j["provisional_map"] = v.is_provisional().into();
    j["curve"] = value(&r.curve)?;
    to_json(&j)
}

/// The route options of the CLI (`evenergy route --help`, the flags shared by `route` and
/// `compare`), one key each, as `evenergy.RouteOptions` hands them over (every key given;
/// the defaults are that class's).
#[derive(Clone, Debug, FromPyObject)]
#[pyo3(from_item_all)]
pub struct RouteOpts {
    pub segment_m: f64,
    pub accel_mps2: f64,
    pub decel_mps2: f64,
    pub max_speed_kmh: f64,
    pub speed_step_kmh: f64,
    pub flying: bool,
    pub charge_to: f64,
    pub reserve: f64,
    pub past_empty: bool,
    pub chargers: Option<PathBuf>,
    pub gpx_sigma_m: f64,
    pub gpx_hysteresis_m: f64,
    pub gpx_median_m: f64,
}

impl RouteOpts {
    /// The library's options, checked by its builder (same messages as the CLI).
    fn options(&self) -> Result<RouteOptions, RouteError> {
        Ok(RouteOptions::default()
            .with_segment_length_m(self.segment_m)?
            .with_accel_mps2(self.accel_mps2)?
            .with_decel_mps2(self.decel_mps2)?
            .with_max_speed_kmh(self.max_speed_kmh)?
            .with_eco_speed_step_kmh(self.speed_step_kmh)?
            .with_charge_to_soc(self.charge_to)?
            .with_reserve_soc(self.reserve)?
            .with_rest_at_ends(!self.flying)
            .with_stop_when_empty(!self.past_empty))
    }

    /// The route (built-in name or path), with the chargers of the side file added.
    fn route(&self, name_or_path: &str) -> Result<Route, RouteError> {
        let gpx = GpxOptions {
            median_window_m: self.gpx_median_m,
            sigma_m: self.gpx_sigma_m,
            hysteresis_m: self.gpx_hysteresis_m,
            ..GpxOptions::default()
        };
        let r = Route::resolve(name_or_path, &gpx)?;
        match &self.chargers {
            Some(p) => r.with_chargers(Charger::from_path(p)?),
            None => Ok(r),
        }
    }
}

/// `route --format json [--limits L]`, and the per-segment records (the rows of `route
/// --csv`) as JSON. `strategy` `None`: the CLI's default for the route (`limits` when it has
/// speed limits).
#[pyfunction]
#[pyo3(signature = (vehicle, route, strategy, options, limits="flag"))]
pub fn route_json(
    py: Python<'_>,
    vehicle: &Bound<'_, PyAny>,
    route: &str,
    strategy: Option<&str>,
    options: RouteOpts,
    limits: &str,
) -> PyResult<(String, String)> {
    let limits = limits_arg(limits)?;
    let strategy = strategy
        .map(Strategy::parse)
        .transpose()
        .map_err(errors::route)?;
    let opts = options.options().map_err(errors::route)?;
    let v = vehicle_arg(py, vehicle)?;
    let (r, run, report) = py
        .detach(|| {
            let r = options.route(route)?;
            let strategy = strategy.unwrap_or_else(|| Strategy::default_for(&r));
            let (run, report) =
                run_route_limited(&Drive::from_arc(v.clone()), &r, &strategy, &opts, limits)?;
            Ok((r, run, report))
        })
        .map_err(errors::route)?;
    let mut j = value(&run.result)?;
    if limits == Limits::Enforce {
        j["limits"] = value(&report)?;
    }
    j["eco"] = value(&run.eco)?;
    j["smoothing"] = value(&r.smoothing())?;
    j["options"] = value(&opts)?;
    Ok((to_json(&j)?, to_json(&value(&run.segments)?)?))
}

/// `compare --format json`, on a cycle or on a route (`options` are used on a route only).
#[pyfunction]
#[pyo3(signature = (vehicles, cycle, route, strategy, options))]
pub fn compare_json(
    py: Python<'_>,
    vehicles: Vec<Bound<'_, PyAny>>,
    cycle: Option<&Bound<'_, PyAny>>,
    route: Option<&str>,
    strategy: &str,
    options: RouteOpts,
) -> PyResult<String> {
    let [va, vb] = vehicles.as_slice() else {
        return Err(errors::argument(format!(
            "--vehicles takes exactly two vehicles `A,B`, got {}",
            vehicles.len()
        )));
    };
    if cycle.is_some() && route.is_some() {
        return Err(errors::argument("give either a cycle or a route, not both"));
    }
    let (va, vb) = (vehicle_arg(py, va)?, vehicle_arg(py, vb)?);
    if let Some(c) = cycle {
        let cycle: std::sync::Arc<Cycle> = cycle_arg(py, c)?;
        let cmp = py.detach(|| compare_cycle(&va, &vb, &cycle));
        cmp.check_finite().map_err(errors::sim)?;
        let at = &cmp.attribution;
        return to_json(&json!({
            "cycle": cycle.name(),
            "a": cmp.a,
            "b": cmp.b,
            "a_wh_per_km": at.a_wh_per_km,
            "b_wh_per_km": at.b_wh_per_km,
            "total_delta_wh_per_km": at.total_delta_wh_per_km,
            "total_delta_pct": 100.0 * at.total_delta_wh_per_km / at.a_wh_per_km,
            "order": VEHICLE_STEPS,
            "attribution": at.steps,
        }));
    }
    let Some(route_name) = route else {
        return Err(errors::argument("give --cycle C or --route R"));
    };
    let (sa, sb) = Strategy::parse_pair(strategy).map_err(errors::route)?;
    let opts = options.options().map_err(errors::route)?;
    let (route, both) = py
        .detach(|| {
            let route = options.route(route_name)?;
            let both = compare_route_split(&va, &vb, &route, &sa, &sb, &opts)?;
            Ok((route, both))
        })
        .map_err(errors::route)?;
    to_json(&value(&both.report(route.name(), &sa, &sb))?)
}

/// `reproduce --out OUT --format json`: regenerate the paper into `out` and return the
/// summary rows.
#[pyfunction]
pub fn reproduce_json(py: Python<'_>, out: std::path::PathBuf) -> PyResult<String> {
    let rep = py
        .detach(|| evenergy::study::reproduce::reproduce(&|_| {}))
        .map_err(|e| {
            errors::InputError::new_err(format!("running the model: {}", errors::message(&e)))
        })?;
    py.detach(|| evenergy_report::write_report(&rep, &out, &|_| {}))
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(errors::message(&e)))?;
    to_json(&value(&rep.summary)?)
}
