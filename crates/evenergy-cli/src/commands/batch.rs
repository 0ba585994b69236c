//! `evenergy batch` (parameter studies in parallel, streamed to CSV or Parquet) and
//! `evenergy sensitivity` (one-at-a-time tornado of a plan's varied parameters).

use crate::output::{out, outln, print_json, Format, Table};
use anyhow::{bail, Context};
use clap::Args;
use evenergy::files::PendingFile;
use evenergy::sim::{KernelChoice, KernelRequest};
use evenergy::study::batch::{
    worker_threads, Batch, CsvSink, NullSink, Plan, RowSink, RunOptions, Sensitivity,
    SensitivityBar, Summary,
};
use evenergy::vehicle::VehicleParam;
use evenergy_report::{chart, figures::tornado::tornado_chart};
use std::fs::File;
use std::io::BufWriter;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `A..B` as a range of run ids.
fn parse_runs(s: &str) -> Result<Range<u64>, String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("`{s}`: give a range of run ids A..B, e.g. 0..1000"))?;
    let id = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|_| format!("`{s}`: `{t}` is not a run id (a whole number >= 0)"))
    };
    Ok(id(a)?..id(b)?)
}

/// Arguments of `evenergy batch`.
#[derive(Args)]
pub struct BatchArgs {
    /// Built-in plan name (paper-uncertainty, udds-million, cargo-rolling-grid) or path to a
    /// plan TOML (format: data/plans/README.md; `--params` lists the parameter keys).
    #[arg(long, required_unless_present = "params")]
    pub plan: Option<String>,
    /// Run only the runs with ids A..B (A included, B not; A < B <= the plan's run count), a
    /// shard: shards written one after the other equal the full run, and the summary is over
    /// the shard's rows.
    #[arg(long, value_name = "A..B", value_parser = parse_runs)]
    pub runs: Option<Range<u64>>,
    /// List the parameter keys a plan can vary, with unit and range, and exit.
    #[arg(long, conflicts_with_all = ["plan", "runs", "out", "check"])]
    pub params: bool,
    /// Write one row per run, sorted by run id: `.csv`, or `.parquet`. Without it only the
    /// summary is printed.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// `auto` (the AVX2 lockstep where it applies, else the scalar kernel, else the general
    /// step), `scalar` (never SIMD) or `general` (the general step, run by run). The summary
    /// says which ran and why a faster one did not.
    #[arg(long, default_value = "auto")]
    pub kernel: KernelRequest,
    /// Validate the plan and show what it would run, without running it.
    #[arg(long)]
    pub check: bool,
    /// Output format of the summary.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `evenergy sensitivity`.
#[derive(Args)]
pub struct SensitivityArgs {
    /// Built-in plan name or path to a plan TOML; its varied parameters are moved one at a
    /// time from their median to their low (p5, or smallest grid value) and high (p95, or
    /// largest grid value) ends.
    #[arg(long)]
    pub plan: String,
    /// Output columns to report (comma separated; default: every `saving_pct` output, or every
    /// `energy_wh_per_km` output when the plan compares nothing).
    #[arg(long, value_delimiter = ',')]
    pub output: Vec<String>,
    /// Draw a tornado chart here (`.png` or `.svg`). With several outputs, one chart per
    /// output, named `STEM-OUTPUT.EXT`.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum OutKind {
    Csv,
    Parquet,
}

fn out_kind(path: &Path) -> anyhow::Result<OutKind> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "csv" => Ok(OutKind::Csv),
        "parquet" => {
            if cfg!(feature = "parquet") {
                Ok(OutKind::Parquet)
            } else {
                bail!(
                    "--out {}: this evenergy was built without the `parquet` feature; write .csv",
                    path.display()
                )
            }
        }
        _ => bail!(
            "--out {}: the extension must be .csv or .parquet",
            path.display()
        ),
    }
}

fn plural(n: u64, word: &str) -> String {
    if n == 1 {
        format!("{n} {word}")
    } else {
        format!("{n} {word}s")
    }
}

fn load_batch(plan: &str) -> anyhow::Result<Batch> {
    let plan = Plan::load(plan)?;
    Ok(Batch::new(plan)?)
}

