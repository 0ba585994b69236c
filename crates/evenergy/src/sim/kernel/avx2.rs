//! The AVX2 lockstep path: four vehicles per 256-bit register over one prepared cycle.
//!
//! Every operation is the lean scalar step's (`prepared::LeanAxle::step_at`) on four lanes:
//! IEEE add, subtract, multiply, divide, compare, minimum and maximum of `f64`, exactly
//! rounded like their scalar forms, and never fused (no FMA), so each lane gives the scalar
//! step's bits. All three power-flow states are evaluated where any lane is in them and
//! blended by mask. The motor-map lookup (cell search and bilinear interpolation) is the
//! map's own scalar code, once per lane: its cell search branches per lane and a
//! vectorised search with gathers would have to repeat the bucket walk.
//!
//! This is the only module of the crate that uses `unsafe`: the AVX2 entry point (called
//! only after `is_x86_feature_detected!("avx2")`) and the stores of a register into an
//! array; each states why it is sound.
#![allow(unsafe_code)]

use super::lockstep::{Lanes, LANES};
use super::prepared::{AxleColumns, PreparedCycle, Sums};
use crate::powertrain::{EfficiencyMap, Motor, RPM_TO_RAD_S};
use crate::road_load::RoadLoad;
use crate::sim::step::{Drive, BALANCE_TOL_N};
use std::arch::x86_64::*;

/// Run the block with AVX2 when this processor has it; `false` (nothing done) when not.
pub(super) fn run(
    p: &PreparedCycle,
    cols: &AxleColumns,
    motor: &Motor,
    lanes: &Lanes,
    clutch: bool,
    sums: &mut [Sums; LANES],
) -> bool {
    if !std::arch::is_x86_feature_detected!("avx2") {
        return false;
    }
    // SAFETY: `run_avx2` needs AVX2, detected on this processor just above; it reads only
    // through slices and references (bounds-checked) and stores registers only into local
    // arrays of the register's size (`to_array`).
    unsafe { run_avx2(p, cols, motor, lanes, clutch, sums) };
    true
}

/// The scalar kernel's passes ([`super::prepared::passes`]) compiled with AVX2, when this
/// processor has it; `false` (nothing done) when not.
pub(super) fn passes(drive: &Drive, p: &PreparedCycle, road: &RoadLoad, sums: &mut Sums) -> bool {
    if !std::arch::is_x86_feature_detected!("avx2") {
        return false;
    }
    // SAFETY: `passes_avx2` needs AVX2, detected on this processor just above; it reads and
    // writes only through references and bounds-checked slices.
    unsafe { passes_avx2(drive, p, road, sums) };
    true
}

#[target_feature(enable = "avx2")]
fn passes_avx2(drive: &Drive, p: &PreparedCycle, road: &RoadLoad, sums: &mut Sums) {
    super::prepared::passes(drive, p, road, sums);
}

#[inline]
#[target_feature(enable = "avx2")]
fn splat(x: f64) -> __m256d {
    _mm256_set1_pd(x)
}

#[inline]
#[target_feature(enable = "avx2")]
fn load(a: &[f64; LANES]) -> __m256d {
    _mm256_setr_pd(a[0], a[1], a[2], a[3])
}

#[inline]
#[target_feature(enable = "avx2")]
fn to_array(v: __m256d) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    // SAFETY: `out` is 4 f64 = 32 bytes, the size of the register; `storeu` needs no
    // alignment.
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
    out
}

/// `a` where `mask`, else `b`.
#[inline]
#[target_feature(enable = "avx2")]
fn sel(mask: __m256d, a: __m256d, b: __m256d) -> __m256d {
    _mm256_blendv_pd(b, a, mask)
}

#[inline]
#[target_feature(enable = "avx2")]
fn any(mask: __m256d) -> bool {
    _mm256_movemask_pd(mask) != 0
}

/// Exact negation (sign flip, as the scalar unary minus).
#[inline]
#[target_feature(enable = "avx2")]
fn neg(x: __m256d) -> __m256d {
    _mm256_xor_pd(x, _mm256_set1_pd(-0.0))
}

#[inline]
#[target_feature(enable = "avx2")]
fn abs(x: __m256d) -> __m256d {
    _mm256_andnot_pd(_mm256_set1_pd(-0.0), x)
}

