//! `evenergy route`: drive a route (CSV or GPX, or a built-in one) with a speed strategy.

use crate::output::{kv, out, outln, print_json, Format};
use clap::Args;
use evenergy::route::{Charger, GpxOptions, Route, RouteError, RouteOptions, RouteRun, Strategy};
use evenergy::sim::{run_route_limited, Drive, Limits};
use evenergy::vehicle::load_vehicle;
use evenergy_report::chart::check_figure_path;
use evenergy_report::figures::route::write_route_figures;
use evenergy_report::results_csv::write_segments;
use std::path::PathBuf;

/// Route options shared by `route` and `compare`.
#[derive(Args, Clone, Debug)]
pub struct RouteOpts {
    /// Longest simulation segment, m.
    #[arg(long, default_value_t = 100.0)]
    pub segment_m: f64,
    /// Comfortable (and largest) acceleration, m/s^2.
    #[arg(long, default_value_t = 1.0)]
    pub accel_mps2: f64,
    /// Comfortable (and largest) deceleration, m/s^2 (a positive number).
    #[arg(long, default_value_t = 1.5)]
    pub decel_mps2: f64,
    /// Speed cap where the route gives no limit, km/h.
    #[arg(long, default_value_t = 130.0)]
    pub max_speed_kmh: f64,
    /// Speed grid step of the eco optimiser, km/h.
    #[arg(long, default_value_t = 1.0)]
    pub speed_step_kmh: f64,
    /// Start and finish at cruising speed instead of at rest.
    #[arg(long)]
    pub flying: bool,
    /// At a charger, charge to this state of charge (fraction, e.g. 0.8; more when the next
    /// leg needs more).
    #[arg(long = "charge-to", default_value_t = 0.8, value_name = "SOC")]
    pub charge_to: f64,
    /// Reach the next charger (or the destination) with at least this state of charge
    /// (fraction); a charger is used when the battery would arrive with less.
    #[arg(long = "reserve", default_value_t = 0.1, value_name = "SOC")]
    pub reserve: f64,
    /// Let the energy model go on past an empty battery (the state of charge goes below 0)
    /// instead of stopping the trip there.
    #[arg(long)]
    pub past_empty: bool,
    /// Chargers from a side file (CSV: distance_m or distance_km, power_kw, name), added to
    /// the route's own.
    #[arg(long, value_name = "FILE")]
    pub chargers: Option<PathBuf>,
    /// GPX smoothing: standard deviation of the Gaussian kernel, m.
    #[arg(long, default_value_t = 50.0)]
    pub gpx_sigma_m: f64,
    /// GPX smoothing: smallest crest or dip kept, m.
    #[arg(long, default_value_t = 5.0)]
    pub gpx_hysteresis_m: f64,
    /// GPX smoothing: width of the spike-removing median window, m.
    #[arg(long, default_value_t = 30.0)]
    pub gpx_median_m: f64,
}