fn provisional(b: &Batch) -> Vec<String> {
    b.vehicles()
        .iter()
        .filter(|v| v.is_provisional())
        .map(|v| format!("{} ({})", v.name(), v.powertrain().motor().name()))
        .collect()
}

/// The worker pool for `runs` runs: `--jobs` capped at a multiple of the cores and at the
/// runs ([`worker_threads`]), with a note on stderr when it was cut.
fn thread_pool(jobs: Option<usize>, runs: u64) -> anyhow::Result<rayon::ThreadPool> {
    if jobs == Some(0) {
        bail!("--jobs 0: give at least one worker thread");
    }
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let w = worker_threads(jobs, runs, cores);
    if let Some(note) = &w.note {
        crate::output::note(note);
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(w.threads)
        .build()
        .context("cannot start the worker threads")
}

/// `evenergy batch`.
pub fn run_batch(a: &BatchArgs) -> anyhow::Result<()> {
    if a.params {
        return print_params(a.format);
    }
    let Some(plan_name) = a.plan.as_deref() else {
        bail!("--plan: name a plan (or give --params to list the parameter keys)");
    };
    let kind = a.out.as_deref().map(out_kind).transpose()?;
    let b = load_batch(plan_name)?;
    let plan = b.plan();
    let runs = match b.check_runs(a.runs.clone()) {
        Ok(r) => r,
        Err(_) => {
            let r = a.runs.clone().unwrap_or_default();
            bail!(
                "--runs {}..{}: need A < B <= {}, the number of runs of plan {}",
                r.start,
                r.end,
                b.run_count(),
                plan.name()
            )
        }
    };
    let header = b.header();
    if a.check {
        return print_check(&b, &runs, a.format);
    }
    let pool = thread_pool(a.jobs, runs.end - runs.start)?;
    let jobs = pool.current_num_threads();
    // Rows go to a temporary file renamed to `--out` when the batch is complete, so a
    // batch that fails or is killed leaves no truncated file under that name.
    let pending = a.out.as_deref().map(PendingFile::new);
    let mut sink: Box<dyn RowSink + Send> = match (&pending, kind) {
        (Some(p), Some(OutKind::Csv)) => {
            let f = File::create(p.temp_path()).with_context(|| format!("cannot write {p}"))?;
            Box::new(
                CsvSink::new(BufWriter::with_capacity(1 << 20, f), &header)
                    .with_context(|| format!("cannot write {p}"))?,
            )
        }
        #[cfg(feature = "parquet")]
        (Some(p), Some(OutKind::Parquet)) => Box::new(
            evenergy_report::results_parquet::ParquetSink::create(p.temp_path(), &header)
                .with_context(|| format!("cannot write {p}"))?,
        ),
        _ => Box::new(NullSink),
    };
    let bar = indicatif::ProgressBar::new(runs.end - runs.start);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {human_pos}/{human_len} runs  {per_sec}  ETA {eta}",
        )
        .map(|s| s.progress_chars("=> "))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let options = RunOptions {
        runs: a.runs.clone(),
        kernel: a.kernel,
        ..RunOptions::default()
    };
    let t0 = Instant::now();
    let summary = pool.install(|| b.run(&options, sink.as_mut(), &|done| bar.set_position(done)));
    bar.finish_and_clear();
    let summary = summary.with_context(|| match &a.out {
        Some(p) => format!("batch {} to {}", plan.name(), p.display()),
        None => format!("batch {}", plan.name()),
    })?;
    drop(sink);
    if let Some(p) = pending {
        let shown = p.to_string();
        p.commit()
            .with_context(|| format!("cannot write {shown}"))?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let shown = Shown {
        jobs,
        wall_s: wall,
        runs,
        out: a.out.as_deref(),
        kernel: b.kernel(a.kernel),
    };
    print_summary(&b, &summary, &shown, a.format)
}

/// What `evenergy batch` ran, for its summary.
struct Shown<'a> {
    jobs: usize,
    wall_s: f64,
    runs: Range<u64>,
    out: Option<&'a Path>,
    kernel: KernelChoice,
}

