//! The prepared cycle: everything about a drive cycle that does not depend on the vehicle,
//! computed once and shared by every run over it, and the lean scalar step that runs on it.
//!
//! Two layers, both cached inside the [`Cycle`] (built on first use, shared by every run
//! and every thread):
//! * [`PreparedCycle`], per cycle and grade override: each step's mean speed, acceleration,
//!   time step, distance, the sine of its slope and the cosine where the vehicle moves
//!   (rolling resistance is zero at standstill), and the cycle totals that the road-load
//!   work factors into (`sum v ds`, `sum v^2 ds`, `sum cos ds`, `sum sin ds`, `sum a ds`,
//!   distance, time): aerodynamic, rolling, grade, inertial and auxiliary energy are those
//!   totals times the vehicle's coefficients, not per-step sums.
//! * `AxleColumns`, per prepared cycle and axle speed mapping (motor, rpm per m/s, motor
//!   count, spin losses on or off, regeneration cut-off): each step's motor speed, spin
//!   loss, envelope limits at that speed, the speed cell of the motoring and generating maps
//!   and whether regeneration is on. A batch whose runs vary mass, road load or auxiliaries
//!   shares one set; a run that changes the wheel radius builds its own.
//!
//! The step itself (the map lookup `LeanAxle::efficiency`, then `LeanAxle::step_at`) is the
//! general step's arithmetic in the same order on these columns, run in passes over chunks
//! of steps (`run_one_axle`, `run_two_axles`), so traction, regeneration, every loss and the
//! envelope tally are the general step's to the last bit; only the factored road-load and
//! auxiliary terms differ by rounding (a relative 1e-15). Cases outside it (a trace,
//! enforced limits, a regeneration or charge power limit, whose solve needs the whole map)
//! run the general step; [`super::choose`] says which and why.

use super::super::axles::TwoAxles;
use super::super::ledger::{EnvelopeTally, Ledger};
use super::super::step::{Drive, BALANCE_TOL_N};
use crate::cycle::Cycle;
use crate::powertrain::{Envelope, EnvelopeAt, Motor};
use crate::road_load::{slope_from_grade, RoadLoad};
use crate::vehicle::G_MPS2;
use std::sync::{Arc, Mutex};

/// Prepared cycles (and their axle columns) kept per cycle; the oldest is dropped beyond.
const CACHE_ENTRIES: usize = 8;

/// The cache of a [`Cycle`]'s prepared forms. A clone starts empty; equality ignores it.
#[derive(Default)]
pub struct PreparedSlot(Mutex<Vec<Arc<PreparedCycle>>>);

impl Clone for PreparedSlot {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl PartialEq for PreparedSlot {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for PreparedSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("PreparedSlot")
    }
}

/// One step of a prepared cycle (from sample `i - 1` to `i`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Step {
    /// Mean speed, m/s.
    pub v: f64,
    /// Acceleration, m/s^2.
    pub a: f64,
    /// Time step, s.
    pub dt: f64,
    /// Distance, m (`v dt`).
    pub ds: f64,
    /// Sine of the slope.
    pub sin: f64,
    /// Cosine of the slope where the vehicle moves, 0 at standstill.
    pub cos_moving: f64,
}

/// Cycle totals the road-load work factors into.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Totals {
    /// Distance, m.
    pub distance_m: f64,
    /// Time, s.
    pub time_s: f64,
    /// sum v ds, m^2/s.
    pub v_ds: f64,
    /// sum v^2 ds, m^3/s^2.
    pub v2_ds: f64,
    /// sum cos_moving ds, m.
    pub cos_ds: f64,
    /// sum sin ds, m.
    pub sin_ds: f64,
    /// sum a ds, m^2/s^2.
    pub a_ds: f64,
}

/// A cycle (with its grade override) prepared for the fast kernels.
#[derive(Debug)]
pub struct PreparedCycle {
    grade_override: Option<u64>,
    pub(crate) steps: Vec<Step>,
    pub(crate) totals: Totals,
    columns: Mutex<Vec<Arc<AxleColumns>>>,
}

