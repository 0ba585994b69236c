//! `evenergy`: command-line front end of the evenergy model.
// Warnings and errors go through `output::note`, which cannot panic on a stderr that has gone.
#![deny(clippy::print_stderr)]

mod commands;
mod output;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::process::ExitCode;

/// Energy use of electric vehicles: drive cycles, slopes, optimal speed, the reference paper.
#[derive(Parser)]
#[command(name = "evenergy", version, about, long_about = None)]
struct Cli {
    /// Largest input file read, MiB (default 64): a bigger vehicle, motor, map, cycle, route,
    /// plan or targets file is refused before it is read.
    #[arg(long, global = true, value_name = "MIB")]
    max_input_mb: Option<u64>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-ins: vehicles, motors, cycles, routes, plans (all when no kind is given).
    List(commands::catalog::ListKindArgs),
    /// List the built-in vehicles (alias of `list vehicles`).
    Vehicles(commands::catalog::ListArgs),
    /// List the built-in drive cycles (alias of `list cycles`).
    Cycles(commands::catalog::ListArgs),
    /// Show a vehicle's parameters, computed mass and auxiliary (SSCM) totals.
    Vehicle(commands::vehicle::VehicleArgs),
    /// Simulate a drive cycle.
    Cycle(commands::cycle::CycleArgs),
    /// Drive at one constant speed on a slope.
    Steady(commands::steady::SteadyArgs),
    /// Energy per km over a speed range, at one or more slopes.
    Sweep(commands::steady::SweepArgs),
    /// The energy-optimal constant speed on a slope.
    Optimum(commands::steady::OptimumArgs),
    /// A motor's efficiency map: summary, heat-map figure, CSV export.
    Map(commands::map::MapArgs),
    /// Fit motor loss models and unstated vehicle parameters to published results.
    Calibrate(commands::calibrate::CalibrateArgs),
    /// Run a parameter study (grid or Monte Carlo) in parallel, streaming rows to CSV or Parquet.
    Batch(commands::batch::BatchArgs),
    /// Which of a plan's parameters moves its outputs most (one at a time; tornado chart).
    Sensitivity(commands::batch::SensitivityArgs),
    /// Drive a route (CSV, GPX or built-in) with a speed strategy: constant, limits, paper, eco.
    Route(commands::route::RouteArgs),
    /// Compare two vehicles on a cycle or a route and attribute the difference step by step.
    Compare(commands::compare::CompareArgs),
    /// Import a vehicle from another tool (FASTSim 3 BEV YAML) as evenergy files.
    Import(commands::import::ImportArgs),
    /// Regenerate the reference paper as a report folder (HTML, Markdown, figures, CSV).
    Reproduce(commands::reproduce::ReproduceArgs),
    /// The model against measured vehicles (labels, dynamometer, driver reports), with rms.
    Validate(commands::validate::ValidateArgs),
}

fn run(cli: Cli) -> anyhow::Result<()> {
    if let Some(mb) = cli.max_input_mb {
        if mb == 0 {
            anyhow::bail!("--max-input-mb 0: give at least 1 (MiB)");
        }
        evenergy::files::set_max_input_bytes(mb.saturating_mul(1 << 20));
    }
    match cli.command {
        Command::List(a) => commands::catalog::list(&a),
        Command::Vehicles(a) => commands::catalog::vehicles(&a),
        Command::Cycles(a) => commands::catalog::cycles(&a),
        Command::Vehicle(a) => commands::vehicle::run(&a),
        Command::Cycle(a) => commands::cycle::run(&a),
        Command::Steady(a) => commands::steady::run_steady(&a),
        Command::Sweep(a) => commands::steady::run_sweep(&a),
        Command::Optimum(a) => commands::steady::run_optimum(&a),
        Command::Map(a) => commands::map::run(&a),
        Command::Calibrate(a) => commands::calibrate::run(&a),
        Command::Batch(a) => commands::batch::run_batch(&a),
        Command::Sensitivity(a) => commands::batch::run_sensitivity(&a),
        Command::Route(a) => commands::route::run(&a),
        Command::Compare(a) => commands::compare::run(&a),
        Command::Reproduce(a) => commands::reproduce::run(&a),
        Command::Validate(a) => commands::validate::run(&a),
        Command::Import(a) => commands::import::run(&a),
    }
}

/// Every command of `cmd` and below it takes negative numbers as option values
/// (`--segment-m -100` reaches validation, `--grade-deg -3` is a grade).
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.allow_negative_numbers(true)
        .mut_subcommands(negative_numbers)
}

fn main() -> ExitCode {
    let matches = negative_numbers(Cli::command()).get_matches();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    match run(cli).and_then(|()| output::flush_out()) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of stdout has gone (`| head`): end quietly, as other Unix tools do.
        Err(e) if e.chain().any(|c| c.is::<output::StdoutClosed>()) => ExitCode::SUCCESS,
        Err(e) => {
            output::note(format_args!(
                "error: {}",
                evenergy::error::one_line(e.as_ref())
            ));
            ExitCode::FAILURE
        }
    }
}
