//! `wallwheel`: the headless scenario runner.
//!
//! ```text
//! wallwheel run SCENARIO.toml [--out TRAJ.csv] [--summary]
//! wallwheel hash SCENARIO.toml
//! wallwheel repro --out DIR [--scenes DIR] [--only N[,N...]]
//! ```
//! Bad input exits with code 2 and one line on stderr; an output that cannot be written, 1.

mod repro;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use wallwheel::scenario::{csv_header, RunSummary, Sample, Scenario};

const USAGE: &str = "usage: wallwheel run SCENARIO.toml [--out TRAJ.csv] [--summary]\n       wallwheel hash SCENARIO.toml";

enum Failure {
    /// Bad input: exit 2.
    Input(String),
    /// The output could not be written: exit 1.
    Output(String),
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Output(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
    }
}

fn run(args: &[String]) -> Result<(), Failure> {
    let usage = |m: &str| {
        Failure::Input(format!(
            "{m}; usage: wallwheel run SCENARIO.toml [--out TRAJ.csv] [--summary] | wallwheel hash SCENARIO.toml"
        ))
    };
    match args.first().map(String::as_str) {
        Some("run") => {
            let mut scenario = None;
            let mut out = None;
            let mut summary = false;
            let mut it = args[1..].iter();
            while let Some(a) = it.next() {
                match a.as_str() {
                    "--out" => {
                        out = Some(PathBuf::from(
                            it.next().ok_or_else(|| usage("--out needs a file"))?,
                        ))
                    }
                    "--summary" => summary = true,
                    s if s.starts_with('-') => return Err(usage(&format!("unknown option {s}"))),
                    s if scenario.is_none() => scenario = Some(PathBuf::from(s)),
                    s => return Err(usage(&format!("unexpected argument {s}"))),
                }
            }
            let scenario = scenario.ok_or_else(|| usage("run needs a scenario file"))?;
            cmd_run(&scenario, out.as_deref(), summary)
        }
        Some("hash") => {
            let [_, path] = args else {
                return Err(usage("hash takes exactly one scenario file"));
            };
            let s = load(Path::new(path))?;
            let r = s.run(|_| {}).map_err(|e| Failure::Input(e.to_string()))?;
            println!("{:016x}", r.hash);
            Ok(())
        }
        Some("repro") => repro::main(&args[1..]).map_err(|(m, code)| {
            if code == 2 {
                Failure::Input(m)
            } else {
                Failure::Output(m)
            }
        }),
        Some("-h" | "--help" | "help") => {
            println!(
                "{USAGE}\n       {}",
                repro::USAGE.trim_start_matches("usage: ")
            );
            Ok(())
        }
        Some(other) => Err(usage(&format!("unknown command {other}"))),
        None => Err(usage("no command")),
    }
}

fn load(path: &Path) -> Result<Scenario, Failure> {
    Scenario::load(path).map_err(|e| Failure::Input(e.to_string()))
}

fn cmd_run(path: &Path, out: Option<&Path>, summary: bool) -> Result<(), Failure> {
    let s = load(path)?;
    let mut writer = match out {
        Some(p) => {
            let f = std::fs::File::create(p)
                .map_err(|e| Failure::Output(format!("{}: cannot create: {e}", p.display())))?;
            Some((p, std::io::BufWriter::new(f)))
        }
        None => None,
    };
    let mut io_err = None;
    let mut write_line = |line: &str| {
        if let Some((p, w)) = writer.as_mut() {
            if io_err.is_none() {
                if let Err(e) = writeln!(w, "{line}") {
                    io_err = Some(format!("{}: cannot write: {e}", p.display()));
                }
            }
        }
    };
    write_line(&csv_header());
    let result = s.run(|v| write_line(&Sample::of(v).csv_row()));
    let r = result.map_err(|e| Failure::Input(e.to_string()))?;
    if let Some((p, mut w)) = writer {
        if let Some(e) = io_err {
            return Err(Failure::Output(e));
        }
        w.flush()
            .map_err(|e| Failure::Output(format!("{}: cannot write: {e}", p.display())))?;
    }
    if summary {
        println!("{}", summary_json(path, &s, &r));
    }
    Ok(())
}

/// The one-line JSON summary.
fn summary_json(path: &Path, s: &Scenario, r: &RunSummary) -> String {
    let f = &r.final_sample;
    let num = |x: f64| {
        if x.is_finite() {
            format!("{x}")
        } else {
            "null".into()
        }
    };
    let arr = |a: [f64; 3]| format!("[{},{},{}]", num(a[0]), num(a[1]), num(a[2]));
    let path_json = path
        .display()
        .to_string()
        .replace('\\', "\\\\")
        .replace('"', "\\\"");
    format!(
        concat!(
            "{{\"scenario\":\"{}\",\"model\":\"{}\",\"steps\":{},\"t\":{},\"position\":{},",
            "\"velocity\":{},\"yaw\":{},\"pitch\":{},\"roll\":{},\"speed\":{},\"yaw_rate\":{},",
            "\"distance\":{},\"max_lat_speed\":{},\"hash\":\"{:016x}\"}}"
        ),
        path_json,
        s.model.name(),
        r.steps,
        num(f.t),
        arr(f.position),
        arr(f.velocity),
        num(f.yaw),
        num(f.pitch),
        num(f.roll),
        num(f.speed),
        num(f.yaw_rate),
        num(r.distance),
        num(r.max_lat_speed),
        r.hash
    )
}
