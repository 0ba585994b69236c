//! Two driven axles: each compiled as a one-axle [`Drive`], the wheel force split between
//! them by the vehicle's [`Allocation`].
//!
//! For `optimal`, building the drive tabulates over speed (1 m/s steps up to the slower
//! axle's top speed) and demanded wheel force (129 points across both axles' peak force,
//! motoring and braking) the front share, out of 0, 1/20, ..., 1, that draws the least
//! battery power there (the equal split unless another share draws less by more than
//! 1e-9 W). A step looks the nearest grid point up and uses its share: a table read and the
//! two axles' evaluations, no search. Between grid points the tabulated share can draw a
//! little more than the equal split would at that step; over every built-in cycle `optimal`
//! uses less energy than `equal` (`tests/axles.rs`). The auxiliaries, the same at every
//! share, are left out of the comparison, and the table is kept by both axles' constants
//! (`Drive::axle_constants`): drives that differ only in what sets the demand (mass, road
//! load, auxiliaries), as a batch's runs do, tabulate once.
//!
//! The auxiliaries are charged once (on the front axle); both axles' motors spin. The
//! reported motor speed, torque and efficiency are the front axle's; the envelope check is
//! the worse of the two. The regeneration and battery charge limits apply to each axle's
//! share separately (a simplification: the sum may exceed the limit by up to the share of
//! the second axle).

use super::step::{AxleConstants, Drive, OperatingState, BALANCE_TOL_N};
use crate::powertrain::{Allocation, Axle, OperatingPoint};
use crate::road_load::Forces;
use crate::vehicle::Vehicle;
use std::sync::{Arc, Mutex};

/// Front shares tried when building the `optimal` table.
const SHARES: usize = 21;
/// Demand points of the `optimal` table (odd: 0 N is a point).
const FORCE_POINTS: usize = 129;
/// Speed step of the `optimal` table, m/s.
const SPEED_STEP_MPS: f64 = 1.0;

/// `optimal` tables kept for reuse; the oldest is dropped beyond this many.
const TABLE_CACHE_ENTRIES: usize = 8;

/// An `optimal` table and its grid.
#[derive(Debug, PartialEq)]
struct Table {
    /// Front share per (speed index, force index), row-major by speed.
    shares: Vec<f32>,
    /// Speed points (1 m/s apart from 0).
    speeds: usize,
    /// Force points per N (`(FORCE_POINTS / 2) / max_force_n`): a product per step, not a
    /// quotient.
    points_per_n: f64,
}

impl Table {
    /// The tabulated front share at speed `v` and demand `f`.
    #[inline(always)]
    fn share(&self, f: f64, v: f64) -> f64 {
        let half = (FORCE_POINTS / 2) as f64;
        // Nearest grid point: `x + 0.5` truncated (the cast saturates below zero), which is
        // `round` for these non-negative and clamped values without a call into libm on
        // processors without SSE4.1's rounding instruction.
        // (`as u32` saturates as `as usize` does, and converts in fewer instructions.)
        let i = ((v / SPEED_STEP_MPS + 0.5) as u32 as usize).min(self.speeds - 1);
        let j = ((f * self.points_per_n + half + 0.5) as u32 as usize).min(FORCE_POINTS - 1);
        f64::from(self.shares[i * FORCE_POINTS + j])
    }
}

/// What an `optimal` table depends on: the front and rear axles' constants.
type TableKey = (AxleConstants, AxleConstants);

/// The `optimal` tables built so far, by their keys (shared by every thread).
static TABLES: Mutex<Vec<(TableKey, Arc<Table>)>> = Mutex::new(Vec::new());

/// The two axles of a vehicle and their allocation.
#[derive(Debug, Clone)]
pub struct TwoAxles {
    front: Drive,
    rear: Drive,
    allocation: Allocation,
    /// `optimal`: the allocation table (shared with every drive whose axles have the same
    /// constants).
    table: Option<Arc<Table>>,
}

impl TwoAxles {
    /// Compile both axles of `vehicle` (whose powertrain has `rear`).
    pub(crate) fn new(vehicle: &Vehicle, rear: &Axle) -> Self {
        let mut fv = vehicle.clone();
        fv.powertrain.rear = None;
        let mut rv = vehicle.clone();
        rv.powertrain.rear = None;
        rv.powertrain.layout = rear.layout.clone();
        rv.powertrain.transmission_efficiency = rear.transmission_efficiency;
        // The same motor on both axles shares one `Arc`, so that both axles share their
        // prepared columns and the kernel sees them alike (`sim::kernel::prepared`). A
        // vehicle file naming one motor twice already shares it (`vehicle::file`); two equal
        // motors built apart are compared whole, once per `Drive`.
        let same = Arc::ptr_eq(&rear.motor, &vehicle.powertrain.motor)
            || *rear.motor == *vehicle.powertrain.motor;
        rv.powertrain.motor = if same {
            Arc::clone(&vehicle.powertrain.motor)
        } else {
            Arc::clone(&rear.motor)
        };
        rv.powertrain.disconnect_clutch = false;
        rv.auxiliaries.clear();
        let front = Drive::from_arc(Arc::new(fv));
        let rear_d = Drive::from_arc(Arc::new(rv));
        let mut ax = TwoAxles {
            front,
            rear: rear_d,
            allocation: vehicle.powertrain.allocation,
            table: None,
        };
        if ax.allocation == Allocation::Optimal {
            ax.table = Some(ax.cached_table());
        }
        ax
    }