/// The map's efficiency in speed cell (`is`, `fs`) at each lane's torque: the map's scalar
/// lookup per lane.
#[inline]
#[target_feature(enable = "avx2")]
fn efficiency(map: &EfficiencyMap, is: usize, fs: f64, t: __m256d) -> __m256d {
    let t = to_array(t);
    _mm256_setr_pd(
        map.efficiency_in_speed_cell(is, fs, t[0]),
        map.efficiency_in_speed_cell(is, fs, t[1]),
        map.efficiency_in_speed_cell(is, fs, t[2]),
        map.efficiency_in_speed_cell(is, fs, t[3]),
    )
}

/// `Envelope::torque_excess_at` on four lanes.
#[inline]
#[target_feature(enable = "avx2")]
fn torque_excess(at: &crate::powertrain::EnvelopeAt, power_limit_w: f64, t: __m256d) -> __m256d {
    let t = abs(t);
    let over_peak = _mm256_sub_pd(t, splat(at.peak_nm));
    let power = _mm256_mul_pd(_mm256_mul_pd(t, splat(at.n_rpm)), splat(RPM_TO_RAD_S));
    let cond = _mm256_cmp_pd::<_CMP_GT_OQ>(power, splat(power_limit_w));
    let over_power = _mm256_max_pd(over_peak, _mm256_sub_pd(t, splat(at.power_torque_nm)));
    sel(
        cond,
        over_power,
        _mm256_max_pd(over_peak, _mm256_setzero_pd()),
    )
}

/// One lane group's powers at a step (the fields of `prepared::Lean`).
#[derive(Clone, Copy)]
struct Powers {
    traction: __m256d,
    regen: __m256d,
    friction: __m256d,
    motor_loss: __m256d,
    spin_loss: __m256d,
    transmission: __m256d,
    inverter: __m256d,
    battery: __m256d,
    torque_excess: __m256d,
}

impl Powers {
    #[inline]
    #[target_feature(enable = "avx2")]
    fn zero() -> Self {
        let z = _mm256_setzero_pd();
        Powers {
            traction: z,
            regen: z,
            friction: z,
            motor_loss: z,
            spin_loss: z,
            transmission: z,
            inverter: z,
            battery: z,
            torque_excess: z,
        }
    }

    /// `o` in the lanes of `mask`, `self` elsewhere.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn blend(&self, mask: __m256d, o: &Powers) -> Powers {
        Powers {
            traction: sel(mask, o.traction, self.traction),
            regen: sel(mask, o.regen, self.regen),
            friction: sel(mask, o.friction, self.friction),
            motor_loss: sel(mask, o.motor_loss, self.motor_loss),
            spin_loss: sel(mask, o.spin_loss, self.spin_loss),
            transmission: sel(mask, o.transmission, self.transmission),
            inverter: sel(mask, o.inverter, self.inverter),
            battery: sel(mask, o.battery, self.battery),
            torque_excess: sel(mask, o.torque_excess, self.torque_excess),
        }
    }
}