/// `evenergy batch --params`: every parameter key with its unit and range.
fn print_params(format: Format) -> anyhow::Result<()> {
    if format == Format::Json {
        let keys: Vec<serde_json::Value> = VehicleParam::ALL
            .iter()
            .map(|p| {
                serde_json::json!({
                    "key": p.key(),
                    "unit": p.unit(),
                    "range": p.range().to_string(),
                    "physical_range": p.range_text(),
                    "why": p.bound().why,
                    "description": p.description(),
                })
            })
            .collect();
        return print_json(&serde_json::json!({ "parameters": keys }));
    }
    let mut t = Table::new(&["key", "unit", "range", "physical range", "what"]);
    for p in VehicleParam::ALL {
        t.row(&[
            p.key().to_string(),
            p.unit().to_string(),
            p.range().to_string(),
            p.range_text(),
            p.description().to_string(),
        ]);
    }
    out!("{}", t.render());
    outln!("A key applies to every vehicle of a plan; VEHICLE/KEY applies it to one.");
    Ok(())
}

fn print_check(b: &Batch, runs: &Range<u64>, format: Format) -> anyhow::Result<()> {
    let plan = b.plan();
    if format == Format::Json {
        let params: Vec<serde_json::Value> = plan
            .parameters()
            .iter()
            .map(|p| serde_json::json!({"key": p.key, "spec": p.spec.to_string()}))
            .collect();
        return print_json(&serde_json::json!({
            "plan": plan.name(),
            "valid": true,
            "runs": b.run_count(),
            "first_run_id": runs.start,
            "end_run_id": runs.end,
            "grid_points": b.grid_points(),
            "samples": plan.samples(),
            "seed": plan.seed(),
            "parameters": params,
            "columns": b.header(),
        }));
    }
    outln!("plan {}: valid", plan.name());
    outln!(
        "{} = {} x {} (seed {})",
        plural(b.run_count(), "run"),
        plural(b.grid_points(), "grid point"),
        plural(plan.samples(), "sample"),
        plan.seed()
    );
    if runs.end - runs.start < b.run_count() {
        outln!(
            "--runs {}..{}: a shard of {}",
            runs.start,
            runs.end,
            plural(runs.end - runs.start, "run")
        );
    }
    let mut t = Table::new(&["parameter", "how"]);
    for p in plan.parameters() {
        t.row(&[p.key.clone(), p.spec.to_string()]);
    }
    out!("{}", t.render());
    outln!("columns: {}", b.header().join(", "));
    Ok(())
}

fn fmt(v: f64) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    let a = v.abs();
    if a >= 1000.0 {
        format!("{v:.1}")
    } else if a >= 1.0 || a == 0.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.5}")
    }
}

fn print_summary(b: &Batch, s: &Summary, shown: &Shown<'_>, format: Format) -> anyhow::Result<()> {
    let plan = b.plan();
    let rate = if shown.wall_s > 0.0 {
        s.runs as f64 / shown.wall_s
    } else {
        0.0
    };
    let prov = provisional(b);
    let shard = shown.runs.start > 0 || shown.runs.end < b.run_count();
    if format == Format::Json {
        return print_json(&serde_json::json!({
            "plan": plan.name(),
            "runs": s.runs,
            "first_run_id": shown.runs.start,
            "end_run_id": shown.runs.end,
            "run_count": b.run_count(),
            "grid_points": b.grid_points(),
            "samples": plan.samples(),
            "seed": plan.seed(),
            "jobs": shown.jobs,
            "wall_time_s": shown.wall_s,
            "runs_per_s": rate,
            "kernel": shown.kernel.kernel.as_str(),
            "kernel_fallback": shown.kernel.fallback,
            "out": shown.out.map(|p| p.display().to_string()),
            "columns": b.header(),
            "provisional_maps": prov,
            "summary": s.outputs,
        }));
    }
    let what = if shard {
        format!(
            "{} {}..{} of {}",
            if s.runs == 1 { "run" } else { "runs" },
            shown.runs.start,
            shown.runs.end,
            b.run_count()
        )
    } else {
        plural(s.runs, "run")
    };
    outln!(
        "plan {}: {} ({} x {}, seed {}) on {} in {:.2} s ({:.0} runs/s)",
        plan.name(),
        what,
        plural(b.grid_points(), "grid point"),
        plural(plan.samples(), "sample"),
        plan.seed(),
        plural(shown.jobs as u64, "thread"),
        shown.wall_s,
        rate
    );
    match &shown.kernel.fallback {
        Some(why) => outln!("kernel: {} ({why})", shown.kernel.kernel),
        None => outln!("kernel: {}", shown.kernel.kernel),
    }
    if !prov.is_empty() {
        outln!("[PROVISIONAL motor maps: {}]", prov.join(", "));
    }
    if shard {
        outln!("summary over the {} of this shard", plural(s.runs, "run"));
    }
    let mut t = Table::new(&["output", "finite runs", "mean", "p5", "p50", "p95"]);
    for o in &s.outputs {
        t.row(&[
            o.output.clone(),
            o.finite_runs.to_string(),
            fmt(o.mean),
            fmt(o.p5),
            fmt(o.p50),
            fmt(o.p95),
        ]);
    }
    out!("{}", t.render());
    match shown.out {
        Some(p) => outln!("rows: {}", p.display()),
        None => outln!("rows: not written (give --out FILE.csv or FILE.parquet)"),
    }
    Ok(())
}