impl PreparedCycle {
    /// Prepare `cycle` with every grade replaced by `grade_override` when given: the
    /// general loop's arithmetic (`sim::cycle`), step by step.
    fn new(cycle: &Cycle, grade_override: Option<f64>) -> Self {
        let (t, v, g) = (&cycle.time_s, &cycle.speed_mps, &cycle.grade);
        let mut steps = Vec::with_capacity(t.len().saturating_sub(1));
        let mut tot = Totals::default();
        let mut last_grade = f64::NAN;
        let (mut sin_t, mut cos_t) = (0.0, 1.0);
        let (mut last_dt, mut inv_dt) = (f64::NAN, 0.0);
        for ((tw, vw), &g_i) in t.windows(2).zip(v.windows(2)).zip(g.iter().skip(1)) {
            let dt = tw[1] - tw[0];
            if dt.to_bits() != last_dt.to_bits() {
                (last_dt, inv_dt) = (dt, 1.0 / dt);
            }
            let vm = 0.5 * (vw[1] + vw[0]);
            let a = (vw[1] - vw[0]) * inv_dt;
            let grade = grade_override.unwrap_or(g_i);
            if grade.to_bits() != last_grade.to_bits() {
                (sin_t, cos_t) = slope_from_grade(grade);
                last_grade = grade;
            }
            let ds = vm * dt;
            let cos_moving = if vm.abs() > 0.0 { cos_t } else { 0.0 };
            tot.distance_m += ds;
            tot.time_s += dt;
            tot.v_ds += vm * ds;
            tot.v2_ds += vm * vm * ds;
            tot.cos_ds += cos_moving * ds;
            tot.sin_ds += sin_t * ds;
            tot.a_ds += a * ds;
            steps.push(Step {
                v: vm,
                a,
                dt,
                ds,
                sin: sin_t,
                cos_moving,
            });
        }
        Self {
            grade_override: grade_override.map(f64::to_bits),
            steps,
            totals: tot,
            columns: Mutex::new(Vec::new()),
        }
    }

    /// The prepared form of `cycle` with `grade_override`, from the cycle's cache.
    pub(crate) fn of(cycle: &Cycle, grade_override: Option<f64>) -> Arc<PreparedCycle> {
        let key = grade_override.map(f64::to_bits);
        let mut slot = cycle
            .prepared
            .0
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(p) = slot.iter().find(|p| p.grade_override == key) {
            return Arc::clone(p);
        }
        let p = Arc::new(PreparedCycle::new(cycle, grade_override));
        if slot.len() >= CACHE_ENTRIES {
            slot.remove(0);
        }
        slot.push(Arc::clone(&p));
        p
    }

    /// The axle columns of one axle's drive over this cycle, from the cache.
    pub(crate) fn columns(&self, axle: &Drive) -> Arc<AxleColumns> {
        let mut cols = self
            .columns
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(c) = cols.iter().find(|c| c.key.fits(axle)) {
            return Arc::clone(c);
        }
        let c = Arc::new(AxleColumns::new(self, axle, AxleKey::of(axle)));
        if cols.len() >= CACHE_ENTRIES {
            cols.remove(0);
        }
        cols.push(Arc::clone(&c));
        c
    }

    /// The road-load and auxiliary terms of a ledger, from the totals (J, m, s).
    pub(crate) fn road_terms(&self, road: &RoadLoad, aux_w: f64, l: &mut Ledger) {
        let t = &self.totals;
        l.aero_j = road.drag_linear_n_per_mps * t.v_ds + road.drag_quadratic_n_per_mps2 * t.v2_ds;
        l.rolling_j = road.rolling_flat_n * t.cos_ds;
        l.grade_j = road.carried_mass_kg * G_MPS2 * t.sin_ds;
        l.inertia_j = road.inertial_mass_kg * t.a_ds;
        l.aux_j = aux_w * t.time_s;
        l.distance_m = t.distance_m;
        l.drive_time_s = t.time_s;
    }
}

/// Total demanded force at a step, N: [`RoadLoad::forces`] summed, in its order.
#[inline(always)]
pub(crate) fn force_n(road: &RoadLoad, s: &Step) -> f64 {
    let v = s.v;
    let aero = road.drag_linear_n_per_mps * v + road.drag_quadratic_n_per_mps2 * v * v;
    let rolling = road.rolling_flat_n * s.cos_moving;
    let grade = road.carried_mass_kg * G_MPS2 * s.sin;
    let inertia = road.inertial_mass_kg * s.a;
    aero + rolling + grade + inertia
}

