//! `evenergy steady`, `evenergy sweep` and `evenergy optimum`.

use crate::output::{kv, out, outln, parse_range, print_json, Format, Table};
use clap::Args;
use evenergy::sim::{optimum, speed_range, steady, Drive, SteadyResult};
use evenergy::vehicle::load_vehicle;
use evenergy_report::results_csv::write_curves;

/// Arguments of `evenergy steady`.
#[derive(Args)]
pub struct SteadyArgs {
    /// Built-in vehicle name or path to a vehicle TOML.
    #[arg(long)]
    pub vehicle: String,
    /// Speed, km/h.
    #[arg(long, allow_hyphen_values = true)]
    pub speed_kmh: f64,
    /// Slope angle, degrees (negative downhill).
    #[arg(long, allow_hyphen_values = true, default_value_t = 0.0)]
    pub grade_deg: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `evenergy sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// Built-in vehicle name or path to a vehicle TOML.
    #[arg(long)]
    pub vehicle: String,
    /// Slope angles, degrees, comma separated.
    #[arg(
        long,
        allow_hyphen_values = true,
        value_delimiter = ',',
        required = true
    )]
    pub grade_deg: Vec<f64>,
    /// Speed grid MIN:MAX:STEP, km/h.
    #[arg(long, allow_hyphen_values = true, default_value = "1:120:1")]
    pub speed_kmh: String,
    /// Write the curves to this CSV.
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `evenergy optimum`.
#[derive(Args)]
pub struct OptimumArgs {
    /// Built-in vehicle name or path to a vehicle TOML.
    #[arg(long)]
    pub vehicle: String,
    /// Slope angle, degrees (negative downhill).
    #[arg(long, allow_hyphen_values = true)]
    pub grade_deg: f64,
    /// Speed grid MIN:MAX:STEP, km/h.
    #[arg(long, allow_hyphen_values = true, default_value = "1:120:1")]
    pub speed_kmh: String,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

fn steady_pairs(r: &SteadyResult) -> Vec<(&'static str, String)> {
    vec![
        ("state", r.state.as_str().to_string()),
        ("speed, km/h", format!("{}", r.speed_kmh)),
        ("grade, deg", format!("{}", r.grade_deg)),
        ("tractive force, N", format!("{:.2}", r.tractive_force_n)),
        (
            "torque per motor, N·m",
            format!("{:.2}", r.torque_per_motor_nm),
        ),
        ("motor speed, rpm", format!("{:.1}", r.motor_speed_rpm)),
        ("motor efficiency", format!("{:.4}", r.motor_efficiency)),
        ("net energy, Wh/km", format!("{:.2}", r.energy_wh_per_km)),
        (
            "  traction / regen / aux, Wh/km",
            format!(
                "{:.2} / {:.2} / {:.2}",
                r.traction_wh_per_km, r.regen_wh_per_km, r.aux_wh_per_km
            ),
        ),
        (
            "at battery terminals / wall, Wh/km",
            format!(
                "{:.2} / {:.2}",
                r.terminal_energy_wh_per_km, r.wall_energy_wh_per_km
            ),
        ),
        (
            "in envelope",
            if r.in_envelope {
                "yes".to_string()
            } else {
                format!(
                    "NO: {:.1} N·m over torque limit, {:.0} rpm over speed limit",
                    r.torque_excess_nm, r.speed_excess_rpm
                )
            },
        ),
    ]
}

fn provisional_note(v: &evenergy::vehicle::Vehicle) -> anyhow::Result<()> {
    if v.is_provisional() {
        outln!("[PROVISIONAL motor map: {}]", v.powertrain().motor().name());
    }
    Ok(())
}

/// A warning on stderr for a `--grade-deg` steeper than any road (the run goes on).
fn warn_steep(grade_deg: f64) {
    let grade = grade_deg.to_radians().tan();
    if let Some(w) = evenergy::bounds::steep_grade_warning("--grade-deg", grade) {
        crate::output::note(w);
    }
}

/// `evenergy steady`.
pub fn run_steady(a: &SteadyArgs) -> anyhow::Result<()> {
    let v = load_vehicle(&a.vehicle)?;
    let r = steady(&Drive::new(&v), a.speed_kmh, a.grade_deg)?;
    warn_steep(a.grade_deg);
    if a.format == Format::Json {
        let mut j = serde_json::to_value(r)?;
        j["provisional_map"] = v.is_provisional().into();
        return print_json(&j);
    }
    provisional_note(&v)?;
    out!("{}", kv(&steady_pairs(&r)));
    Ok(())
}

/// `evenergy sweep`.
pub fn run_sweep(a: &SweepArgs) -> anyhow::Result<()> {
    let (lo, hi, step) = parse_range(&a.speed_kmh)?;
    let range = speed_range(lo, hi, step)?;
    let v = load_vehicle(&a.vehicle)?;
    let d = Drive::new(&v);
    let mut curves = Vec::new();
    for &g in &a.grade_deg {
        let curve = range.speeds().map(|s| steady(&d, s, g));
        curves.push(curve.collect::<Result<Vec<_>, _>>()?);
    }
    for &g in &a.grade_deg {
        warn_steep(g);
    }
    if let Some(p) = &a.csv {
        write_curves(p, &curves.concat())?;
    }
    if a.format == Format::Json {
        return print_json(&curves.iter().flatten().collect::<Vec<_>>());
    }
    provisional_note(&v)?;
    let mut header = vec!["speed km/h".to_string()];
    header.extend(a.grade_deg.iter().map(|g| format!("{g} deg Wh/km")));
    let mut t = Table::new(&header);
    for i in 0..curves.first().map_or(0, Vec::len) {
        let mut row = vec![format!("{}", curves[0][i].speed_kmh)];
        for c in &curves {
            let r = &c[i];
            row.push(if r.in_envelope {
                format!("{:.2}", r.energy_wh_per_km)
            } else {
                "outside".into()
            });
        }
        t.row(&row);
    }
    out!("{}", t.render());
    if let Some(p) = &a.csv {
        outln!("curves: {}", p.display());
    }
    Ok(())
}

/// `evenergy optimum`.
pub fn run_optimum(a: &OptimumArgs) -> anyhow::Result<()> {
    let (lo, hi, step) = parse_range(&a.speed_kmh)?;
    let v = load_vehicle(&a.vehicle)?;
    let r = optimum(&Drive::new(&v), a.grade_deg, speed_range(lo, hi, step)?)?;
    warn_steep(a.grade_deg);
    if a.format == Format::Json {
        let mut j = serde_json::to_value(r.best)?;
        j["objective"] = r.objective.into();
        j["infeasible_points"] = r.infeasible_points.into();
        j["provisional_map"] = v.is_provisional().into();
        j["curve"] = serde_json::to_value(&r.curve)?;
        return print_json(&j);
    }
    provisional_note(&v)?;
    let mut pairs = vec![("objective", r.objective.to_string())];
    pairs.extend(steady_pairs(&r.best));
    pairs.push((
        "grid points outside envelope",
        r.infeasible_points.to_string(),
    ));
    out!("{}", kv(&pairs));
    Ok(())
}
