//! One operating point: road load -> wheel -> motor(s) -> inverter -> battery. Every
//! simulation (cycle, steady, route, batch) calls [`Drive::step`]; nothing else turns a wheel
//! demand into battery power.
//!
//! Motoring (Eqs. 5 and 7), per unit time:
//! ```text
//! P_wheel   = F_dem v
//! P_battery = P_wheel / (eta_t eta_m(T, n) eta_i eta_d)  +  P_aux
//! ```
//! Braking (Eqs. 16 and 17): the motors take the share `eta_recover` of the braking power, the
//! friction brakes the rest; what the motors take reaches the battery as
//! ```text
//! P_regen = eta_recover |P_wheel| eta_t eta_b(T, n) eta_i eta_c
//! ```
//! Choices the paper leaves open, made here:
//! * The auxiliary power (SSCM) is drawn at the battery terminals and added directly, as the
//!   paper's Eq. 5 does; it does not pass through `eta_d`.
//! * While braking, the generating efficiency is looked up at the torque the motors actually
//!   carry (`eta_recover` times the braking torque, through the transmission), not at the
//!   whole braking torque.
//! * The motor torque is the wheel torque through the gear and transmission: motoring
//!   `T_m = T_wheel / (G eta_t N)`, braking `T_m = T_wheel eta_t / (G N)`; N motors share
//!   the torque equally.
//! * Spin (no-load) losses (past the paper; `spin_losses = false` in a vehicle's
//!   `[powertrain]` turns them off): a motor turning at zero torque still loses
//!   `P_spin(n)` per motor (core, windage, bearings; see [`crate::powertrain::SpinLoss`]).
//!   The maps' losses at a real torque already include these speed terms, so the motor loss
//!   is the map's loss where that is at least `N P_spin`, and `N P_spin` where the map's
//!   efficiency floor would understate it (small torques). Hence, per state:
//!   motoring `P_elec = max(P_shaft / eta_m, P_shaft + N P_spin)`; balanced
//!   `P_elec = N P_spin` (the battery pays); braking with the motors' share above the spin
//!   loss regenerates `P_share - max(loss_map, N P_spin)`; a braking demand below the
//!   motors' share (or without regeneration) is met first by the spin drag, the friction
//!   brakes taking the rest, and a demand smaller than the spin drag leaves the motors to
//!   make up `N P_spin - |P_wheel| eta_t` from the battery. A central motor with a
//!   `disconnect_clutch` opens it instead whenever the battery would pay for the spin
//!   alone (balanced, and braking below the spin drag).
//! * Every state reports where the power goes: motor, transmission, inverter and battery
//!   losses, friction brakes; summed by [`super::ledger::Ledger`], traction + auxiliaries -
//!   regeneration equals those losses plus the road load and the auxiliaries
//!   ([`super::ledger::Ledger::accounted_j`]).
//! * Below `regen_min_speed` nothing is regenerated; a regeneration power limit scales the
//!   motors' share down so the battery receives at most the limit. The reported torque,
//!   efficiency and envelope check are those of the torque the motors then actually carry
//!   (solved for, since the efficiency depends on it), not of the full share.

use crate::powertrain::{Motor, OperatingPoint, RPM_TO_RAD_S};
use crate::road_load::{Forces, RoadLoad};
use crate::vehicle::Vehicle;
use std::sync::{Arc, Weak};

/// Which way power flows at the wheels (the states of the paper's Figure 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DriveState {
    /// Demanded force > 0: the motors drive.
    Motoring,
    /// Demanded force = 0: no power at the wheels.
    Balanced,
    /// Demanded force < 0: the motors (and friction brakes) brake.
    Braking,
}

impl DriveState {
    /// Lower-case name.
    pub fn as_str(&self) -> &'static str {
        match self {
            DriveState::Motoring => "motoring",
            DriveState::Balanced => "balanced",
            DriveState::Braking => "braking",
        }
    }
}