/// What decides an axle's columns.
#[derive(Debug, Clone)]
struct AxleKey {
    motor: Arc<Motor>,
    rpm_per_mps: u64,
    spin: bool,
    motor_count: u64,
    regen_min_mps: u64,
    recovery_on: bool,
}

impl AxleKey {
    fn of(d: &Drive) -> Self {
        Self {
            motor: Arc::clone(d.motor_arc()),
            rpm_per_mps: d.motor_speed_rpm(1.0).to_bits(),
            spin: d.spin_on(),
            motor_count: d.motor_count().to_bits(),
            regen_min_mps: d.regen_min_mps().to_bits(),
            recovery_on: d.recovery() > 0.0,
        }
    }

    /// True when `d`'s axle has this key (compared without cloning its motor's `Arc`).
    fn fits(&self, d: &Drive) -> bool {
        Arc::ptr_eq(&self.motor, d.motor_arc())
            && self.rpm_per_mps == d.motor_speed_rpm(1.0).to_bits()
            && self.spin == d.spin_on()
            && self.motor_count == d.motor_count().to_bits()
            && self.regen_min_mps == d.regen_min_mps().to_bits()
            && self.recovery_on == (d.recovery() > 0.0)
    }
}

/// One axle's speed-only values at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct AxleAt {
    /// Motor speed, rpm.
    pub n_rpm: f64,
    /// Spin loss of the axle's motors, W.
    pub spin_w: f64,
    /// Speed excess over the maximum, rpm.
    pub speed_excess_rpm: f64,
    /// Envelope limits at this speed.
    pub env: EnvelopeAt,
    /// Fraction along the motoring map's speed cell.
    pub mot_fs: f64,
    /// Fraction along the generating map's speed cell.
    pub gen_fs: f64,
    /// Motoring map's speed cell.
    pub mot_is: u32,
    /// Generating map's speed cell.
    pub gen_is: u32,
    /// Regeneration is on (speed at or above the cut-off, a recovery share above 0).
    pub regen_on: bool,
}

/// An axle's speed-only values over a prepared cycle.
#[derive(Debug)]
pub(crate) struct AxleColumns {
    key: AxleKey,
    pub at: Vec<AxleAt>,
    /// The envelope's constant-power limit, W (infinite: none).
    pub power_limit_w: f64,
}

impl AxleColumns {
    fn new(p: &PreparedCycle, d: &Drive, key: AxleKey) -> Self {
        let motor = d.motor_arc();
        let env = motor.envelope();
        let at = p
            .steps
            .iter()
            .map(|s| {
                let v = s.v.abs();
                let n = d.motor_speed_rpm(v);
                let (mi, mf) = motor.motoring().speed_cell(n);
                let (gi, gf) = motor.generating().speed_cell(n);
                AxleAt {
                    n_rpm: n,
                    spin_w: d.spin_loss_w(n),
                    speed_excess_rpm: (n.abs() - env.max_speed_rpm).max(0.0),
                    env: env.at_speed(n),
                    mot_fs: mf,
                    gen_fs: gf,
                    mot_is: mi as u32,
                    gen_is: gi as u32,
                    regen_on: v >= d.regen_min_mps() && d.recovery() > 0.0,
                }
            })
            .collect();
        Self {
            key,
            at,
            power_limit_w: env.power_limit_w(),
        }
    }
}

/// One axle's powers at one step, W (the fields of [`super::super::OperatingState`] a
/// ledger sums), and its torque excess, N·m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Lean {
    pub traction_w: f64,
    pub regen_w: f64,
    pub friction_w: f64,
    pub motor_loss_w: f64,
    pub spin_loss_w: f64,
    pub transmission_w: f64,
    pub inverter_w: f64,
    pub battery_w: f64,
    pub torque_excess_nm: f64,
}

impl Lean {
    /// The sum of two axles, in [`super::super::axles`]' order.
    #[inline(always)]
    pub(crate) fn plus(&self, b: &Lean) -> Lean {
        Lean {
            traction_w: self.traction_w + b.traction_w,
            regen_w: self.regen_w + b.regen_w,
            friction_w: self.friction_w + b.friction_w,
            motor_loss_w: self.motor_loss_w + b.motor_loss_w,
            spin_loss_w: self.spin_loss_w + b.spin_loss_w,
            transmission_w: self.transmission_w + b.transmission_w,
            inverter_w: self.inverter_w + b.inverter_w,
            battery_w: self.battery_w + b.battery_w,
            torque_excess_nm: self.torque_excess_nm.max(b.torque_excess_nm),
        }
    }
}