    /// The same axles with limits enforced (see [`Drive::with_enforced_limits`]).
    pub(crate) fn with_enforced_limits(&self) -> Self {
        let mut ax = self.clone();
        ax.front = ax.front.clone().with_enforced_limits();
        ax.rear = ax.rear.clone().with_enforced_limits();
        ax
    }

    fn peak_force_n(d: &Drive) -> f64 {
        let v = d.vehicle();
        let p = &v.powertrain;
        p.total_peak_torque_nm() * p.layout.gear_ratio() / v.wheel_radius_m
    }

    /// The `optimal` table of these axles: from [`TABLES`] when axles with the same
    /// constants built it before (a batch that varies mass, road load or auxiliaries builds
    /// it once), else tabulated here and kept.
    fn cached_table(&self) -> Arc<Table> {
        let key = (self.front.axle_constants(), self.rear.axle_constants());
        let find = |cache: &[(TableKey, Arc<Table>)]| {
            cache
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, t)| Arc::clone(t))
        };
        let lock = || {
            TABLES
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner())
        };
        if let Some(t) = find(&lock()) {
            return t;
        }
        // Tabulated without the lock; another thread may have kept the same table meanwhile.
        let t = Arc::new(self.tabulate());
        let mut cache = lock();
        if let Some(kept) = find(&cache) {
            return kept;
        }
        if cache.len() >= TABLE_CACHE_ENTRIES {
            cache.remove(0);
        }
        cache.push((key, Arc::clone(&t)));
        t
    }

    /// Tabulate the share that draws the least battery power at each grid point. The
    /// auxiliaries are left out of the comparison: they are the same at every share.
    fn tabulate(&self) -> Table {
        let top_mps = [&self.front, &self.rear]
            .iter()
            .map(|d| d.speed_at_motor_rpm(d.vehicle().powertrain.motor.envelope.max_speed_rpm))
            .fold(f64::INFINITY, f64::min);
        let speeds = (top_mps / SPEED_STEP_MPS).ceil().max(1.0) as usize + 1;
        let max_force_n = Self::peak_force_n(&self.front) + Self::peak_force_n(&self.rear);
        let half = (FORCE_POINTS / 2) as f64;
        let drawn_w = |s: OperatingState| s.traction_power_w - s.regen_power_w;
        let mut shares = Vec::with_capacity(speeds * FORCE_POINTS);
        for i in 0..speeds {
            let v = (i as f64 * SPEED_STEP_MPS).max(0.1);
            for j in 0..FORCE_POINTS {
                let f = max_force_n * (j as f64 - half) / half;
                let equal = drawn_w(self.split(Forces::default(), f, v, 0.5));
                let mut best = (equal, 0.5);
                for k in 0..SHARES {
                    let share = k as f64 / (SHARES - 1) as f64;
                    let p = drawn_w(self.split(Forces::default(), f, v, share));
                    if p < best.0 - 1e-9 {
                        best = (p, share);
                    }
                }
                shares.push(best.1 as f32);
            }
        }
        Table {
            shares,
            speeds,
            points_per_n: half / max_force_n,
        }
    }

    /// Both axles at front share `share` of wheel force `f`.
    #[inline(always)]
    fn split(&self, forces: Forces, f: f64, v: f64, share: f64) -> OperatingState {
        let a = self.front.axle_step(forces, f * share, v);
        let b = self.rear.axle_step(forces, f * (1.0 - share), v);
        combine(a, b, f, v)
    }

    /// One operating point with the allocation applied.
    #[inline(always)]
    pub(crate) fn step(&self, forces: Forces, f: f64, v: f64) -> OperatingState {
        self.split(forces, f, v, self.share_at(f, v))
    }

    /// The front axle, compiled.
    pub(crate) fn front(&self) -> &Drive {
        &self.front
    }

    /// The rear axle, compiled.
    pub(crate) fn rear(&self) -> &Drive {
        &self.rear
    }

    /// The front share a step uses at speed `v` (m/s) and wheel force `f` (N): the
    /// allocation's fixed share, or under `optimal` the table's share at the nearest grid
    /// point (a lookup, no evaluation).
    #[inline(always)]
    pub(crate) fn share_at(&self, f: f64, v: f64) -> f64 {
        match (self.allocation, &self.table) {
            (Allocation::Fixed(x), _) => x,
            (Allocation::Optimal, Some(t)) => t.share(f, v),
            _ => 0.5,
        }
    }
}