/// The result of one operating point. Powers in W, positive in the direction named.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OperatingState {
    /// Resistance forces.
    pub forces: Forces,
    /// Motoring, balanced or braking.
    pub state: DriveState,
    /// Mechanical power at the wheels (negative when braking), W.
    pub wheel_power_w: f64,
    /// Shaft speed of each motor, rpm.
    pub motor_speed_rpm: f64,
    /// Torque of each motor, N·m (negative when generating).
    pub torque_per_motor_nm: f64,
    /// Motor operating point: efficiency used and envelope check.
    pub motor: OperatingPoint,
    /// Mechanical power at the motor shafts, all motors (negative when generating), W.
    pub motor_shaft_power_w: f64,
    /// Power drawn from the battery store for traction, W (>= 0).
    pub traction_power_w: f64,
    /// Power put into the battery store by regeneration, W (>= 0).
    pub regen_power_w: f64,
    /// Auxiliary power, W (>= 0).
    pub aux_power_w: f64,
    /// Power dissipated by the friction brakes, W (>= 0).
    pub friction_brake_power_w: f64,
    /// Spin (no-load) loss of all motors at this speed, W (>= 0; 0 when spin losses are off
    /// or a disconnect clutch is open).
    pub spin_loss_w: f64,
    /// Power lost in the motors, all motors, W (>= 0): the map's loss at the torque carried,
    /// at least the spin loss.
    pub motor_loss_w: f64,
    /// Power lost in the gear and transmission, W (>= 0).
    pub transmission_loss_w: f64,
    /// Power lost in the inverter, W (>= 0).
    pub inverter_loss_w: f64,
    /// Power lost in the battery (discharge and charge efficiency), W (>= 0).
    pub battery_loss_w: f64,
}

impl OperatingState {
    /// Net power out of the battery store, W: traction + auxiliaries - regeneration.
    #[inline]
    pub fn battery_power_w(&self) -> f64 {
        self.traction_power_w + self.aux_power_w - self.regen_power_w
    }
}

/// A vehicle compiled for fast evaluation of operating points.
///
/// It owns (shares) its vehicle, so it can be stored, cached, cloned cheaply and sent to
/// other threads: `Drive` is `Send + Sync + Clone` and has no lifetime.
#[derive(Debug, Clone)]
pub struct Drive {
    vehicle: Arc<Vehicle>,
    road: RoadLoad,
    motor: Arc<Motor>,
    radius_m: f64,
    gear: f64,
    /// Motor rpm per m/s of vehicle speed.
    rpm_per_mps: f64,
    /// Motor torque per N of motoring force at the wheels: r / (G eta_t N).
    motoring_torque_per_n: f64,
    /// Motor torque per N of braking force at the wheels: r eta_recover eta_t / (G N).
    braking_torque_per_n: f64,
    eta_t: f64,
    inv_eta_t: f64,
    /// eta_i * eta_d, motoring.
    eta_out: f64,
    /// eta_i * eta_c, generating.
    eta_in: f64,
    recovery: f64,
    regen_min_mps: f64,
    /// Smallest of the regeneration and battery charge power limits, W (infinite: none).
    regen_max_w: f64,
    aux_w: f64,
    /// Charge spin losses.
    spin: bool,
    /// Motors on the axle (spin loss of one motor times this).
    motor_count: f64,
    /// A disconnect clutch opens when the motor would not deliver or recover power.
    clutch: bool,
    /// `--limits enforce`: the motors' braking share is capped by their envelope.
    enforce_limits: bool,
    /// Two driven axles: their compiled drives and the torque allocation.
    axles: Option<Arc<super::axles::TwoAxles>>,
    eta_i: f64,
    /// Why the prepared-cycle kernels cannot run this drive (`None`: they can); decided
    /// when the drive is built.
    fallback: Option<&'static str>,
}

/// A drive's axle-step constants ([`Drive::axle_constants`]). The motor is compared by
/// pointer: a motor that changes is a new `Arc`, and the weak reference keeps the old one's
/// allocation (not its maps) so that no new motor can take its address.
#[derive(Debug, Clone)]
pub(crate) struct AxleConstants {
    motor: Weak<Motor>,
    bits: [u64; 14],
    flags: [bool; 3],
}

impl PartialEq for AxleConstants {
    fn eq(&self, other: &Self) -> bool {
        Weak::ptr_eq(&self.motor, &other.motor)
            && self.bits == other.bits
            && self.flags == other.flags
    }
}

