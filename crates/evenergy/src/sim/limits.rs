//! Limits on a drive cycle: flagged (the paper's and today's behaviour: the trace is followed
//! and out-of-envelope steps are counted) or enforced (as FASTSim does: the vehicle falls
//! behind the trace where it cannot follow it and catches up at its limits).
//!
//! Under [`Limits::Enforce`] a motoring step must keep
//! * each motor's torque within its envelope at its speed (and the speed within the maximum),
//! * the battery's terminal power (`traction eta_d + auxiliaries`) within
//!   `max_discharge_power_kw` when the battery declares it,
//! * the wheel force within `mu` times the driven axles' load when the vehicle has a
//!   `[chassis]` table (see [`crate::vehicle::Chassis`]).
//!
//! A step that would break one is driven at the highest end speed that keeps them all (found
//! by bisection, 48 halvings); the next step again aims at the trace speed. Braking is always
//! possible: the motors' braking share is capped by their envelope
//! ([`Drive::with_enforced_limits`]) and by the charge limit, the friction brakes take the
//! rest. Energy per km is per distance actually driven.

use super::cycle::{CycleOptions, CycleResult};
use super::kernel::{simulate_cycle_with, Kernel, KernelChoice, KernelRequest};
use super::ledger::{EnvelopeTally, Ledger};
use super::step::{Drive, DriveState, OperatingState};
use super::trace::Trace;
use crate::cycle::Cycle;
use crate::road_load::slope_from_grade;

/// How a run treats the vehicle's limits.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Limits {
    /// Follow the trace; count the steps outside the motor envelope.
    #[default]
    Flag,
    /// Never exceed a limit; fall behind the trace instead.
    Enforce,
}

impl std::str::FromStr for Limits {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "flag" => Ok(Limits::Flag),
            "enforce" => Ok(Limits::Enforce),
            other => Err(format!("unknown limits `{other}`: use flag or enforce")),
        }
    }
}

/// A speed deficit below this, km/h, is following the trace (bisection and rounding).
pub const TRACE_TOLERANCE_KMH: f64 = 0.01;

/// How the run kept to the trace.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct LimitReport {
    /// Flag or enforce.
    pub limits: Limits,
    /// True when the vehicle fell behind the trace by more than [`TRACE_TOLERANCE_KMH`].
    pub trace_missed: bool,
    /// Largest deficit of the vehicle's speed below the trace, km/h.
    pub max_speed_deficit_kmh: f64,
    /// Trace distance minus distance driven, km.
    pub distance_shortfall_km: f64,
    /// Time spent below the trace speed, s.
    pub time_below_trace_s: f64,
    /// Steps whose end speed a limit cut.
    pub steps_limited: usize,
    /// Largest mechanical power at the motor shafts, all motors, W (motoring or braking).
    pub max_motor_power_w: f64,
}

/// A cycle result with how it kept to the trace.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LimitedCycleResult {
    /// The totals (per km of distance driven).
    #[serde(flatten)]
    pub result: CycleResult,
    /// The trace report.
    pub limits: LimitReport,
}

/// A drive cycle as `evenergy cycle` runs it: under `limits`, with the kernel `request`
/// allows, and a per-step trace when one is given. Enforced limits and a trace run the
/// general step, and the choice says so. The result, the limit report (under `Enforce`
/// only) and the kernel that ran.
pub fn simulate_cycle_checked(
    drive: &Drive,
    cycle: &Cycle,
    options: CycleOptions,
    limits: Limits,
    request: KernelRequest,
    trace: Option<&mut Trace>,
) -> (CycleResult, Option<LimitReport>, KernelChoice) {
    if limits == Limits::Flag && trace.is_none() {
        let (r, choice) = simulate_cycle_with(drive, cycle, options, request);
        return (r, None, choice);
    }
    let why = if limits == Limits::Enforce {
        "--limits enforce"
    } else {
        "a per-step trace was asked for"
    };
    let run = simulate_cycle_limited(drive, cycle, options, limits, trace);
    let choice = KernelChoice {
        kernel: Kernel::General,
        fallback: Some(why.to_string()),
    };
    let report = (limits == Limits::Enforce).then_some(run.limits);
    (run.result, report, choice)
}