/// The sum of two axles' states; `wheel_power_w` is the whole vehicle's.
#[inline(always)]
fn combine(a: OperatingState, b: OperatingState, f: f64, v: f64) -> OperatingState {
    use super::DriveState;
    let wheel_power_w = f * v;
    let worse = OperatingPoint {
        efficiency: a.motor.efficiency,
        torque_excess_nm: a.motor.torque_excess_nm.max(b.motor.torque_excess_nm),
        speed_excess_rpm: a.motor.speed_excess_rpm.max(b.motor.speed_excess_rpm),
    };
    let state = if f > BALANCE_TOL_N {
        DriveState::Motoring
    } else if f < -BALANCE_TOL_N {
        DriveState::Braking
    } else {
        DriveState::Balanced
    };
    OperatingState {
        forces: a.forces,
        state,
        wheel_power_w,
        motor_speed_rpm: a.motor_speed_rpm,
        torque_per_motor_nm: a.torque_per_motor_nm,
        motor: worse,
        motor_shaft_power_w: a.motor_shaft_power_w + b.motor_shaft_power_w,
        traction_power_w: a.traction_power_w + b.traction_power_w,
        regen_power_w: a.regen_power_w + b.regen_power_w,
        aux_power_w: a.aux_power_w + b.aux_power_w,
        friction_brake_power_w: a.friction_brake_power_w + b.friction_brake_power_w,
        spin_loss_w: a.spin_loss_w + b.spin_loss_w,
        motor_loss_w: a.motor_loss_w + b.motor_loss_w,
        transmission_loss_w: a.transmission_loss_w + b.transmission_loss_w,
        inverter_loss_w: a.inverter_loss_w + b.inverter_loss_w,
        battery_loss_w: a.battery_loss_w + b.battery_loss_w,
    }
}

/// The axle allocation along a drive cycle, per step (the step's end time, its mean speed and
/// the front axle's share of the wheel force, fraction; 0.5 where no force is demanded).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct AllocationTrace {
    /// Step end time, s.
    pub time_s: Vec<f64>,
    /// Step mean speed, km/h.
    pub speed_kmh: Vec<f64>,
    /// The front axle's share of the wheel force, fraction.
    pub front_share: Vec<f64>,
}

/// The allocation a two-axle drive uses along `cycle` (`None` for one driven axle).
pub fn allocation_along_cycle(
    drive: &Drive,
    cycle: &crate::cycle::Cycle,
) -> Option<AllocationTrace> {
    drive.front_share(0.0, 1.0)?;
    let (t, v, g) = (&cycle.time_s, &cycle.speed_mps, &cycle.grade);
    let mut out = AllocationTrace::default();
    for i in 1..t.len().min(v.len()).min(g.len()) {
        let dt = t[i] - t[i - 1];
        let vm = 0.5 * (v[i] + v[i - 1]);
        let (sin_t, cos_t) = crate::road_load::slope_from_grade(g[i]);
        let f = drive
            .road()
            .forces(vm, (v[i] - v[i - 1]) / dt, sin_t, cos_t)
            .total_n();
        let share = if f.abs() > BALANCE_TOL_N {
            drive.front_share(f, vm).unwrap_or(0.5)
        } else {
            0.5
        };
        out.time_s.push(t[i]);
        out.speed_kmh.push(vm * 3.6);
        out.front_share.push(share);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::load_vehicle;

    fn axles(v: &Vehicle) -> TwoAxles {
        Drive::new(v).two_axles().expect("two driven axles").clone()
    }

    /// A vehicle that differs only in what sets the demand (mass, road load, auxiliaries)
    /// reuses the table; one whose axles meet a demand differently builds its own; and a
    /// reused table is the one tabulating would give.
    #[test]
    fn optimal_tables_are_shared_by_axles_with_the_same_constants() {
        let base = load_vehicle("iwm-aev-4wd").unwrap();
        let a = axles(&base);
        let mut heavier = base.clone();
        heavier.set_param("mass.cargo_mass_kg", 280.0).unwrap();
        heavier
            .set_param("road_load.rolling_coefficient", 0.013)
            .unwrap();
        heavier.set_param("auxiliary.power_w", 900.0).unwrap();
        let b = axles(&heavier);
        let table = |x: &TwoAxles| Arc::clone(x.table.as_ref().expect("an optimal table"));
        assert!(Arc::ptr_eq(&table(&a), &table(&b)), "same axles, new table");
        assert_eq!(b.tabulate(), *table(&b));
        let mut geared = base.clone();
        geared.set_param("wheels.rolling_radius_m", 0.33).unwrap();
        let c = axles(&geared);
        assert!(
            !Arc::ptr_eq(&table(&a), &table(&c)),
            "other wheels, same table"
        );
        assert_eq!(c.tabulate(), *table(&c));
    }
}
