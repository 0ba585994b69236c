//! Output helpers shared by the commands: the one writer to stdout ([`write_out`] and the
//! `out!` / `outln!` macros, which end the command quietly when the reader has gone),
//! `--format table|json`, aligned text tables, and [`note`] for warnings and errors on
//! stderr.

use clap::ValueEnum;
use serde::Serialize;
use std::io::Write;

/// Stdout was closed by its reader (`evenergy ... | head`): `main` ends quietly with exit 0,
/// as other Unix tools do.
#[derive(Debug)]
pub struct StdoutClosed;

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("stdout closed by its reader")
    }
}

impl std::error::Error for StdoutClosed {}

/// An I/O error of stdout as the command's error: a closed pipe is [`StdoutClosed`].
fn stdout_error(e: std::io::Error) -> anyhow::Error {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        StdoutClosed.into()
    } else {
        anyhow::Error::new(e).context("cannot write to stdout")
    }
}

/// Write to stdout; every command prints through this (never `print!`, which panics on a
/// closed pipe).
pub fn write_out(args: std::fmt::Arguments<'_>) -> anyhow::Result<()> {
    std::io::stdout()
        .lock()
        .write_fmt(args)
        .map_err(stdout_error)
}

/// Write one line to stderr. A stderr that cannot be written (its reader has gone, a full
/// disk) loses the line instead of panicking as `eprintln!` does: a warning must never end
/// a command that worked, nor turn an error's exit status into a panic's.
pub fn note(line: impl std::fmt::Display) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// Flush stdout at the end of a command.
pub fn flush_out() -> anyhow::Result<()> {
    std::io::stdout().lock().flush().map_err(stdout_error)
}

/// `print!` through [`write_out`], returning the error from the enclosing function.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::write_out(format_args!($($arg)*))?
    };
}

/// `println!` through [`write_out`], returning the error from the enclosing function.
macro_rules! outln {
    () => {
        $crate::output::write_out(format_args!("\n"))?
    };
    ($($arg:tt)*) => {
        $crate::output::write_out(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

pub(crate) use {out, outln};

/// Output format of every command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum Format {
    /// Aligned text for people.
    #[default]
    Table,
    /// JSON for programs.
    Json,
}

/// Print a value as pretty JSON on stdout.
pub fn print_json<T: Serialize + ?Sized>(value: &T) -> anyhow::Result<()> {
    // The finite-output invariant (a typed result; `json!` values have already turned NaN
    // into null, so their commands check the results they are built from).
    evenergy::finite::check_finite(value, || "output".into())?;
    outln!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// A text table with a header row; columns are right-aligned except the first.
#[derive(Debug, Default)]
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column names.
    pub fn new<S: ToString>(header: &[S]) -> Self {
        Self {
            header: header.iter().map(ToString::to_string).collect(),
            rows: Vec::new(),
        }
    }

    /// Add a row.
    pub fn row<S: ToString>(&mut self, cells: &[S]) {
        self.rows
            .push(cells.iter().map(ToString::to_string).collect());
    }

    /// Render with two spaces between columns.
    pub fn render(&self) -> String {
        let n = self.header.len();
        let mut w = vec![0usize; n];
        for r in std::iter::once(&self.header).chain(&self.rows) {
            for (i, c) in r.iter().enumerate().take(n) {
                w[i] = w[i].max(c.chars().count());
            }
        }
        let line = |r: &Vec<String>| {
            let mut s = String::new();
            for (i, c) in r.iter().enumerate().take(n) {
                let pad = w[i] - c.chars().count();
                if i == 0 {
                    s.push_str(c);
                    s.push_str(&" ".repeat(pad));
                } else {
                    s.push_str("  ");
                    s.push_str(&" ".repeat(pad));
                    s.push_str(c);
                }
            }
            s.trim_end().to_string()
        };
        let mut out = line(&self.header);
        out.push('\n');
        out.push_str(&"-".repeat(w.iter().sum::<usize>() + 2 * (n.saturating_sub(1))));
        out.push('\n');
        for r in &self.rows {
            out.push_str(&line(r));
            out.push('\n');
        }
        out
    }
}

/// Two-column key/value listing.
pub fn kv(pairs: &[(&str, String)]) -> String {
    let w = pairs.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    pairs
        .iter()
        .map(|(k, v)| format!("{k:<w$}  {v}\n"))
        .collect()
}

/// Parse `min:max:step` (km/h) or a single speed.
pub fn parse_range(s: &str) -> anyhow::Result<(f64, f64, f64)> {
    let parts: Vec<&str> = s.split(':').collect();
    let num = |p: &str| -> anyhow::Result<f64> {
        p.trim()
            .parse::<f64>()
            .map_err(|_| anyhow::anyhow!("`{p}` in speed range `{s}` is not a number"))
    };
    match parts.as_slice() {
        [a] => {
            let v = num(a)?;
            Ok((v, v, 1.0))
        }
        [a, b] => Ok((num(a)?, num(b)?, 1.0)),
        [a, b, c] => Ok((num(a)?, num(b)?, num(c)?)),
        _ => anyhow::bail!("speed range `{s}` must be MIN:MAX:STEP"),
    }
}