fn chosen_outputs(b: &Batch, asked: &[String]) -> anyhow::Result<Vec<usize>> {
    let cols = b.output_columns();
    if asked.is_empty() {
        let pick = |suffix: &str| -> Vec<usize> {
            cols.iter()
                .enumerate()
                .filter(|(_, c)| c.ends_with(suffix))
                .map(|(i, _)| i)
                .collect()
        };
        let s = pick(".saving_pct");
        return Ok(if s.is_empty() {
            pick(".energy_wh_per_km")
        } else {
            s
        });
    }
    asked
        .iter()
        .map(|name| {
            cols.iter().position(|c| c == name).ok_or_else(|| {
                anyhow::anyhow!(
                    "--output {name}: not an output of plan {}; outputs: {}",
                    b.plan().name(),
                    cols.join(", ")
                )
            })
        })
        .collect()
}

fn plot_path(base: &Path, output: &str, several: bool) -> PathBuf {
    if !several {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "tornado".into());
    let ext = base
        .extension()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "png".into());
    base.with_file_name(format!("{stem}-{output}.{ext}"))
}

/// `evenergy sensitivity`.
pub fn run_sensitivity(a: &SensitivityArgs) -> anyhow::Result<()> {
    if let Some(p) = &a.plot {
        chart::check_figure_path(p)?;
    }
    let b = load_batch(&a.plan)?;
    if b.parameter_columns().is_empty() {
        bail!(
            "plan {} varies no parameter: nothing to rank",
            b.plan().name()
        );
    }
    let outputs = chosen_outputs(&b, &a.output)?;
    let s: Sensitivity = b.sensitivity()?;
    let cols = b.output_columns();
    let mut plots = Vec::new();
    if let Some(base) = &a.plot {
        for &k in &outputs {
            let path = plot_path(base, &cols[k], outputs.len() > 1);
            chart::bar_chart(&tornado_chart(&s, k, b.plan().name(), &cols[k]), &path)?;
            plots.push(path);
        }
    }
    let prov = provisional(&b);
    if a.format == Format::Json {
        let per_output: Vec<serde_json::Value> = outputs
            .iter()
            .map(|&k| {
                let bars: Vec<serde_json::Value> = ranked(&s, k)
                    .into_iter()
                    .map(|bar| {
                        serde_json::json!({
                            "parameter": bar.parameter,
                            "nominal_value": bar.nominal_value,
                            "low_value": bar.low_value,
                            "high_value": bar.high_value,
                            "output_at_low": bar.low_outputs[k],
                            "output_at_high": bar.high_outputs[k],
                            "swing": (bar.high_outputs[k] - bar.low_outputs[k]).abs(),
                        })
                    })
                    .collect();
                serde_json::json!({
                    "output": cols[k],
                    "nominal": s.nominal_outputs[k],
                    "parameters": bars,
                })
            })
            .collect();
        return print_json(&serde_json::json!({
            "plan": b.plan().name(),
            "provisional_maps": prov,
            "outputs": per_output,
            "plots": plots.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        }));
    }
    if !prov.is_empty() {
        outln!("[PROVISIONAL motor maps: {}]", prov.join(", "));
    }
    for &k in &outputs {
        outln!(
            "{}: nominal {} (every parameter at its median)",
            cols[k],
            fmt(s.nominal_outputs[k])
        );
        let mut t = Table::new(&[
            "parameter",
            "low value",
            "high value",
            "output at low",
            "output at high",
            "swing",
        ]);
        for bar in ranked(&s, k) {
            t.row(&[
                bar.parameter.clone(),
                fmt(bar.low_value),
                fmt(bar.high_value),
                fmt(bar.low_outputs[k]),
                fmt(bar.high_outputs[k]),
                fmt((bar.high_outputs[k] - bar.low_outputs[k]).abs()),
            ]);
        }
        out!("{}", t.render());
        outln!();
    }
    for p in &plots {
        outln!("tornado: {}", p.display());
    }
    Ok(())
}