impl RouteOpts {
    /// The library's route options (each checked, with the library's message).
    pub fn options(&self) -> Result<RouteOptions, RouteError> {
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

    /// The route, with the chargers of `--chargers` added.
    pub fn route(&self, name_or_path: &str) -> Result<Route, RouteError> {
        let r = Route::resolve(name_or_path, &self.gpx())?;
        match &self.chargers {
            Some(p) => r.with_chargers(Charger::from_path(p)?),
            None => Ok(r),
        }
    }

    /// The library's GPX options.
    pub fn gpx(&self) -> GpxOptions {
        GpxOptions {
            median_window_m: self.gpx_median_m,
            sigma_m: self.gpx_sigma_m,
            hysteresis_m: self.gpx_hysteresis_m,
            ..GpxOptions::default()
        }
    }
}

/// Arguments of `evenergy route`.
#[derive(Args)]
pub struct RouteArgs {
    /// Built-in vehicle name or path to a vehicle TOML.
    #[arg(long, required_unless_present = "list")]
    pub vehicle: Option<String>,
    /// Built-in route name (see `--list`) or path to a route `.csv` or `.gpx`.
    #[arg(long, required_unless_present = "list")]
    pub route: Option<String>,
    /// Speed strategy: constant:KMH | limits | paper | eco:MINUTES | eco (no time budget).
    /// Default: limits on a route with speed limits, else constant:80.
    #[arg(long)]
    pub strategy: Option<String>,
    /// List the built-in routes and exit.
    #[arg(long)]
    pub list: bool,
    /// `flag`: drive the strategy's speeds and count the steps outside the motor envelope;
    /// `enforce`: cap motor torque, battery power and tyre force, driving slower instead.
    #[arg(long, default_value = "flag")]
    pub limits: Limits,
    /// Write the per-segment table to this CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Draw speed along distance to this `.svg`/`.png` (elevation and state of charge, with
    /// the charging stops, go to `<stem>-elevation.<ext>` and `<stem>-soc.<ext>` beside it).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub opts: RouteOpts,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Key/value lines of a route result.
pub fn result_pairs(run: &RouteRun) -> Vec<(&'static str, String)> {
    let r = &run.result;
    let soc = |v: Option<f64>| {
        v.map_or_else(
            || "not tracked".to_string(),
            |x| format!("{:.1} %", 100.0 * x),
        )
    };
    let mut p = vec![
        (
            "distance, km",
            if r.completed {
                format!("{:.3}", r.distance_km)
            } else {
                format!(
                    "{:.3} of {:.3} (stopped: battery empty)",
                    r.distance_km, r.route_length_km
                )
            },
        ),
        (
            "climb / descent, m",
            format!("{:.1} / {:.1}", r.climb_m, r.descent_m),
        ),
        (
            "trip time",
            format!("{:.1} min ({:.0} s)", r.trip_time_s / 60.0, r.trip_time_s),
        ),
        ("average speed, km/h", format!("{:.2}", r.average_speed_kmh)),
        ("net battery energy, Wh", format!("{:.1}", r.energy_wh)),
        ("net energy, Wh/km", format!("{:.2}", r.energy_wh_per_km)),
        (
            "at battery terminals / wall, Wh/km",
            format!(
                "{:.2} / {:.2}",
                r.terminal_energy_wh_per_km, r.wall_energy_wh_per_km
            ),
        ),
        (
            "  traction / aux / regen, Wh",
            format!("{:.1} / {:.1} / {:.1}", r.traction_wh, r.aux_wh, r.regen_wh),
        ),
        (
            "friction-braked, Wh",
            format!(
                "{:.1} (of which {:.1} because the battery was full)",
                r.friction_brake_wh, r.friction_brake_full_battery_wh
            ),
        ),
        (
            "to aero / rolling / grade / inertia, Wh",
            format!(
                "{:.1} / {:.1} / {:.1} / {:.1}",
                r.aero_wh, r.rolling_wh, r.grade_wh, r.inertia_wh
            ),
        ),
        (
            "state of charge start -> end",
            format!("{} -> {}", soc(r.initial_soc), soc(r.final_soc)),
        ),
    ];
    if !r.charging_stops.is_empty() {
        p.push((
            "charging",
            format!(
                "{} stops, {:.1} min, {:.1} Wh into the battery",
                r.charging_stops.len(),
                r.charging_time_s / 60.0,
                r.charged_wh
            ),
        ));
        for c in &r.charging_stops {
            p.push((
                "  charged at",
                format!(
                    "km {:.1} ({}, {:.0} kW): {:.1} % -> {:.1} % in {:.1} min",
                    c.at_km,
                    c.charger,
                    c.power_kw,
                    100.0 * c.from_soc,
                    100.0 * c.to_soc,
                    c.time_s / 60.0
                ),
            ));
        }
    }
    if r.segments_at_charge_power_limit > 0 {
        p.push((
            "segments at charge-power limit",
            r.segments_at_charge_power_limit.to_string(),
        ));
    }
    p.push(("segments", r.segments.to_string()));
    p
}

/// Print warnings of a route result.
pub fn print_warnings(run: &RouteRun) -> anyhow::Result<()> {
    let r = &run.result;
    if let Some(km) = r.stopped_at_km {
        outln!(
            "WARNING: the battery is empty at km {km:.1} of {:.1}: the trip stops there (energy and time are to that point){}",
            r.route_length_km,
            if r.charging_stops.is_empty() {
                "; a route with chargers (e.g. la-rosamond-chargers, or --chargers FILE) lets it go on"
            } else {
                ""
            }
        );
    } else if let Some(km) = r.battery_empty_at_km {
        outln!(
            "WARNING: the battery runs empty at km {km:.1} (state of charge {:.1} % at the end; the model goes on, the car would not)",
            100.0 * r.final_soc.unwrap_or(0.0)
        );
    }
    if r.regen_refused_full_battery_wh > 0.0 {
        outln!(
            "note: the battery was full: {:.1} Wh of regeneration refused, {:.1} Wh of braking moved to the friction brakes",
            r.regen_refused_full_battery_wh, r.friction_brake_full_battery_wh
        );
    }
    if r.segments_outside_envelope > 0 {
        outln!(
            "WARNING: {} segments outside the motor envelope (worst: {:.1} N·m over the torque limit, {:.0} rpm over the speed limit)",
            r.segments_outside_envelope, r.max_torque_excess_nm, r.max_speed_excess_rpm
        );
    }
    Ok(())
}

/// `evenergy route`.
pub fn run(a: &RouteArgs) -> anyhow::Result<()> {
    if a.list {
        return super::catalog::list_kind(super::catalog::ListKind::Routes, a.format);
    }
    let (Some(vehicle), Some(route)) = (&a.vehicle, &a.route) else {
        anyhow::bail!("--vehicle and --route are required (or --list)");
    };
    if let Some(p) = &a.plot {
        check_figure_path(p)?;
    }
    let parsed = a.strategy.as_deref().map(Strategy::parse).transpose()?;
    let options = a.opts.options()?;
    let v = load_vehicle(vehicle)?;
    let r = a.opts.route(route)?;
    let strategy = parsed.unwrap_or_else(|| Strategy::default_for(&r));
    let (run, limits) = run_route_limited(&Drive::new(&v), &r, &strategy, &options, a.limits)?;
    let what = format!("route {}", r.name());
    if let Some(w) = evenergy::bounds::steep_grade_warning(&what, r.steepest_grade()) {
        crate::output::note(w);
    }
    if let Some(p) = &a.csv {
        write_segments(p, &run.segments)?;
    }
    let plots = match &a.plot {
        Some(p) => write_route_figures(p, &run)?,
        None => vec![],
    };
    if a.format == Format::Json {
        let mut j = serde_json::to_value(&run.result)?;
        j["eco"] = serde_json::to_value(&run.eco)?;
        j["smoothing"] = serde_json::to_value(r.smoothing())?;
        j["options"] = serde_json::to_value(options)?;
        if a.limits == Limits::Enforce {
            j["limits"] = serde_json::to_value(limits)?;
        }
        return print_json(&j);
    }
    outln!(
        "{} on {} ({}), strategy {}{}",
        run.result.vehicle,
        r.name(),
        r.source(),
        run.result.strategy,
        if run.result.provisional_map {
            "  [PROVISIONAL motor map]"
        } else {
            ""
        }
    );
    out!("{}", kv(&result_pairs(&run)));
    if let Some(s) = &r.smoothing() {
        outln!(
            "GPX elevation smoothing: {}; climb {:.1} m raw -> {:.1} m smoothed ({:.1} m removed); {} of {} points kept",
            s.method, s.climb_raw_m, s.climb_smoothed_m, s.climb_removed_m, s.points_kept, s.points_read
        );
    }
    if let Some(e) = &run.eco {
        let budget = e
            .budget_s
            .map_or_else(|| "none".to_string(), |b| format!("{:.1} min", b / 60.0));
        outln!(
            "eco: budget {budget}, trip {:.1} min{}{}; unconstrained optimum {:.1} min{}; lambda {:.1} W{}{}; {} DP passes over {} stages x {} speeds ({} transitions, {} tables{})",
            e.trip_time_s / 60.0,
            e.budget_slack_s
                .map_or_else(String::new, |s| format!(" ({:.1} s unused)", s)),
            if e.charging_time_s > 0.0 {
                format!(", {:.1} min of it charging", e.charging_time_s / 60.0)
            } else {
                String::new()
            },
            e.unconstrained_time_s / 60.0,
            e.min_time_s
                .map_or_else(String::new, |t| format!(", fastest {:.1} min", t / 60.0)),
            e.lambda_w,
            e.optimality_gap_wh.map_or_else(String::new, |g| format!(
                "; within {g:.2} Wh of the best grid profile in the budget"
            )),
            e.mixed_at_km
                .map_or_else(String::new, |k| format!("; mixed at km {k:.1}")),
            e.dp_passes,
            e.stages,
            e.grid_speeds,
            e.transitions,
            e.tables,
            e.slope_grid_step.map_or_else(String::new, |g| format!(
                ", {} segments interpolated on a {g} grid of sin(slope)",
                e.interpolated_segments
            )),
        );
    }
    print_warnings(&run)?;
    if a.limits == Limits::Enforce {
        super::cycle::print_limits(&limits)?;
    }
    if let Some(p) = &a.csv {
        outln!("segments: {}", p.display());
    }
    for p in plots {
        outln!("figure: {}", p.display());
    }
    Ok(())
}