/// Per-step sums of a run (the ledger's per-step terms) and its envelope tally.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Sums {
    pub l: Ledger,
    pub e: EnvelopeTally,
}

impl Sums {
    /// Add one step: `p` held for `dt` s, wheel force `f` N at `v` m/s, the step's speed
    /// excess (rpm), as [`Ledger::add`] and [`EnvelopeTally::add`] do.
    #[inline(always)]
    pub(crate) fn add(&mut self, p: &Lean, f: f64, v: f64, dt: f64, speed_excess_rpm: f64) {
        let l = &mut self.l;
        l.traction_j += p.traction_w * dt;
        l.regen_j += p.regen_w * dt;
        l.friction_brake_j += p.friction_w * dt;
        l.motor_loss_j += p.motor_loss_w * dt;
        l.spin_loss_j += p.spin_loss_w * dt;
        l.transmission_loss_j += p.transmission_w * dt;
        l.inverter_loss_j += p.inverter_w * dt;
        l.battery_loss_j += p.battery_w * dt;
        let wheel = f * v;
        l.wheel_positive_j += wheel.max(0.0) * dt;
        l.wheel_negative_j += (-wheel).max(0.0) * dt;
        let moving_force = f.abs() > BALANCE_TOL_N;
        if moving_force && !(p.torque_excess_nm <= 0.0 && speed_excess_rpm <= 0.0) {
            let e = &mut self.e;
            e.outside += 1;
            e.max_torque_excess_nm = e.max_torque_excess_nm.max(p.torque_excess_nm);
            e.max_speed_excess_rpm = e.max_speed_excess_rpm.max(speed_excess_rpm);
        }
    }
}

/// Run `drive` (which has no fallback reason) over a prepared cycle with the lean scalar
/// step: the ledger (road-load terms from the totals) and the envelope tally.
pub(crate) fn run_scalar(drive: &Drive, p: &PreparedCycle) -> (Ledger, EnvelopeTally) {
    let mut sums = Sums::default();
    let road = drive.road();
    run_passes(drive, p, road, &mut sums);
    let mut l = sums.l;
    p.road_terms(road, drive.aux_power_w(), &mut l);
    (l, sums.e)
}

/// The passes, compiled for AVX2 when this processor has it (x86-64, `super::avx2`) and
/// for the target's baseline otherwise. The AVX2 build is the same Rust: its arithmetic is
/// the same operations in the same order (Rust never fuses a product and a sum unless asked
/// to), so its bits are the baseline's; it takes fewer instructions (three-operand forms,
/// fewer register copies).
#[inline(always)]
fn run_passes(drive: &Drive, p: &PreparedCycle, road: &RoadLoad, sums: &mut Sums) {
    #[cfg(target_arch = "x86_64")]
    if super::avx2::passes(drive, p, road, sums) {
        return;
    }
    passes(drive, p, road, sums);
}

/// One or two axles over a prepared cycle.
#[inline(always)]
pub(super) fn passes(drive: &Drive, p: &PreparedCycle, road: &RoadLoad, sums: &mut Sums) {
    match drive.two_axles() {
        None => run_one_axle(drive, p, road, sums),
        Some(ax) => run_two_axles(ax, p, road, sums),
    }
}

/// Steps per pass of [`run_one_axle`] (its buffers stay in the first-level cache).
const CHUNK: usize = 64;

/// One driven axle over a prepared cycle, in three passes per chunk of steps: the wheel
/// forces, then the map lookups, then the power flow and the sums. Each pass is short
/// enough that the processor overlaps many steps of it; one pass over the whole step
/// chains the force, the cell search, the interpolation and two divisions and leaves the
/// processor waiting on each step's latency. The arithmetic is [`LeanAxle::step_at`]'s, so
/// the bits are the same.
#[inline(always)]
fn run_one_axle(drive: &Drive, p: &PreparedCycle, road: &RoadLoad, sums: &mut Sums) {
    let cols = p.columns(drive);
    let axle = drive.lean_axle();
    let motor = drive.motor_arc();
    let pl = cols.power_limit_w;
    let mut f = [0.0; CHUNK];
    let mut eff = [0.0; CHUNK];
    for (steps, at) in p.steps.chunks(CHUNK).zip(cols.at.chunks(CHUNK)) {
        let n = steps.len();
        for (fi, s) in f[..n].iter_mut().zip(steps) {
            *fi = force_n(road, s);
        }
        for ((e, (&fi, s)), c) in eff[..n].iter_mut().zip(f.iter().zip(steps)).zip(at) {
            *e = axle.efficiency(motor, c, fi, s.v);
        }
        for ((&e, (&fi, s)), c) in eff[..n].iter().zip(f.iter().zip(steps)).zip(at) {
            let lean = axle.step_at(c, pl, fi, s.v, e);
            sums.add(&lean, fi, s.v, s.dt, c.speed_excess_rpm);
        }
    }
}