/// Forces smaller than this (N) count as balanced.
pub(crate) const BALANCE_TOL_N: f64 = 1e-9;

impl Drive {
    /// Compile a vehicle (shares a copy of it; the motor maps are shared, not copied).
    pub fn new(vehicle: &Vehicle) -> Self {
        Self::from_arc(Arc::new(vehicle.clone()))
    }

    /// Compile a vehicle that is already shared.
    pub fn from_arc(vehicle: Arc<Vehicle>) -> Self {
        let axles = vehicle
            .powertrain
            .rear
            .as_ref()
            .map(|rear| Arc::new(super::axles::TwoAxles::new(&vehicle, rear)));
        let mut d = Self::one_axle(vehicle);
        if let Some(ax) = &axles {
            d.fallback = ax.front().fallback.or(ax.rear().fallback);
        }
        d.axles = axles;
        d
    }

    /// The front (or only) axle of a vehicle, compiled.
    fn one_axle(vehicle: Arc<Vehicle>) -> Self {
        let p = &vehicle.powertrain;
        let regen_max_w = match (p.regen_max_power_w, vehicle.battery.max_charge_power_w) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => f64::INFINITY,
        };
        Self {
            road: RoadLoad::new(&vehicle),
            motor: Arc::clone(&p.motor),
            radius_m: vehicle.wheel_radius_m,
            gear: p.layout.gear_ratio(),
            rpm_per_mps: p.layout.gear_ratio() / vehicle.wheel_radius_m / RPM_TO_RAD_S,
            motoring_torque_per_n: vehicle.wheel_radius_m
                / (p.layout.gear_ratio()
                    * p.transmission_efficiency
                    * f64::from(p.layout.motor_count())),
            braking_torque_per_n: vehicle.wheel_radius_m
                * p.braking_recovery_fraction
                * p.transmission_efficiency
                / (p.layout.gear_ratio() * f64::from(p.layout.motor_count())),
            eta_t: p.transmission_efficiency,
            inv_eta_t: 1.0 / p.transmission_efficiency,
            eta_out: p.inverter_efficiency * vehicle.battery.discharge_efficiency,
            eta_in: p.inverter_efficiency * vehicle.battery.charge_efficiency,
            recovery: p.braking_recovery_fraction,
            regen_min_mps: p.regen_min_speed_mps,
            regen_max_w,
            aux_w: vehicle.aux_power_w(),
            spin: p.spin_losses && !p.motor.spin_loss.is_none(),
            motor_count: f64::from(p.layout.motor_count()),
            clutch: p.disconnect_clutch,
            enforce_limits: false,
            axles: None,
            eta_i: p.inverter_efficiency,
            fallback: regen_max_w.is_finite().then_some(
                "a regeneration or battery charge power limit (its solve reads the whole map)",
            ),
            vehicle,
        }
    }

    /// The same drive with limits enforced where the step itself can: the motors' braking
    /// share is capped by their torque envelope (the friction brakes take the rest). The
    /// caller caps motoring (see [`super::limits`]).
    pub fn with_enforced_limits(mut self) -> Self {
        self.enforce_limits = true;
        self.fallback = Some("limits enforced");
        if let Some(ax) = &self.axles {
            self.axles = Some(Arc::new(ax.with_enforced_limits()));
        }
        self
    }

    /// Why the prepared-cycle kernels ([`super::kernel`]) cannot run this drive, or `None`
    /// when they can (decided when the drive is built): enforced limits, or a regeneration or
    /// charge power limit.
    pub fn kernel_fallback(&self) -> Option<&'static str> {
        self.fallback
    }

    /// Everything [`axle_step`](Self::axle_step) reads besides the demanded force and speed
    /// and the auxiliary load: what decides how this axle meets a demand (the road load and
    /// the mass decide the demand, not how it is met). Two drives with equal constants give
    /// the same axle steps.
    pub(crate) fn axle_constants(&self) -> AxleConstants {
        AxleConstants {
            motor: Arc::downgrade(&self.motor),
            bits: [
                self.radius_m,
                self.gear,
                self.rpm_per_mps,
                self.motoring_torque_per_n,
                self.braking_torque_per_n,
                self.eta_t,
                self.inv_eta_t,
                self.eta_out,
                self.eta_in,
                self.eta_i,
                self.recovery,
                self.regen_min_mps,
                self.regen_max_w,
                self.motor_count,
            ]
            .map(f64::to_bits),
            flags: [self.spin, self.clutch, self.enforce_limits],
        }
    }

    /// The axle's motor, shared.
    pub(crate) fn motor_arc(&self) -> &Arc<Motor> {
        &self.motor
    }

    /// True when the step charges spin losses.
    pub(crate) fn spin_on(&self) -> bool {
        self.spin
    }

    /// Motors on the axle.
    pub(crate) fn motor_count(&self) -> f64 {
        self.motor_count
    }

    /// Regeneration cut-off speed, m/s.
    pub(crate) fn regen_min_mps(&self) -> f64 {
        self.regen_min_mps
    }

    /// Braking recovery share.
    pub(crate) fn recovery(&self) -> f64 {
        self.recovery
    }

    /// A disconnect clutch.
    pub(crate) fn clutch(&self) -> bool {
        self.clutch
    }

    /// Motor torque per N of motoring force.
    pub(crate) fn motoring_torque_per_n(&self) -> f64 {
        self.motoring_torque_per_n
    }

    /// Motor torque per N of braking force.
    pub(crate) fn braking_torque_per_n(&self) -> f64 {
        self.braking_torque_per_n
    }

    /// (eta_t, 1 / eta_t, eta_i eta_d, eta_i eta_c, eta_i).
    #[inline(always)]
    pub(crate) fn etas(&self) -> (f64, f64, f64, f64, f64) {
        (
            self.eta_t,
            self.inv_eta_t,
            self.eta_out,
            self.eta_in,
            self.eta_i,
        )
    }

    /// The two driven axles, if the vehicle has them.
    pub(crate) fn two_axles(&self) -> Option<&super::axles::TwoAxles> {
        self.axles.as_deref()
    }

    /// True when [`with_enforced_limits`](Self::with_enforced_limits) was applied.
    pub fn limits_enforced(&self) -> bool {
        self.enforce_limits
    }

    /// With two driven axles, the front axle's share of wheel force `f` (N) a step uses at
    /// speed `v` (m/s); `None` with one.
    pub fn front_share(&self, f: f64, v: f64) -> Option<f64> {
        self.axles.as_ref().map(|ax| ax.share_at(f, v))
    }

    /// The vehicle this drive was compiled from.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The vehicle, shared.
    pub fn vehicle_arc(&self) -> &Arc<Vehicle> {
        &self.vehicle
    }

    /// Road-load coefficients.
    pub fn road(&self) -> &RoadLoad {
        &self.road
    }

    /// Largest power regeneration may put into the battery, W: the smaller of the
    /// powertrain's regeneration limit and the battery's charge power limit (`None`: no
    /// limit).
    pub fn charge_limit_w(&self) -> Option<f64> {
        self.regen_max_w.is_finite().then_some(self.regen_max_w)
    }

    /// Auxiliary power, W.
    pub fn aux_power_w(&self) -> f64 {
        self.aux_w
    }

    /// Motor shaft speed, rpm, at a vehicle speed, m/s (Eq. 6 times the gear ratio).
    #[inline(always)]
    pub fn motor_speed_rpm(&self, speed_mps: f64) -> f64 {
        speed_mps * self.rpm_per_mps
    }

    /// Vehicle speed, m/s, at which the motors turn at `rpm`.
    pub fn speed_at_motor_rpm(&self, rpm: f64) -> f64 {
        rpm * RPM_TO_RAD_S * self.radius_m / self.gear
    }

    /// Spin loss of all motors at shaft speed `n` (rpm), W (0 when spin losses are off).
    #[inline(always)]
    pub fn spin_loss_w(&self, n: f64) -> f64 {
        if self.spin {
            self.motor.spin_loss.loss_w(n) * self.motor_count
        } else {
            0.0
        }
    }

    /// Evaluate one operating point: speed (m/s, the mean over a time step), acceleration
    /// (m/s^2) and slope (sine and cosine of its angle).
    #[inline(always)]
    pub fn step(
        &self,
        speed_mps: f64,
        accel_mps2: f64,
        sin_theta: f64,
        cos_theta: f64,
    ) -> OperatingState {
        let forces = self
            .road
            .forces(speed_mps, accel_mps2, sin_theta, cos_theta);
        let f = forces.total_n();
        let v = speed_mps.abs();
        if let Some(ax) = &self.axles {
            return ax.step(forces, f, v);
        }
        self.axle_step(forces, f, v)
    }

    /// One axle's motors carrying wheel force `f` (N) at speed `v` (m/s); `forces` are
    /// reported as they are.
    #[inline(always)]
    pub(crate) fn axle_step(&self, forces: Forces, f: f64, v: f64) -> OperatingState {
        let wheel_power_w = f * v;
        let n = self.motor_speed_rpm(v);
        let spin_w = self.spin_loss_w(n);
        let mut s = OperatingState {
            forces,
            state: DriveState::Balanced,
            wheel_power_w,
            motor_speed_rpm: n,
            torque_per_motor_nm: 0.0,
            motor: OperatingPoint::default(),
            motor_shaft_power_w: 0.0,
            traction_power_w: 0.0,
            regen_power_w: 0.0,
            aux_power_w: self.aux_w,
            friction_brake_power_w: 0.0,
            spin_loss_w: spin_w,
            motor_loss_w: 0.0,
            transmission_loss_w: 0.0,
            inverter_loss_w: 0.0,
            battery_loss_w: 0.0,
        };
        if f > BALANCE_TOL_N {
            s.state = DriveState::Motoring;
            let t = f * self.motoring_torque_per_n;
            let op = self.motor.operate(n, t);
            s.torque_per_motor_nm = t;
            s.motor = op;
            let shaft = wheel_power_w * self.inv_eta_t;
            s.motor_shaft_power_w = shaft;
            s.transmission_loss_w = shaft - wheel_power_w;
            let map_elec = shaft / op.efficiency;
            let map_loss = map_elec - shaft;
            // The map's loss where it is at least the spin loss (at a real torque it is, as
            // the map's losses include the speed terms); the spin loss where the map's
            // efficiency floor would understate it.
            if map_loss >= spin_w {
                s.traction_power_w = shaft / (op.efficiency * self.eta_out);
                s.motor_loss_w = map_loss;
                self.draw(&mut s, map_elec);
            } else {
                s.motor_loss_w = spin_w;
                let elec = shaft + spin_w;
                s.traction_power_w = elec / self.eta_out;
                self.draw(&mut s, elec);
            }
        } else if f < -BALANCE_TOL_N {
            s.state = DriveState::Braking;
            let braking_w = -wheel_power_w;
            let regen_on = v >= self.regen_min_mps && self.recovery > 0.0;
            let share_w = if regen_on {
                braking_w * self.recovery * self.eta_t
            } else {
                0.0
            };
            if regen_on && share_w > spin_w {
                let t = f * self.braking_torque_per_n;
                let op = self.motor.operate(n, t);
                let shaft_w = share_w;
                let regen = shaft_w * op.efficiency * self.eta_in;
                let (x, op, regen) = if regen > self.regen_max_w {
                    self.limited_share(n, t, shaft_w)
                } else {
                    (1.0, op, regen)
                };
                let (x, op, regen) = if self.enforce_limits && !op.in_envelope() {
                    self.envelope_share(n, t, shaft_w, x)
                } else {
                    (x, op, regen)
                };
                s.torque_per_motor_nm = t * x;
                s.motor = op;
                let shaft_in = shaft_w * x;
                s.motor_shaft_power_w = -shaft_in;
                s.friction_brake_power_w = braking_w * (1.0 - self.recovery * x);
                s.transmission_loss_w = braking_w * self.recovery * x - shaft_in;
                let map_loss = shaft_in * (1.0 - op.efficiency);
                let elec = if map_loss >= spin_w {
                    s.regen_power_w = regen;
                    s.motor_loss_w = map_loss;
                    shaft_in - map_loss
                } else {
                    // At a small braking torque the map's floor would understate the loss.
                    s.motor_loss_w = spin_w;
                    shaft_in - spin_w
                };
                if elec >= 0.0 {
                    if map_loss < spin_w {
                        s.regen_power_w = elec * self.eta_in;
                    }
                    s.inverter_loss_w = elec * (1.0 - self.eta_i);
                    s.battery_loss_w = elec * self.eta_i - s.regen_power_w;
                } else {
                    // A charge limit cut the share below the spin loss: the battery pays.
                    s.regen_power_w = 0.0;
                    s.traction_power_w = -elec / self.eta_out;
                    self.draw(&mut s, -elec);
                }
            } else {
                // The motors' spin drag brakes first (as far as the demand reaches); the
                // friction brakes take the rest. A demand below the spin drag leaves the
                // motors to make up the difference from the battery.
                s.motor = self.motor.operate(n, 0.0);
                let absorbed = spin_w.min(braking_w * self.eta_t);
                let deficit = spin_w - absorbed;
                if self.clutch && deficit > 0.0 {
                    s.spin_loss_w = 0.0;
                    s.friction_brake_power_w = braking_w;
                } else {
                    s.motor_shaft_power_w = -absorbed;
                    s.friction_brake_power_w = braking_w - absorbed * self.inv_eta_t;
                    s.transmission_loss_w = absorbed * (self.inv_eta_t - 1.0);
                    s.motor_loss_w = spin_w;
                    if deficit > 0.0 {
                        s.traction_power_w = deficit / self.eta_out;
                        self.draw(&mut s, deficit);
                    }
                }
            }
        } else {
            s.motor = self.motor.operate(n, 0.0);
            if self.clutch {
                s.spin_loss_w = 0.0;
            } else if spin_w > 0.0 {
                s.motor_loss_w = spin_w;
                s.traction_power_w = spin_w / self.eta_out;
                self.draw(&mut s, spin_w);
            }
        }
        s
    }

    /// Inverter and battery losses of drawing `elec_w` at the motor terminals for
    /// `s.traction_power_w` out of the store.
    #[inline(always)]
    fn draw(&self, s: &mut OperatingState, elec_w: f64) {
        let dc = elec_w / self.eta_i;
        s.inverter_loss_w = dc - elec_w;
        s.battery_loss_w = s.traction_power_w - dc;
    }

    /// Under enforced limits, the share `x` of the braking share the motors can carry within
    /// their envelope (at most `x0`). Returns (x, point, regen W).
    #[cold]
    fn envelope_share(&self, n: f64, t: f64, shaft_w: f64, x0: f64) -> (f64, OperatingPoint, f64) {
        let max_t = self.motor.envelope.max_torque_nm(n);
        // Just inside the limit: the quotient may round a hair above it.
        let x = if t.abs() > 0.0 {
            (max_t / t.abs() * (1.0 - 1e-12)).min(x0)
        } else {
            x0
        };
        let op = self.motor.operate(n, t * x);
        (x, op, shaft_w * x * op.efficiency * self.eta_in)
    }

    /// When the full braking share would regenerate more than the charge limit: the fraction
    /// `x` of the share the motors keep so that the battery receives the limit, with the
    /// operating point at the torque they then carry (`x t`). Returns (x, point, regen W).
    #[cold]
    fn limited_share(&self, n: f64, t: f64, shaft_w: f64) -> (f64, OperatingPoint, f64) {
        let lim = self.regen_max_w;
        let regen_at = |x: f64| {
            let op = self.motor.operate(n, t * x);
            (op, shaft_w * x * op.efficiency * self.eta_in)
        };
        // Fixed point x = lim / (shaft eta(x t) eta_in), exact at once for a flat map.
        let mut x = 1.0;
        for _ in 0..8 {
            let (op, _) = regen_at(x);
            let next = (lim / (shaft_w * op.efficiency * self.eta_in)).min(1.0);
            if (next - x).abs() <= 1e-15 * x {
                x = next;
                break;
            }
            x = next;
        }
        let (op, regen) = regen_at(x);
        if x.is_finite() && regen <= lim * (1.0 + 1e-12) && regen >= lim * (1.0 - 1e-9) {
            return (x, op, regen.min(lim));
        }
        // Bisection on [0, 1]: the largest x whose regeneration stays within the limit.
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if regen_at(mid).1 <= lim {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (op, regen) = regen_at(lo);
        (lo, op, regen)
    }
}
