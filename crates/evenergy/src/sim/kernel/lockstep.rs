//! Many vehicles over one prepared cycle in lockstep: step `i` of every vehicle of a block
//! before step `i + 1`, the per-step cycle and motor-speed values read once for the block,
//! the vehicles' coefficients kept as a structure of arrays (`Lanes`).
//!
//! The lockstep runs with AVX2 (`sim/kernel/avx2.rs`, x86-64 with AVX2 at run time): four
//! vehicles per 256-bit register, the map lookup done with per-lane loads, the same
//! arithmetic in the same order as the lean scalar step (no fused multiply-add), so it gives
//! the scalar step's bits. Without AVX2 (or under `--kernel scalar`) each vehicle runs alone
//! on the scalar kernel, which on scalar code is faster than a portable lockstep (the one
//! this module had: 2.6 s for 100,000 runs of `udds-million` on 2 cores, against 1.9-2.0 s
//! a run at a time).
//!
//! A block runs in lockstep when every vehicle has one driven axle, no fallback reason, and
//! the same axle columns (motor, wheel radius and gear, spin losses, regeneration cut-off) and
//! clutch; otherwise each vehicle runs alone (scalar, or the general step for one with a
//! fallback reason).

use super::super::cycle::{general_ledger, CycleOptions};
use super::super::ledger::{EnvelopeTally, Ledger};
use super::super::step::Drive;
use super::prepared::{run_scalar, PreparedCycle, Sums};
use super::{avx2_available, Kernel, KernelRequest};
use crate::cycle::Cycle;
use crate::vehicle::G_MPS2;
use std::sync::Arc;

/// Vehicles per lockstep block (one AVX2 register of `f64`).
pub const LANES: usize = 4;

/// The block's vehicle coefficients, one array per coefficient (lane `k` is vehicle `k`;
/// unused lanes repeat lane 0).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Lanes {
    pub lin: [f64; LANES],
    pub quad: [f64; LANES],
    pub roll: [f64; LANES],
    /// Carried mass times g, N.
    pub grade: [f64; LANES],
    pub inertial: [f64; LANES],
    pub mtpn: [f64; LANES],
    pub btpn: [f64; LANES],
    pub eta_t: [f64; LANES],
    pub inv_eta_t: [f64; LANES],
    pub eta_out: [f64; LANES],
    pub eta_in: [f64; LANES],
    pub eta_i: [f64; LANES],
    pub recovery: [f64; LANES],
}

impl Lanes {
    fn new(drives: &[&Drive]) -> Self {
        let mut l = Lanes::default();
        for k in 0..LANES {
            let d = drives[k.min(drives.len() - 1)];
            let r = d.road();
            let a = d.lean_axle();
            l.lin[k] = r.drag_linear_n_per_mps;
            l.quad[k] = r.drag_quadratic_n_per_mps2;
            l.roll[k] = r.rolling_flat_n;
            l.grade[k] = r.carried_mass_kg * G_MPS2;
            l.inertial[k] = r.inertial_mass_kg;
            l.mtpn[k] = a.motoring_torque_per_n;
            l.btpn[k] = a.braking_torque_per_n;
            l.eta_t[k] = a.eta_t;
            l.inv_eta_t[k] = a.inv_eta_t;
            l.eta_out[k] = a.eta_out;
            l.eta_in[k] = a.eta_in;
            l.eta_i[k] = a.eta_i;
            l.recovery[k] = a.recovery;
        }
        l
    }
}

/// Why `drives` cannot run as one lockstep block over `p` (`None`: they can).
fn lockstep_blocker(drives: &[&Drive]) -> Option<&'static str> {
    let first = drives.first()?;
    if drives.len() < 2 {
        return Some("a block of one vehicle");
    }
    for d in drives {
        if d.two_axles().is_some() {
            return Some("two driven axles");
        }
        if d.clutch() != first.clutch() {
            return Some("vehicles with and without a disconnect clutch");
        }
    }
    None
}

/// Run `drives` (at most [`LANES`]) over `cycle` with the kernel `request` allows: one
/// ledger and envelope tally per drive into `out`, in order. Returns the fastest kernel
/// that ran.
pub fn run_block(
    drives: &[Drive],
    cycle: &Cycle,
    options: CycleOptions,
    request: KernelRequest,
    out: &mut Vec<(Ledger, EnvelopeTally)>,
) -> Kernel {
    out.clear();
    if request == KernelRequest::General {
        out.extend(
            drives
                .iter()
                .map(|d| general_ledger(d, cycle, options, None)),
        );
        return Kernel::General;
    }
    let p = PreparedCycle::of(cycle, options.grade_override());
    let fast: Vec<&Drive> = drives
        .iter()
        .filter(|d| d.kernel_fallback().is_none())
        .collect();
    let mut fast_out = Vec::with_capacity(fast.len());
    let mut kernel = Kernel::Scalar;
    // The lockstep pays only with AVX2: on scalar code a run at a time over the prepared
    // cycle (`prepared::run_scalar`, in passes) is faster (100,000 runs of `udds-million`
    // on 2 cores: 1.9-2.0 s, against 2.6 s for the portable lockstep this replaced).
    let simd = request == KernelRequest::Auto && avx2_available();
    let shared = (simd && lockstep_blocker(&fast).is_none())
        .then(|| shared_columns(&p, &fast))
        .flatten();
    match shared {
        Some(cols) => {
            let motor = Arc::clone(fast[0].motor_arc());
            let lanes = Lanes::new(&fast);
            let clutch = fast[0].clutch();
            let mut sums = [Sums::default(); LANES];
            #[cfg(target_arch = "x86_64")]
            let ran = super::avx2::run(&p, &cols, &motor, &lanes, clutch, &mut sums);
            #[cfg(not(target_arch = "x86_64"))]
            let ran = false;
            if ran {
                kernel = Kernel::Avx2Batch;
                for (d, s) in fast.iter().zip(sums) {
                    let mut l = s.l;
                    p.road_terms(d.road(), d.aux_power_w(), &mut l);
                    fast_out.push((l, s.e));
                }
            } else {
                fast_out.extend(fast.iter().map(|d| run_scalar(d, &p)));
            }
        }
        None => fast_out.extend(fast.iter().map(|d| run_scalar(d, &p))),
    }
    let mut fast_out = fast_out.into_iter();
    for d in drives {
        if d.kernel_fallback().is_some() {
            kernel = Kernel::General;
            out.push(general_ledger(d, cycle, options, None));
        } else if let Some(r) = fast_out.next() {
            out.push(r);
        }
    }
    kernel
}

/// The one axle-column set every drive of the block uses, if they share one.
fn shared_columns(
    p: &PreparedCycle,
    drives: &[&Drive],
) -> Option<Arc<super::prepared::AxleColumns>> {
    let cols = p.columns(drives[0]);
    drives[1..]
        .iter()
        .all(|d| Arc::ptr_eq(&p.columns(d), &cols))
        .then_some(cols)
}