/// The lockstep over every step of `p`.
///
/// # Safety
/// The processor must support AVX2.
#[target_feature(enable = "avx2")]
unsafe fn run_avx2(
    p: &PreparedCycle,
    cols: &AxleColumns,
    motor: &Motor,
    lanes: &Lanes,
    clutch: bool,
    sums: &mut [Sums; LANES],
) {
    let (lin, quad, roll) = (load(&lanes.lin), load(&lanes.quad), load(&lanes.roll));
    let (grade_c, inertial) = (load(&lanes.grade), load(&lanes.inertial));
    let (mtpn, btpn) = (load(&lanes.mtpn), load(&lanes.btpn));
    let (eta_t, inv_eta_t) = (load(&lanes.eta_t), load(&lanes.inv_eta_t));
    let (eta_out, eta_in, eta_i) = (
        load(&lanes.eta_out),
        load(&lanes.eta_in),
        load(&lanes.eta_i),
    );
    let rec = load(&lanes.recovery);
    let zero = _mm256_setzero_pd();
    let one = splat(1.0);
    let one_minus_rec = _mm256_sub_pd(one, rec);
    let one_minus_eta_i = _mm256_sub_pd(one, eta_i);
    let inv_eta_t_minus_one = _mm256_sub_pd(inv_eta_t, one);
    let (tol, ntol) = (splat(BALANCE_TOL_N), splat(-BALANCE_TOL_N));
    let pl = cols.power_limit_w;
    let (mot_map, gen_map) = (motor.motoring(), motor.generating());

    // Accumulators (J, or counts and maxima for the tally).
    let mut acc = Powers::zero();
    let (mut wheel_pos, mut wheel_neg) = (zero, zero);
    let (mut outside, mut max_te, mut max_se) = (zero, zero, zero);

    for (s, c) in p.steps.iter().zip(&cols.at) {
        let v = splat(s.v);
        let dt = splat(s.dt);
        let aero = _mm256_add_pd(
            _mm256_mul_pd(lin, v),
            _mm256_mul_pd(_mm256_mul_pd(quad, v), v),
        );
        let f = _mm256_add_pd(
            _mm256_add_pd(
                _mm256_add_pd(aero, _mm256_mul_pd(roll, splat(s.cos_moving))),
                _mm256_mul_pd(grade_c, splat(s.sin)),
            ),
            _mm256_mul_pd(inertial, splat(s.a)),
        );
        let wheel = _mm256_mul_pd(f, v);
        let mot = _mm256_cmp_pd::<_CMP_GT_OQ>(f, tol);
        let brk = _mm256_cmp_pd::<_CMP_LT_OQ>(f, ntol);
        let spin = splat(c.spin_w);
        let mut st = Powers::zero();
        st.spin_loss = spin;

        if any(mot) {
            let t = _mm256_mul_pd(f, mtpn);
            let eff = efficiency(mot_map, c.mot_is as usize, c.mot_fs, t);
            let shaft = _mm256_mul_pd(wheel, inv_eta_t);
            let map_elec = _mm256_div_pd(shaft, eff);
            let map_loss = _mm256_sub_pd(map_elec, shaft);
            let c1 = _mm256_cmp_pd::<_CMP_GE_OQ>(map_loss, spin);
            let spin_elec = _mm256_add_pd(shaft, spin);
            let traction = sel(
                c1,
                _mm256_div_pd(shaft, _mm256_mul_pd(eff, eta_out)),
                _mm256_div_pd(spin_elec, eta_out),
            );
            let elec = sel(c1, map_elec, spin_elec);
            let dc = _mm256_div_pd(elec, eta_i);
            let m = Powers {
                traction,
                regen: zero,
                friction: zero,
                motor_loss: sel(c1, map_loss, spin),
                spin_loss: spin,
                transmission: _mm256_sub_pd(shaft, wheel),
                inverter: _mm256_sub_pd(dc, elec),
                battery: _mm256_sub_pd(traction, dc),
                torque_excess: torque_excess(&c.env, pl, t),
            };
            st = st.blend(mot, &m);
        }

        if any(brk) {
            let braking = neg(wheel);
            let (share, regen_lanes) = if c.regen_on {
                let share = _mm256_mul_pd(_mm256_mul_pd(braking, rec), eta_t);
                let c2 = _mm256_and_pd(brk, _mm256_cmp_pd::<_CMP_GT_OQ>(share, spin));
                (share, c2)
            } else {
                (zero, zero)
            };
            if any(regen_lanes) {
                let t = _mm256_mul_pd(f, btpn);
                let eff = efficiency(gen_map, c.gen_is as usize, c.gen_fs, t);
                let regen_full = _mm256_mul_pd(_mm256_mul_pd(share, eff), eta_in);
                let map_loss = _mm256_mul_pd(share, _mm256_sub_pd(one, eff));
                let c3 = _mm256_cmp_pd::<_CMP_GE_OQ>(map_loss, spin);
                let elec = sel(
                    c3,
                    _mm256_sub_pd(share, map_loss),
                    _mm256_sub_pd(share, spin),
                );
                let c4 = _mm256_cmp_pd::<_CMP_GE_OQ>(elec, zero);
                let regen_pos = sel(c3, regen_full, _mm256_mul_pd(elec, eta_in));
                let inv_pos = _mm256_mul_pd(elec, one_minus_eta_i);
                let bat_pos = _mm256_sub_pd(_mm256_mul_pd(elec, eta_i), regen_pos);
                let nelec = neg(elec);
                let trac_neg = _mm256_div_pd(nelec, eta_out);
                let dcn = _mm256_div_pd(nelec, eta_i);
                let r = Powers {
                    traction: sel(c4, zero, trac_neg),
                    regen: sel(c4, regen_pos, zero),
                    friction: _mm256_mul_pd(braking, one_minus_rec),
                    motor_loss: sel(c3, map_loss, spin),
                    spin_loss: spin,
                    transmission: _mm256_sub_pd(_mm256_mul_pd(braking, rec), share),
                    inverter: sel(c4, inv_pos, _mm256_sub_pd(dcn, nelec)),
                    battery: sel(c4, bat_pos, _mm256_sub_pd(trac_neg, dcn)),
                    torque_excess: torque_excess(&c.env, pl, t),
                };
                st = st.blend(regen_lanes, &r);
            }
            let drag_lanes = _mm256_andnot_pd(regen_lanes, brk);
            if any(drag_lanes) {
                let absorbed = _mm256_min_pd(spin, _mm256_mul_pd(braking, eta_t));
                let deficit = _mm256_sub_pd(spin, absorbed);
                let def_pos = _mm256_cmp_pd::<_CMP_GT_OQ>(deficit, zero);
                let trac = _mm256_div_pd(deficit, eta_out);
                let dc = _mm256_div_pd(deficit, eta_i);
                let mut d = Powers {
                    traction: sel(def_pos, trac, zero),
                    regen: zero,
                    friction: _mm256_sub_pd(braking, _mm256_mul_pd(absorbed, inv_eta_t)),
                    motor_loss: spin,
                    spin_loss: spin,
                    transmission: _mm256_mul_pd(absorbed, inv_eta_t_minus_one),
                    inverter: sel(def_pos, _mm256_sub_pd(dc, deficit), zero),
                    battery: sel(def_pos, _mm256_sub_pd(trac, dc), zero),
                    torque_excess: zero,
                };
                if clutch {
                    let mut open = Powers::zero();
                    open.friction = braking;
                    d = d.blend(def_pos, &open);
                }
                st = st.blend(drag_lanes, &d);
            }
        }

        let balanced = _mm256_andnot_pd(
            _mm256_or_pd(mot, brk),
            _mm256_castsi256_pd(_mm256_set1_epi64x(-1)),
        );
        if any(balanced) {
            let mut b = Powers::zero();
            if clutch {
                // The clutch opens: no spin loss, nothing drawn.
            } else if c.spin_w > 0.0 {
                let trac = _mm256_div_pd(spin, eta_out);
                let dc = _mm256_div_pd(spin, eta_i);
                b.spin_loss = spin;
                b.motor_loss = spin;
                b.traction = trac;
                b.inverter = _mm256_sub_pd(dc, spin);
                b.battery = _mm256_sub_pd(trac, dc);
            } else {
                b.spin_loss = spin;
            }
            st = st.blend(balanced, &b);
        }

        let add = |a: __m256d, x: __m256d| _mm256_add_pd(a, _mm256_mul_pd(x, dt));
        acc.traction = add(acc.traction, st.traction);
        acc.regen = add(acc.regen, st.regen);
        acc.friction = add(acc.friction, st.friction);
        acc.motor_loss = add(acc.motor_loss, st.motor_loss);
        acc.spin_loss = add(acc.spin_loss, st.spin_loss);
        acc.transmission = add(acc.transmission, st.transmission);
        acc.inverter = add(acc.inverter, st.inverter);
        acc.battery = add(acc.battery, st.battery);
        wheel_pos = add(wheel_pos, _mm256_max_pd(wheel, zero));
        wheel_neg = add(wheel_neg, _mm256_max_pd(neg(wheel), zero));
        let se = splat(c.speed_excess_rpm);
        let inside = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_LE_OQ>(st.torque_excess, zero),
            _mm256_cmp_pd::<_CMP_LE_OQ>(se, zero),
        );
        let out = _mm256_andnot_pd(inside, _mm256_or_pd(mot, brk));
        if any(out) {
            outside = _mm256_add_pd(outside, _mm256_and_pd(out, one));
            max_te = sel(out, _mm256_max_pd(max_te, st.torque_excess), max_te);
            max_se = sel(out, _mm256_max_pd(max_se, se), max_se);
        }
    }

    let cols_out = [
        to_array(acc.traction),
        to_array(acc.regen),
        to_array(acc.friction),
        to_array(acc.motor_loss),
        to_array(acc.spin_loss),
        to_array(acc.transmission),
        to_array(acc.inverter),
        to_array(acc.battery),
        to_array(wheel_pos),
        to_array(wheel_neg),
        to_array(outside),
        to_array(max_te),
        to_array(max_se),
    ];
    for (k, s) in sums.iter_mut().enumerate() {
        let l = &mut s.l;
        l.traction_j = cols_out[0][k];
        l.regen_j = cols_out[1][k];
        l.friction_brake_j = cols_out[2][k];
        l.motor_loss_j = cols_out[3][k];
        l.spin_loss_j = cols_out[4][k];
        l.transmission_loss_j = cols_out[5][k];
        l.inverter_loss_j = cols_out[6][k];
        l.battery_loss_j = cols_out[7][k];
        l.wheel_positive_j = cols_out[8][k];
        l.wheel_negative_j = cols_out[9][k];
        s.e.outside = cols_out[10][k] as usize;
        s.e.max_torque_excess_nm = cols_out[11][k];
        s.e.max_speed_excess_rpm = cols_out[12][k];
    }
}