/// Two driven axles over a prepared cycle, in passes per chunk as [`run_one_axle`]: the
/// wheel forces and the allocation's front share; each axle's map lookup at its part of the
/// force; the power flows and the sums. The arithmetic is the general step's
/// ([`TwoAxles::step`]), so the bits are the same.
#[inline(always)]
fn run_two_axles(ax: &TwoAxles, p: &PreparedCycle, road: &RoadLoad, sums: &mut Sums) {
    let (cf, cr) = (p.columns(ax.front()), p.columns(ax.rear()));
    let (fa, ra) = (ax.front().lean_axle(), ax.rear().lean_axle());
    let (fm, rm) = (ax.front().motor_arc(), ax.rear().motor_arc());
    let (plf, plr) = (cf.power_limit_w, cr.power_limit_w);
    // Axles alike (the same constants, motor, speeds and columns): at the equal split both
    // compute the same values, so the front's are used twice (`a + a` is the sum of two
    // equal terms to the bit).
    let alike = fa == ra && Arc::ptr_eq(&cf, &cr) && Arc::ptr_eq(fm, rm);
    let mut f = [0.0; CHUNK];
    // The front share, per step.
    let mut share = [0.0; CHUNK];
    // Map efficiencies, [front, rear].
    let mut eff = [[1.0; 2]; CHUNK];
    let steps_at = p
        .steps
        .chunks(CHUNK)
        .zip(cf.at.chunks(CHUNK))
        .zip(cr.at.chunks(CHUNK));
    for ((steps, at_f), at_r) in steps_at {
        let n = steps.len();
        for ((fi, sh), s) in f[..n].iter_mut().zip(share.iter_mut()).zip(steps) {
            *fi = force_n(road, s);
            *sh = ax.share_at(*fi, s.v);
        }
        // Each step's force, share, speed, the axles' columns (zipped: no index to check).
        let per_step = || {
            f[..n]
                .iter()
                .zip(&share[..n])
                .zip(steps)
                .zip(at_f.iter().zip(at_r))
                .map(|(((&x, &sh), s), (a, b))| (x, sh, s, a, b))
        };
        for (e, (x, sh, s, a, b)) in eff[..n].iter_mut().zip(per_step()) {
            e[0] = fa.efficiency(fm, a, x * sh, s.v);
            // Alike axles at an even split (the rear's share is the front's to the bit).
            let twin = alike && (1.0 - sh).to_bits() == sh.to_bits();
            e[1] = if twin {
                e[0]
            } else {
                ra.efficiency(rm, b, x * (1.0 - sh), s.v)
            };
        }
        for (e, (x, sh, s, a, b)) in eff[..n].iter().zip(per_step()) {
            let twin = alike && (1.0 - sh).to_bits() == sh.to_bits();
            let front = fa.step_at(a, plf, x * sh, s.v, e[0]);
            let lean = if twin {
                front.plus(&front)
            } else {
                front.plus(&ra.step_at(b, plr, x * (1.0 - sh), s.v, e[1]))
            };
            sums.add(
                &lean,
                x,
                s.v,
                s.dt,
                a.speed_excess_rpm.max(b.speed_excess_rpm),
            );
        }
    }
}

/// One axle's constants the lean step reads (copied out of its [`Drive`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct LeanAxle {
    pub motoring_torque_per_n: f64,
    pub braking_torque_per_n: f64,
    pub eta_t: f64,
    pub inv_eta_t: f64,
    pub eta_out: f64,
    pub eta_in: f64,
    pub eta_i: f64,
    pub recovery: f64,
    pub clutch: bool,
}