/// Bars of output `k`, widest swing first.
fn ranked(s: &Sensitivity, k: usize) -> Vec<&SensitivityBar> {
    let mut v: Vec<_> = s.bars.iter().collect();
    let swing = |b: &&SensitivityBar| {
        let w = (b.high_outputs[k] - b.low_outputs[k]).abs();
        if w.is_nan() {
            -1.0
        } else {
            w
        }
    };
    v.sort_by(|a, b| swing(b).total_cmp(&swing(a)));
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use evenergy::study::batch::Spec;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("evenergy-batch-cli-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("{e}"));
        d.join(name)
    }

    #[test]
    fn output_kinds_and_plot_names() {
        assert_eq!(out_kind(Path::new("a/r.CSV")).ok(), Some(OutKind::Csv));
        assert!(out_kind(Path::new("r.txt")).is_err());
        assert!(out_kind(Path::new("r")).is_err());
        assert_eq!(
            plot_path(Path::new("out/t.png"), "udds.saving_pct", true),
            PathBuf::from("out/t-udds.saving_pct.png")
        );
        assert_eq!(
            plot_path(Path::new("t.svg"), "x", false),
            PathBuf::from("t.svg")
        );
        assert_eq!(Spec::Fixed(0.29 + 3.0 * 0.01).to_string(), "fixed 0.32");
        assert_eq!(plural(1, "run"), "1 run");
    }

    #[test]
    fn batch_writes_every_run_sorted_and_sensitivity_plots() {
        let out = tmp("grid.csv");
        let args = BatchArgs {
            plan: Some("cargo-rolling-grid".into()),
            runs: None,
            params: false,
            out: Some(out.clone()),
            jobs: Some(2),
            kernel: KernelRequest::Auto,
            check: false,
            format: Format::Json,
        };
        run_batch(&args).unwrap_or_else(|e| panic!("{e:#}"));
        let text = std::fs::read_to_string(&out).unwrap_or_else(|e| panic!("{e}"));
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 13, "header + 12 runs");
        assert!(lines[0].starts_with("run_id,mass.cargo_mass_kg,road_load.rolling_coefficient,"));
        for (i, l) in lines[1..].iter().enumerate() {
            assert!(l.starts_with(&format!("{i},")), "row {i}: {l}");
        }
        let plot = tmp("tornado.svg");
        let s = SensitivityArgs {
            plan: "cargo-rolling-grid".into(),
            output: vec!["udds.iwm-aev.energy_wh_per_km".into()],
            plot: Some(plot.clone()),
            format: Format::Table,
        };
        run_sensitivity(&s).unwrap_or_else(|e| panic!("{e:#}"));
        assert!(plot.exists());
        let bad = SensitivityArgs {
            output: vec!["nope".into()],
            plot: None,
            ..s
        };
        assert!(run_sensitivity(&bad).is_err());
        if let Some(d) = out.parent() {
            std::fs::remove_dir_all(d).ok();
        }
    }
}
