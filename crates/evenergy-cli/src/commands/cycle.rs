//! `evenergy cycle`: simulate a drive cycle.

use crate::output::{kv, out, outln, print_json, Format};
use clap::Args;
use evenergy::bounds::steep_grade_warning;
use evenergy::cycle::Cycle;
use evenergy::sim::{
    simulate_cycle_checked, simulate_cycle_with, CycleOptions, CycleResult, Drive, KernelRequest,
    LimitReport, Limits, Trace,
};
use evenergy::vehicle::load_vehicle;
use evenergy_report::results_csv::write_trace;
use std::time::Instant;

/// Arguments of `evenergy cycle`.
#[derive(Args)]
pub struct CycleArgs {
    /// Built-in vehicle name or path to a vehicle TOML.
    #[arg(long)]
    pub vehicle: String,
    /// Built-in cycle name (see `evenergy list cycles`), path to a cycle CSV, or a GPX track
    /// with times (`.gpx`).
    #[arg(long)]
    pub cycle: String,
    /// Constant road grade in percent, replacing the cycle's own grade.
    #[arg(long, allow_hyphen_values = true)]
    pub grade_pct: Option<f64>,
    /// Write a per-step trace CSV here.
    #[arg(long)]
    pub trace: Option<std::path::PathBuf>,
    /// Fail when any operating point is outside the motor envelope (default: report it).
    #[arg(long)]
    pub strict: bool,
    /// `flag`: follow the trace and count the steps outside the motor envelope; `enforce`:
    /// cap motor torque, battery power and tyre force, falling behind the trace instead.
    #[arg(long, default_value = "flag")]
    pub limits: Limits,
    /// Two driven axles: draw the front axle's share of the wheel force along the cycle to
    /// this `.svg`/`.png`.
    #[arg(long)]
    pub allocation_plot: Option<std::path::PathBuf>,
    /// `auto` (the prepared-cycle scalar kernel where it applies), `scalar` (the same) or
    /// `general` (the general step, step by step); a trace or `--limits enforce` always
    /// runs the general step. `--format json` reports the kernel and why it fell back.
    #[arg(long, default_value = "auto")]
    pub kernel: KernelRequest,
    /// Run the simulation this many times and report the median wall time per run.
    #[arg(long, default_value_t = 1)]
    pub repeat: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Print a cycle result as a table.
pub fn print_result(r: &CycleResult) -> anyhow::Result<()> {
    let f = |v: f64| format!("{v:.2}");
    let share = |v: f64| {
        if r.energy_wh_per_km.abs() > 0.0 {
            format!("{:.2} ({:.1} % of net)", v, 100.0 * v / r.energy_wh_per_km)
        } else {
            f(v)
        }
    };
    outln!(
        "{} on {}{}",
        r.vehicle,
        r.cycle,
        if r.provisional_map {
            "  [PROVISIONAL motor map]"
        } else {
            ""
        }
    );
    out!(
        "{}",
        kv(&[
            ("distance, km", format!("{:.3}", r.distance_km)),
            ("duration, s", format!("{:.0}", r.duration_s)),
            ("net battery energy, Wh", f(r.energy_wh)),
            ("net energy, Wh/km", f(r.energy_wh_per_km)),
            ("  traction, Wh/km", share(r.traction_wh_per_km)),
            ("  auxiliary, Wh/km", share(r.aux_wh_per_km)),
            ("  regenerated, Wh/km", f(r.regen_wh_per_km)),
            (
                "at battery terminals / wall, Wh/km",
                format!(
                    "{:.2} / {:.2}",
                    r.terminal_energy_wh_per_km, r.wall_energy_wh_per_km
                )
            ),
            ("friction-braked, Wh/km", f(r.friction_brake_wh_per_km)),
            (
                "wheel +/-, Wh/km",
                format!(
                    "{:.2} / {:.2}",
                    r.wheel_positive_wh_per_km, r.wheel_negative_wh_per_km
                )
            ),
            (
                "to aero / rolling / grade / inertia, Wh/km",
                format!(
                    "{:.2} / {:.2} / {:.2} / {:.2}",
                    r.aero_wh_per_km, r.rolling_wh_per_km, r.grade_wh_per_km, r.inertia_wh_per_km
                )
            ),
        ])
    );
    if r.steps_outside_envelope > 0 {
        outln!(
            "WARNING: {} steps outside the motor envelope (worst: {:.1} N·m over the torque limit, {:.0} rpm over the speed limit)",
            r.steps_outside_envelope, r.max_torque_excess_nm, r.max_speed_excess_rpm
        );
    }
    Ok(())
}

/// Print how an enforced run kept to the trace.
pub fn print_limits(l: &LimitReport) -> anyhow::Result<()> {
    out!(
        "{}",
        kv(&[
            (
                "limits enforced: trace",
                if l.trace_missed { "MISSED" } else { "followed" }.to_string()
            ),
            (
                "  max speed deficit, km/h",
                format!("{:.2}", l.max_speed_deficit_kmh)
            ),
            (
                "  distance shortfall, km",
                format!("{:.3}", l.distance_shortfall_km)
            ),
            (
                "  time below trace, s",
                format!("{:.0}", l.time_below_trace_s)
            ),
            ("  steps limited", l.steps_limited.to_string()),
            (
                "  max motor power, kW",
                format!("{:.2}", l.max_motor_power_w / 1000.0)
            ),
        ])
    );
    Ok(())
}

/// `evenergy cycle`.
pub fn run(a: &CycleArgs) -> anyhow::Result<()> {
    let v = load_vehicle(&a.vehicle)?;
    let c = Cycle::resolve(&a.cycle)?;
    let drive = Drive::new(&v);
    let opts = match a.grade_pct {
        Some(g) => CycleOptions::with_grade(g / 100.0)?,
        None => CycleOptions::default(),
    };

    if let Some(p) = &a.allocation_plot {
        evenergy_report::chart::check_figure_path(p)?;
        let Some(alloc) = evenergy::sim::axles::allocation_along_cycle(&drive, &c) else {
            anyhow::bail!("--allocation-plot: {} has one driven axle", v.name());
        };
        let title = format!(
            "{} on {}: allocation {}",
            v.name(),
            c.name(),
            v.powertrain().allocation()
        );
        evenergy_report::figures::allocation::write_allocation_figure(p, &title, &alloc)?;
    }
    let mut trace = Trace::default();
    let (r, report, choice) = simulate_cycle_checked(
        &drive,
        &c,
        opts,
        a.limits,
        a.kernel,
        a.trace.as_ref().map(|_| &mut trace),
    );
    r.check_finite()?;
    let steepest = match a.grade_pct {
        Some(g) => steep_grade_warning("--grade-pct", g / 100.0),
        None => steep_grade_warning(&format!("cycle {}", c.name()), c.steepest_grade()),
    };
    if let Some(w) = steepest {
        crate::output::note(w);
    }
    if let Some(p) = &a.trace {
        write_trace(p, &trace)?;
    }
    let mut timing = None;
    if a.repeat > 1 {
        let mut times: Vec<f64> = (0..a.repeat)
            .map(|_| {
                let t0 = Instant::now();
                std::hint::black_box(simulate_cycle_with(
                    &drive,
                    std::hint::black_box(&c),
                    opts,
                    a.kernel,
                ));
                t0.elapsed().as_secs_f64()
            })
            .collect();
        times.sort_by(f64::total_cmp);
        timing = Some(times[times.len() / 2]);
    }
    if a.strict && r.steps_outside_envelope > 0 {
        anyhow::bail!(
            "{} steps of {} on {} are outside the motor envelope (worst {:.1} N·m, {:.0} rpm over)",
            r.steps_outside_envelope,
            v.name(),
            c.name(),
            r.max_torque_excess_nm,
            r.max_speed_excess_rpm
        );
    }
    if a.format == Format::Json {
        let mut j = serde_json::to_value(&r)?;
        j["kernel"] = choice.kernel.as_str().into();
        if let Some(why) = &choice.fallback {
            j["kernel_fallback"] = why.as_str().into();
        }
        if let Some(report) = &report {
            j["limits"] = serde_json::to_value(report)?;
        }
        if let Some(t) = timing {
            j["median_run_time_s"] = t.into();
            j["runs"] = a.repeat.into();
        }
        return print_json(&j);
    }
    print_result(&r)?;
    if let Some(report) = &report {
        print_limits(report)?;
    }
    if let Some(t) = timing {
        outln!("median run time: {:.1} us over {} runs", t * 1e6, a.repeat);
    }
    if let Some(p) = &a.trace {
        outln!("trace: {}", p.display());
    }
    if let Some(p) = &a.allocation_plot {
        outln!("allocation figure: {}", p.display());
    }
    Ok(())
}