impl Drive {
    /// The constants of this axle's lean step.
    #[inline(always)]
    pub(crate) fn lean_axle(&self) -> LeanAxle {
        let (eta_t, inv_eta_t, eta_out, eta_in, eta_i) = self.etas();
        LeanAxle {
            motoring_torque_per_n: self.motoring_torque_per_n(),
            braking_torque_per_n: self.braking_torque_per_n(),
            eta_t,
            inv_eta_t,
            eta_out,
            eta_in,
            eta_i,
            recovery: self.recovery(),
            clutch: self.clutch(),
        }
    }
}

impl LeanAxle {
    /// The generating map applies: regeneration is on and the motors' share of the
    /// braking power exceeds their spin loss.
    #[inline(always)]
    fn generates(&self, c: &AxleAt, braking_w: f64) -> bool {
        c.regen_on && braking_w * self.recovery * self.eta_t > c.spin_w
    }

    /// The map efficiency [`step_at`](Self::step_at) needs at wheel force `f` and speed `v`:
    /// the motoring map's when motoring, the generating map's when the motors generate,
    /// 1 (unused) otherwise.
    #[inline(always)]
    pub(crate) fn efficiency(&self, motor: &Motor, c: &AxleAt, f: f64, v: f64) -> f64 {
        if f > BALANCE_TOL_N {
            let t = f * self.motoring_torque_per_n;
            motor
                .motoring()
                .efficiency_in_speed_cell(c.mot_is as usize, c.mot_fs, t)
        } else if f < -BALANCE_TOL_N && self.generates(c, -(f * v)) {
            let t = f * self.braking_torque_per_n;
            motor
                .generating()
                .efficiency_in_speed_cell(c.gen_is as usize, c.gen_fs, t)
        } else {
            1.0
        }
    }

    /// One step of this axle at wheel force `f` (N) and speed `v` (m/s), with the map
    /// efficiency `eff` from [`efficiency`](Self::efficiency): [`Drive::axle_step`]'s
    /// arithmetic in the same order, for a drive without limits enforced and without a
    /// regeneration or charge power limit.
    #[inline(always)]
    pub(crate) fn step_at(&self, c: &AxleAt, power_limit_w: f64, f: f64, v: f64, eff: f64) -> Lean {
        if f > BALANCE_TOL_N {
            self.motoring_at(c, power_limit_w, f, v, eff)
        } else if f < -BALANCE_TOL_N {
            self.braking_at(c, power_limit_w, f, v, eff)
        } else {
            self.balanced_at(c)
        }
    }

    /// A step's powers before any flows: the axle's spin loss, nothing else.
    #[inline(always)]
    fn idle(c: &AxleAt) -> Lean {
        Lean {
            spin_loss_w: c.spin_w,
            ..Lean::default()
        }
    }

    /// The battery draw of `elec_w` W at the inverter's AC side.
    #[inline(always)]
    fn draw(&self, s: &mut Lean, elec_w: f64) {
        let dc = elec_w / self.eta_i;
        s.inverter_w = dc - elec_w;
        s.battery_w = s.traction_w - dc;
    }

    /// [`step_at`](Self::step_at) for a motoring force (`f > BALANCE_TOL_N`).
    #[inline(always)]
    fn motoring_at(&self, c: &AxleAt, power_limit_w: f64, f: f64, v: f64, eff: f64) -> Lean {
        let wheel_power_w = f * v;
        let spin_w = c.spin_w;
        let mut s = Self::idle(c);
        let (inv_eta_t, eta_out) = (self.inv_eta_t, self.eta_out);
        let t = f * self.motoring_torque_per_n;
        s.torque_excess_nm = Envelope::torque_excess_at(&c.env, power_limit_w, t);
        let shaft = wheel_power_w * inv_eta_t;
        s.transmission_w = shaft - wheel_power_w;
        let map_elec = shaft / eff;
        let map_loss = map_elec - shaft;
        if map_loss >= spin_w {
            s.traction_w = shaft / (eff * eta_out);
            s.motor_loss_w = map_loss;
            self.draw(&mut s, map_elec);
        } else {
            s.motor_loss_w = spin_w;
            let elec = shaft + spin_w;
            s.traction_w = elec / eta_out;
            self.draw(&mut s, elec);
        }
        s
    }

