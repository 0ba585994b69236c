//! Regression tests of issue #13 through the binary, the I/O and message half: a closed
//! stdout, the input cap and its flag, `--jobs`, one-line errors, negative option values and
//! output files that are complete or absent.

mod common;

use common::{evenergy, temp_dir};
use std::io::{Read, Write};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_evenergy"));
    // A panic would print a backtrace; the tests want to see that there is none.
    c.env_remove("RUST_BACKTRACE");
    c
}

/// Run `args` with stdout a pipe whose reader reads `read` bytes and then closes it; the
/// exit status and stderr.
fn with_stdout_closed(args: &[&str], read: usize) -> (std::process::ExitStatus, String) {
    let mut child = bin()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    if read > 0 {
        let mut buf = vec![0u8; read];
        stdout.read_exact(&mut buf).unwrap();
    }
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn broken_pipe_ends_quietly_with_exit_0() {
    // The command, the reader gone after 10 bytes (`| head -c 10`), and the reader
    // gone before the first byte.
    let sweep = [
        "sweep",
        "--vehicle",
        "iwm-aev",
        "--grade-deg",
        "0,5",
        "--speed-kmh",
        "1:120:0.05",
        "--format",
        "json",
    ];
    for read in [10, 0] {
        let (status, stderr) = with_stdout_closed(&sweep, read);
        assert!(status.success(), "read {read}: {status:?}: {stderr}");
        assert_eq!(stderr, "", "read {read}");
    }
}

#[test]
fn every_printing_command_ends_quietly_when_stdout_is_closed() {
    let commands: &[&[&str]] = &[
        &["list"],
        &["list", "motors", "--format", "json"],
        &["vehicles"],
        &["cycles"],
        &["vehicle", "--vehicle", "iwm-aev"],
        &["cycle", "--vehicle", "iwm-aev", "--cycle", "udds"],
        &[
            "cycle",
            "--vehicle",
            "iwm-aev",
            "--cycle",
            "udds",
            "--limits",
            "enforce",
        ],
        &[
            "steady",
            "--vehicle",
            "iwm-aev",
            "--speed-kmh",
            "40",
            "--grade-deg",
            "-3",
        ],
        &["sweep", "--vehicle", "iwm-aev", "--grade-deg", "0,5"],
        &["optimum", "--vehicle", "iwm-aev", "--grade-deg", "2"],
        &["map", "--motor", "pd18-adjusted", "--kind", "motoring"],
        &["route", "--vehicle", "iwm-aev", "--route", "ridge-loop"],
        &[
            "compare",
            "--vehicles",
            "baseline-ev,iwm-aev",
            "--cycle",
            "udds",
        ],
        &["batch", "--params"],
        &["batch", "--plan", "cargo-rolling-grid", "--check"],
        &["batch", "--plan", "cargo-rolling-grid"],
        &["sensitivity", "--plan", "cargo-rolling-grid"],
        &["calibrate", "--check-only"],
    ];
    for args in commands {
        let (status, stderr) = with_stdout_closed(args, 0);
        assert!(status.success(), "{args:?}: {status:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(!stderr.contains("Broken pipe"), "{args:?}: {stderr}");
    }
}

/// The one line on stderr of a failed run.
fn error_line(args: &[&str]) -> String {
    let out = evenergy(args);
    assert!(!out.status.success(), "{args:?} succeeded");
    let e = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
    assert!(e.starts_with("error: "), "{e}");
    e.trim_end().to_string()
}

#[test]
fn dev_zero_as_a_vehicle_is_a_prompt_clean_error() {
    let t0 = Instant::now();
    let e = error_line(&["vehicle", "--vehicle", "/dev/zero"]);
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    assert_eq!(
        e,
        "error: /dev/zero: cannot read: not a regular file (a character device); give a file"
    );
}

#[test]
fn a_100_mb_bill_of_materials_is_refused_quickly_and_the_flag_raises_the_cap() {
    let d = temp_dir("hardening-big");
    let p = d.join("bom.toml");
    std::fs::File::create(&p)
        .unwrap()
        .set_len(100 << 20)
        .unwrap();
    let path = p.to_str().unwrap();
    let t0 = Instant::now();
    let e = error_line(&["vehicle", "--vehicle", path]);
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    assert!(e.contains("bom.toml"), "{e}");
    assert!(e.contains("input size cap of 64 MiB"), "{e}");
    assert!(e.contains("--max-input-mb"), "{e}");
    // Raised (the flag is global: before or after the command), the file is read and
    // parsed: a TOML error at its first byte, not the cap.
    for args in [
        ["--max-input-mb", "200", "vehicle", "--vehicle", path],
        ["vehicle", "--max-input-mb", "200", "--vehicle", path],
    ] {
        let e = error_line(&args);
        assert!(!e.contains("cap"), "{e}");
        assert!(e.contains("line 1, column 1"), "{e}");
    }
    // Lowered, a shipped-size file is refused with the cap named.
    let small = d.join("c.csv");
    std::fs::write(
        &small,
        "time_s,speed_mps\n".to_string() + &"0,0\n".repeat(300_000),
    )
    .unwrap();
    let e = error_line(&[
        "--max-input-mb",
        "1",
        "cycle",
        "--vehicle",
        "iwm-aev",
        "--cycle",
        small.to_str().unwrap(),
    ]);
    assert!(e.contains("input size cap of 1 MiB"), "{e}");
    let e = error_line(&["--max-input-mb", "0", "list"]);
    assert!(e.contains("--max-input-mb 0"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn an_endless_pipe_as_input_is_refused_at_the_cap() {
    let mut child = bin()
        .args(["--max-input-mb", "1", "vehicle", "--vehicle", "/dev/stdin"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let feeder = std::thread::spawn(move || {
        let block = vec![b'#'; 1 << 16];
        let mut n = 0u64;
        while stdin.write_all(&block).is_ok() {
            n += block.len() as u64;
        }
        n
    });
    let out = child.wait_with_output().unwrap();
    let fed = feeder.join().unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        e.contains("the input goes on past 1048576 bytes, more than the input size cap of 1 MiB"),
        "{e}"
    );
    // It stopped reading at the cap (plus what the pipe buffers).
    assert!(fed < 8 << 20, "{fed} bytes fed");
}

#[test]
fn jobs_100000_on_a_12_run_plan_is_capped_with_a_note() {
    let t0 = Instant::now();
    let out = bin()
        .args([
            "batch",
            "--plan",
            "cargo-rolling-grid",
            "--jobs",
            "100000",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    assert!(t0.elapsed() < Duration::from_secs(60), "{:?}", t0.elapsed());
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let cap = (4 * cores).min(12);
    let expected = format!("note: 100000 worker threads asked for, capped at {cap} (");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with(&expected), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["jobs"].as_u64(), Some(cap as u64), "{v}");
    assert_eq!(v["runs"].as_u64(), Some(12), "{v}");
}

#[test]
fn a_missing_file_names_its_cause_once() {
    let e = error_line(&["vehicle", "--vehicle", "no/such/car.toml"]);
    assert_eq!(e.matches("No such file").count(), 1, "{e}");
    let e = error_line(&["cycle", "--vehicle", "iwm-aev", "--cycle", "no/such.csv"]);
    assert_eq!(e.matches("No such file").count(), 1, "{e}");
    let e = error_line(&["route", "--vehicle", "iwm-aev", "--route", "no/such.csv"]);
    assert_eq!(e.matches("No such file").count(), 1, "{e}");
    let e = error_line(&[
        "route",
        "--vehicle",
        "iwm-aev",
        "--route",
        "ridge-loop",
        "--chargers",
        "no/such.csv",
    ]);
    assert_eq!(e.matches("No such file").count(), 1, "{e}");
}

#[test]
fn a_multi_line_parser_message_is_printed_on_one_line() {
    let d = temp_dir("hardening-motor");
    std::fs::write(
        d.join("m.toml"),
        "name = \"m\"\n[envelope]\nmax_speed_rpm = [1]\n",
    )
    .unwrap();
    let e = error_line(&[
        "map",
        "--motor",
        d.join("m.toml").to_str().unwrap(),
        "--kind",
        "motoring",
    ]);
    assert!(e.contains("m.toml: line 3, column 17: invalid type"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn negative_numbers_are_option_values() {
    // Reaches validation, which says what is wrong.
    let e = error_line(&[
        "route",
        "--vehicle",
        "iwm-aev",
        "--route",
        "ridge-loop",
        "--segment-m",
        "-100",
    ]);
    assert!(e.contains("segment_length_m` = -100"), "{e}");
    // A negative grade is a grade.
    let v = common::json(&[
        "steady",
        "--vehicle",
        "iwm-aev",
        "--speed-kmh",
        "40",
        "--grade-deg",
        "-3",
        "--format",
        "json",
    ]);
    assert!(v["energy_wh_per_km"].as_f64().unwrap() < 0.0, "{v}");
    // Every numeric option takes a negative number to its own check, never to clap's
    // "unexpected argument".
    let cases: &[&[&str]] = &[
        &[
            "steady",
            "--vehicle",
            "iwm-aev",
            "--grade-deg",
            "0",
            "--speed-kmh",
            "-40",
        ],
        &[
            "sweep",
            "--vehicle",
            "iwm-aev",
            "--grade-deg",
            "-1,-2",
            "--speed-kmh",
            "-5:10:1",
        ],
        &["optimum", "--vehicle", "iwm-aev", "--grade-deg", "-1e1"],
        &[
            "cycle",
            "--vehicle",
            "iwm-aev",
            "--cycle",
            "udds",
            "--grade-pct",
            "-2",
        ],
        &[
            "cycle",
            "--vehicle",
            "iwm-aev",
            "--cycle",
            "udds",
            "--repeat",
            "-1",
        ],
        &[
            "route",
            "--vehicle",
            "iwm-aev",
            "--route",
            "ridge-loop",
            "--accel-mps2",
            "-1",
        ],
        &[
            "route",
            "--vehicle",
            "iwm-aev",
            "--route",
            "ridge-loop",
            "--decel-mps2",
            "-1",
        ],
        &[
            "route",
            "--vehicle",
            "iwm-aev",
            "--route",
            "ridge-loop",
            "--max-speed-kmh",
            "-1",
        ],
        &[
            "route",
            "--vehicle",
            "iwm-aev",
            "--route",
            "ridge-loop",
            "--speed-step-kmh",
            "-1",
        ],
        &[
            "route",
            "--vehicle",
            "iwm-aev",
            "--route",
            "ridge-loop",
            "--charge-to",
            "-0.5",
        ],
        &[
            "route",
            "--vehicle",
            "iwm-aev",
            "--route",
            "ridge-loop",
            "--reserve",
            "-0.5",
        ],
        &[
            "route",
            "--vehicle",
            "iwm-aev",
            "--route",
            "ridge-loop",
            "--gpx-sigma-m",
            "-5",
        ],
        &[
            "route",
            "--vehicle",
            "iwm-aev",
            "--route",
            "ridge-loop",
            "--gpx-hysteresis-m",
            "-5",
        ],
        &[
            "route",
            "--vehicle",
            "iwm-aev",
            "--route",
            "ridge-loop",
            "--gpx-median-m",
            "-5",
        ],
        &["batch", "--plan", "cargo-rolling-grid", "--jobs", "-2"],
        &["--max-input-mb", "-1", "list"],
    ];
    for args in cases {
        let out = evenergy(args);
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(!e.contains("unexpected argument"), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
}

#[test]
fn a_killed_batch_leaves_no_truncated_file_under_the_final_name() {
    let d = temp_dir("hardening-kill");
    let out = d.join("rows.csv");
    let previous = d.join("previous.csv");
    std::fs::write(&previous, "run_id\n0\n").unwrap();
    for (target, before) in [(&out, None), (&previous, Some("run_id\n0\n"))] {
        let mut child = bin()
            .args([
                "batch",
                "--plan",
                "udds-million",
                "--out",
                target.to_str().unwrap(),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Kill it once it has written rows (its temporary file has grown), or after 20 s.
        let t0 = Instant::now();
        loop {
            let grown = std::fs::read_dir(&d).unwrap().flatten().any(|e| {
                e.file_name().to_string_lossy().starts_with('.')
                    && e.metadata().is_ok_and(|m| m.len() > 0)
            });
            if grown || t0.elapsed() > Duration::from_secs(20) {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        child.kill().unwrap();
        child.wait().unwrap();
        match before {
            None => assert!(!target.exists(), "{} exists", target.display()),
            Some(text) => assert_eq!(std::fs::read_to_string(target).unwrap(), text),
        }
    }
    // A complete run renames its file into place and leaves no temporary file.
    let small = d.join("small.csv");
    let o = evenergy(&[
        "batch",
        "--plan",
        "cargo-rolling-grid",
        "--out",
        small.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(std::fs::read_to_string(&small).unwrap().lines().count(), 13);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn output_files_of_other_commands_leave_no_temporary_files() {
    let d = temp_dir("hardening-outputs");
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    let runs: Vec<Vec<String>> = vec![
        vec![
            "cycle".into(),
            "--vehicle".into(),
            "iwm-aev".into(),
            "--cycle".into(),
            "udds".into(),
            "--trace".into(),
            p("trace.csv"),
        ],
        vec![
            "sweep".into(),
            "--vehicle".into(),
            "iwm-aev".into(),
            "--grade-deg".into(),
            "0".into(),
            "--csv".into(),
            p("curves.csv"),
        ],
        vec![
            "map".into(),
            "--motor".into(),
            "pd18-adjusted".into(),
            "--kind".into(),
            "motoring".into(),
            "--plot".into(),
            p("map.png"),
            "--export".into(),
            p("map.csv"),
        ],
        vec![
            "route".into(),
            "--vehicle".into(),
            "iwm-aev".into(),
            "--route".into(),
            "ridge-loop".into(),
            "--csv".into(),
            p("segments.csv"),
            "--plot".into(),
            p("route.svg"),
        ],
    ];
    for args in &runs {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = evenergy(&a);
        assert!(
            o.status.success(),
            "{a:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "curves.csv",
            "map.csv",
            "map.png",
            "route-elevation.svg",
            "route-soc.svg",
            "route.svg",
            "segments.csv",
            "trace.csv"
        ]
    );
    assert!(std::fs::read(d.join("map.png"))
        .unwrap()
        .starts_with(b"\x89PNG"));
    std::fs::remove_dir_all(&d).ok();
}

/// A stderr whose reader has gone before anything is written: a warning does not end a
/// command that worked, and an error keeps its exit status (a panic exits with 101).
#[test]
fn a_stderr_whose_reader_has_gone_loses_the_line_not_the_exit_status() {
    let rows = temp_dir("stderr-gone").join("rows.csv");
    let run = |args: &str| {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        bin()
            .args(args.split(' '))
            .stdout(Stdio::null())
            .stderr(writer)
            .status()
            .unwrap()
    };
    // A grade steeper than any public road: computed, with a warning on stderr.
    let warned = run("steady --vehicle iwm-aev --speed-kmh 20 --grade-deg 20");
    assert_eq!(warned.code(), Some(0), "{warned:?}");
    let failed = run("cycle --vehicle no-such-vehicle.toml --cycle udds");
    assert_eq!(failed.code(), Some(1), "{failed:?}");
    // More jobs than runs: a note on stderr.
    let noted = run(&format!(
        "batch --plan udds-million --runs 0..10 --jobs 100000 --out {}",
        rows.display()
    ));
    assert_eq!(noted.code(), Some(0), "{noted:?}");
}