/// True when a motoring step keeps every limit (braking and balanced always do).
fn within_limits(drive: &Drive, s: &OperatingState, accel_mps2: f64, cos_theta: f64) -> bool {
    if s.state != DriveState::Motoring {
        return true;
    }
    let v = drive.vehicle();
    if !s.motor.in_envelope() {
        return false;
    }
    if let Some(max) = v.battery.max_discharge_power_w {
        if s.traction_power_w * v.battery.discharge_efficiency + s.aux_power_w > max {
            return false;
        }
    }
    if let Some(ch) = &v.chassis {
        let f = s.forces.total_n();
        if f > ch.max_force_n(v.mass.vehicle_mass_kg, accel_mps2, cos_theta) {
            return false;
        }
    }
    true
}

/// Simulate a drive cycle under `limits`. `Flag` is [`super::simulate_cycle`] with an empty
/// report; `Enforce` drives as the module documentation says.
pub fn simulate_cycle_limited(
    drive: &Drive,
    cycle: &Cycle,
    options: CycleOptions,
    limits: Limits,
    mut trace: Option<&mut Trace>,
) -> LimitedCycleResult {
    let mut report = LimitReport {
        limits,
        ..LimitReport::default()
    };
    if limits == Limits::Flag {
        let result = super::simulate_cycle(drive, cycle, options, trace);
        return LimitedCycleResult {
            result,
            limits: report,
        };
    }
    let enforced;
    let drive = if drive.limits_enforced() {
        drive
    } else {
        enforced = drive.clone().with_enforced_limits();
        &enforced
    };
    let (t, v, g) = (&cycle.time_s, &cycle.speed_mps, &cycle.grade);
    let mut ledger = Ledger::default();
    let mut envelope = EnvelopeTally::default();
    let mut speed = v.first().copied().unwrap_or(0.0);
    let mut trace_m = 0.0;
    for i in 1..t.len().min(v.len()).min(g.len()) {
        let dt = t[i] - t[i - 1];
        let grade = options.grade_override().unwrap_or(g[i]);
        let (sin_t, cos_t) = slope_from_grade(grade);
        let target = v[i];
        let at = |v1: f64| {
            let vm = 0.5 * (speed + v1);
            let a = (v1 - speed) / dt;
            (drive.step(vm, a, sin_t, cos_t), vm, a)
        };
        let (mut s, mut vm, mut a) = at(target);
        let mut end = target;
        if !within_limits(drive, &s, a, cos_t) {
            report.steps_limited += 1;
            let (mut lo, mut hi) = (0.0, target);
            for _ in 0..48 {
                let mid = 0.5 * (lo + hi);
                let (sm, _, am) = at(mid);
                if within_limits(drive, &sm, am, cos_t) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            end = lo;
            (s, vm, a) = at(lo);
        }
        ledger.add(&s, dt, vm * dt);
        envelope.add(&s);
        report.max_motor_power_w = report.max_motor_power_w.max(s.motor_shaft_power_w.abs());
        trace_m += 0.5 * (v[i] + v[i - 1]) * dt;
        let deficit_kmh = (target - end) * 3.6;
        report.max_speed_deficit_kmh = report.max_speed_deficit_kmh.max(deficit_kmh);
        if deficit_kmh > TRACE_TOLERANCE_KMH {
            report.time_below_trace_s += dt;
        }
        if let Some(tr) = trace.as_deref_mut() {
            tr.push(t[i], vm * 3.6, a, grade, &s);
        }
        speed = end;
    }
    report.trace_missed = report.max_speed_deficit_kmh > TRACE_TOLERANCE_KMH;
    report.distance_shortfall_km = (trace_m - ledger.distance_m) / 1000.0;
    LimitedCycleResult {
        result: CycleResult::from_ledger(cycle, drive, &ledger, &envelope),
        limits: report,
    }
}

/// Boundary speeds of a route that keep every limit (see the module documentation): a
/// forward pass that lowers each end speed a limit cuts to the highest feasible one, and the
/// report of how far the drive fell below the profile. On a route the distance is the
/// route's, so `distance_shortfall_km` is 0 and the vehicle arrives later instead.
pub fn enforce_profile(
    drive: &Drive,
    course: &crate::route::Course,
    speeds_mps: &[f64],
) -> (Vec<f64>, LimitReport) {
    let enforced;
    let drive = if drive.limits_enforced() {
        drive
    } else {
        enforced = drive.clone().with_enforced_limits();
        &enforced
    };
    let mut report = LimitReport {
        limits: Limits::Enforce,
        ..LimitReport::default()
    };
    let mut out = speeds_mps.to_vec();
    // Lowest end speed tried: a segment must be driven at some speed.
    const MIN_MPS: f64 = 1e-3;
    for (k, seg) in course.segments.iter().enumerate() {
        let (Some(&v1), Some(&v2)) = (out.get(k), speeds_mps.get(k + 1)) else {
            break;
        };
        let at = |v_end: f64| {
            let vm = 0.5 * (v1 + v_end);
            let a = (v_end * v_end - v1 * v1) / (2.0 * seg.length_m);
            (drive.step(vm, a, seg.sin_theta, seg.cos_theta), a)
        };
        let (s, a) = at(v2);
        let mut end = v2;
        if !within_limits(drive, &s, a, seg.cos_theta) {
            report.steps_limited += 1;
            let (mut lo, mut hi) = (if v1 > 0.0 { 0.0 } else { MIN_MPS.min(v2) }, v2);
            for _ in 0..48 {
                let mid = 0.5 * (lo + hi);
                let (sm, am) = at(mid);
                if within_limits(drive, &sm, am, seg.cos_theta) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            end = lo;
        }
        let (s, _) = at(end);
        report.max_motor_power_w = report.max_motor_power_w.max(s.motor_shaft_power_w.abs());
        let deficit_kmh = (v2 - end) * 3.6;
        report.max_speed_deficit_kmh = report.max_speed_deficit_kmh.max(deficit_kmh);
        if deficit_kmh > TRACE_TOLERANCE_KMH {
            report.time_below_trace_s += 2.0 * seg.length_m / (v1 + end);
        }
        out[k + 1] = end;
    }
    report.trace_missed = report.max_speed_deficit_kmh > TRACE_TOLERANCE_KMH;
    (out, report)
}

/// Drive a route with a strategy under `limits`: `Flag` is [`crate::route::run_route`] with an
/// empty report; `Enforce` lowers the strategy's speed profile where a limit cuts it
/// ([`enforce_profile`]) and drives that.
pub fn run_route_limited(
    drive: &Drive,
    route: &crate::route::Route,
    strategy: &crate::route::Strategy,
    opts: &crate::route::RouteOptions,
    limits: Limits,
) -> Result<(crate::route::RouteRun, LimitReport), crate::route::RouteError> {
    if limits == Limits::Flag {
        let run = crate::route::run_route(drive, route, strategy, opts)?;
        return Ok((
            run,
            LimitReport {
                limits,
                ..LimitReport::default()
            },
        ));
    }
    let course = crate::route::Course::new(route, opts)?;
    let (speeds, eco) = crate::route::speed_profile(drive, &course, strategy, opts)?;
    let (speeds, report) = enforce_profile(drive, &course, &speeds);
    let enforced = drive.clone().with_enforced_limits();
    let (mut result, segments) = crate::route::simulate_profile(&enforced, &course, &speeds, opts)?;
    result.strategy = strategy.to_string();
    Ok((
        crate::route::RouteRun {
            result,
            segments,
            eco,
        },
        report,
    ))
}