    /// [`step_at`](Self::step_at) for a braking force (`f < -BALANCE_TOL_N`).
    #[inline(always)]
    fn braking_at(&self, c: &AxleAt, power_limit_w: f64, f: f64, v: f64, eff: f64) -> Lean {
        let wheel_power_w = f * v;
        let spin_w = c.spin_w;
        let mut s = Self::idle(c);
        let (eta_t, inv_eta_t, eta_out, eta_in, eta_i) = (
            self.eta_t,
            self.inv_eta_t,
            self.eta_out,
            self.eta_in,
            self.eta_i,
        );
        let braking_w = -wheel_power_w;
        let recovery = self.recovery;
        let share_w = if c.regen_on {
            braking_w * recovery * eta_t
        } else {
            0.0
        };
        if self.generates(c, braking_w) {
            let t = f * self.braking_torque_per_n;
            s.torque_excess_nm = Envelope::torque_excess_at(&c.env, power_limit_w, t);
            let shaft_in = share_w;
            let regen = shaft_in * eff * eta_in;
            s.friction_w = braking_w * (1.0 - recovery);
            s.transmission_w = braking_w * recovery - shaft_in;
            let map_loss = shaft_in * (1.0 - eff);
            let elec = if map_loss >= spin_w {
                s.regen_w = regen;
                s.motor_loss_w = map_loss;
                shaft_in - map_loss
            } else {
                s.motor_loss_w = spin_w;
                shaft_in - spin_w
            };
            if elec >= 0.0 {
                if map_loss < spin_w {
                    s.regen_w = elec * eta_in;
                }
                s.inverter_w = elec * (1.0 - eta_i);
                s.battery_w = elec * eta_i - s.regen_w;
            } else {
                s.regen_w = 0.0;
                s.traction_w = -elec / eta_out;
                self.draw(&mut s, -elec);
            }
        } else {
            let absorbed = spin_w.min(braking_w * eta_t);
            let deficit = spin_w - absorbed;
            if self.clutch && deficit > 0.0 {
                s.spin_loss_w = 0.0;
                s.friction_w = braking_w;
            } else {
                s.friction_w = braking_w - absorbed * inv_eta_t;
                s.transmission_w = absorbed * (inv_eta_t - 1.0);
                s.motor_loss_w = spin_w;
                if deficit > 0.0 {
                    s.traction_w = deficit / eta_out;
                    self.draw(&mut s, deficit);
                }
            }
        }
        s
    }

    /// [`step_at`](Self::step_at) for a balanced force (`|f| <= BALANCE_TOL_N`).
    #[inline(always)]
    fn balanced_at(&self, c: &AxleAt) -> Lean {
        let spin_w = c.spin_w;
        let mut s = Self::idle(c);
        if self.clutch {
            s.spin_loss_w = 0.0;
        } else if spin_w > 0.0 {
            s.motor_loss_w = spin_w;
            s.traction_w = spin_w / self.eta_out;
            self.draw(&mut s, spin_w);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::builtin_cycles;
    use crate::vehicle::load_vehicle;

    /// The passes as dispatched (AVX2 where this processor has it) give the baseline build's
    /// bits, for one and two axles on every built-in cycle.
    #[test]
    fn dispatched_passes_give_the_baseline_bits() {
        for name in ["iwm-aev", "baseline-ev", "iwm-aev-4wd"] {
            let drive = Drive::new(&load_vehicle(name).unwrap());
            for (cycle, _) in builtin_cycles() {
                let p = PreparedCycle::of(&Cycle::builtin(cycle).unwrap(), None);
                let (mut a, mut b) = (Sums::default(), Sums::default());
                run_passes(&drive, &p, drive.road(), &mut a);
                passes(&drive, &p, drive.road(), &mut b);
                let bits = |s: &Sums| {
                    let l = &s.l;
                    [
                        l.traction_j,
                        l.regen_j,
                        l.friction_brake_j,
                        l.motor_loss_j,
                        l.spin_loss_j,
                        l.transmission_loss_j,
                        l.inverter_loss_j,
                        l.battery_loss_j,
                        l.wheel_positive_j,
                        l.wheel_negative_j,
                        s.e.max_torque_excess_nm,
                        s.e.max_speed_excess_rpm,
                    ]
                    .map(f64::to_bits)
                };
                assert_eq!(bits(&a), bits(&b), "{name} on {cycle}");
                assert_eq!(a.e.outside, b.e.outside, "{name} on {cycle}");
            }
        }
    }
}
