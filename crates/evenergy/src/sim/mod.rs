//! Simulations: one operating point ([`step`](mod@step)), drive cycles ([`cycle`](mod@cycle)),
//! constant-speed driving on a slope ([`steady`](mod@steady)) and the optimal-speed search
//! ([`optimum`](mod@optimum)).

pub mod axles;
pub mod boundary;
pub mod cycle;
pub mod kernel;
pub mod ledger;
pub mod limits;
pub mod optimum;
pub mod steady;
pub mod step;
pub mod trace;

pub use boundary::Boundaries;
pub use cycle::{simulate_cycle, simulate_cycle_ledger, CycleOptions, CycleResult};
pub use kernel::{simulate_cycle_with, Kernel, KernelChoice, KernelRequest};
pub use ledger::{EnvelopeTally, Ledger};
pub use limits::{
    enforce_profile, run_route_limited, simulate_cycle_checked, simulate_cycle_limited,
    LimitReport, LimitedCycleResult, Limits, TRACE_TOLERANCE_KMH,
};
pub use optimum::{optimum, speed_range, OptimumResult, SpeedRange};
pub use steady::{steady, SteadyResult};
pub use step::{Drive, DriveState, OperatingState};
pub use trace::Trace;
