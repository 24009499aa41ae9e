//! The runner's public contract: commands, CSV, summary, hash, and exit code 2 with one line on
//! stderr for every kind of bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_wallwheel"))
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every scenario file under scenes/, subfolders included.
fn scenes() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "toml") {
                out.push(p);
            }
        }
    }
    let mut v = Vec::new();
    walk(&root().join("scenes"), &mut v);
    v.sort();
    v
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wallwheel-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

/// One CSV row as numbers.
fn numbers(row: &str) -> Vec<f64> {
    row.split(',').map(|c| c.parse().unwrap()).collect()
}

/// The CSV contract: these 25 columns first, in this order, forever.
const HEADER: &str = "t,x,y,z,yaw,pitch,roll,vx,vy,vz,speed,yaw_rate,lat_speed,w0_contact,w0_load,w0_sliding,w1_contact,w1_load,w1_sliding,w2_contact,w2_load,w2_sliding,w3_contact,w3_load,w3_sliding";
/// Columns appended after them with the drivetrain.
const APPENDED: &str = ",rpm,gear,clutch,throttle,abs,tcs,esc,w0_spin,w0_slip_ratio,w0_slip_angle,w0_drive_torque,w0_brake_torque,w1_spin,w1_slip_ratio,w1_slip_angle,w1_drive_torque,w1_brake_torque,w2_spin,w2_slip_ratio,w2_slip_angle,w2_drive_torque,w2_brake_torque,w3_spin,w3_slip_ratio,w3_slip_angle,w3_drive_torque,w3_brake_torque";

/// Every file in scenes/ (and its subfolders) runs, writes the header (the 25 contract columns,
/// then the drivetrain's) and one row of 52 numbers per step, and its
/// summary hash equals what `wallwheel hash` prints (and `hash` prints nothing else).
#[test]
fn every_scene_runs_and_hashes_consistently() {
    let scenes = scenes();
    assert!(scenes.len() >= 20, "{} scenes", scenes.len());
    for scene in scenes {
        let s = scene.to_str().unwrap();
        let csv = tmp("out.csv");
        let out = run(&["run", s, "--out", csv.to_str().unwrap(), "--summary"]);
        assert!(
            out.status.success(),
            "{s}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(format!("{HEADER}{APPENDED}").as_str()));
        let rows: Vec<&str> = lines.collect();
        let scenario = wallwheel::scenario::Scenario::load(&scene).unwrap();
        assert_eq!(rows.len() as u64, scenario.steps(), "{s}");
        for r in &rows {
            let cells = numbers(r);
            assert_eq!(cells.len(), 52);
            assert!(cells.iter().all(|c| c.is_finite()), "{s}: {r}");
        }
        let last = numbers(rows.last().unwrap());
        // steps = round(duration / dt), so the last row is within half a step of the duration.
        assert!(
            (last[0] - scenario.duration).abs() <= 0.5 * scenario.dt + 1e-9,
            "{s}: last t {}",
            last[0]
        );
        let summary = String::from_utf8(out.stdout).unwrap();
        assert_eq!(summary.lines().count(), 1, "{s}: one line of JSON");
        let hash = run(&["hash", s]);
        assert!(hash.status.success());
        let h = String::from_utf8(hash.stdout).unwrap();
        assert_eq!(h.trim().len(), 16, "{h}");
        assert_eq!(h.lines().count(), 1);
        assert!(
            summary.contains(&format!("\"hash\":\"{}\"", h.trim())),
            "{s}: {summary} vs {h}"
        );
    }
}

/// The CSV's columns mean what the contract says: a car accelerating along +Z from rest has
/// growing z, speed = |v|, yaw 0, and four wheels on the ground carrying its weight.
#[test]
fn csv_columns_follow_the_contract() {
    let scene = tmp("accel.toml");
    std::fs::write(&scene, "dt = 0.01\nduration = 2.0\n[initial]\nheading_deg = 90.0\n[[controls]]\nt = 0.0\nthrottle = 1.0\n").unwrap();
    let csv = tmp("accel.csv");
    let out = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    let last = numbers(text.lines().last().unwrap());
    // Heading 90° faces +X.
    assert!(
        last[1] > 5.0 && last[3].abs() < 0.01,
        "x {} z {}",
        last[1],
        last[3]
    );
    assert!(
        (last[4] - std::f64::consts::FRAC_PI_2).abs() < 1e-3,
        "yaw {}",
        last[4]
    );
    let speed = (last[7] * last[7] + last[8] * last[8] + last[9] * last[9]).sqrt();
    assert!((last[10] - speed).abs() < 1e-9);
    let loads: f64 = [14, 17, 20, 23].iter().map(|&i| last[i]).sum();
    assert!(
        (loads / (1093.3 * 9.81) - 1.0).abs() < 0.05,
        "loads {loads}"
    );
    assert!([13, 16, 19, 22].iter().all(|&i| last[i] == 1.0));
}

/// Bad input of every kind: exit code 2, exactly one line on stderr naming the problem, no
/// panic, no backtrace, nothing on stdout.
#[test]
fn bad_input_exits_2_with_one_clear_line() {
    let write = |name: &str, bytes: &[u8]| {
        let p = tmp(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_str().unwrap().to_string()
    };
    let base = "dt = 0.01\nduration = 1.0\n";
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["run".into(), write("malformed.toml", b"dt = = 1\n")], "malformed.toml:1:"),
        (vec!["run".into(), write("unknown.toml", format!("{base}warp = 9\n").as_bytes())], "unknown field `warp`"),
        (vec!["run".into(), write("type.toml", b"dt = \"fast\"\nduration = 1\n")], "`dt`"),
        (vec!["run".into(), write("range.toml", format!("{base}[vehicle]\nmass = -5\n").as_bytes())], "`vehicle.mass`"),
        (vec!["run".into(), write("nan.toml", format!("{base}[initial]\nspeed = nan\n").as_bytes())], "`initial.speed`"),
        (vec!["run".into(), write("order.toml", format!("{base}[[controls]]\nt = 0\n[[controls]]\nt = 0.5\n[[controls]]\nt = 0.2\n").as_bytes())], "`controls[2].t`"),
        (vec!["run".into(), write("empty.toml", b"")], "missing field"),
        (vec!["run".into(), write("binary.toml", &[0xff, 0xfe, 0x00, 0x12, 0x80])], "not a text file"),
        (vec!["run".into(), "/nonexistent/scene.toml".into()], "cannot read"),
        (vec!["hash".into(), write("terrain.toml", format!("{base}[terrain]\nkind = \"moon\"\n").as_bytes())], "`terrain.kind`"),
        (vec!["hash".into(), write("noground.toml", format!("{base}[terrain]\nkind = \"slope\"\nsize = 10\n[initial]\nposition = [100.0, 0.0, 0.0]\n").as_bytes())], "no ground"),
        (vec!["fly".into()], "unknown command"),
        (vec!["run".into()], "needs a scenario"),
        (vec![], "no command"),
    ];
    for (args, expect) in cases {
        let out = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: one line, got {err}");
        assert!(
            err.contains(expect),
            "{args:?}: expected {expect:?} in {err}"
        );
        assert!(
            !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
            "{err}"
        );
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

/// An output that cannot be written is not bad input: exit code 1, one line.
#[test]
fn unwritable_output_exits_1() {
    let scene = root().join("scenes/straight.toml");
    let out = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        "/nonexistent/dir/out.csv",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
}

/// Determinism: a long scenario (bumps, drifting, 20 s) always gives the same trajectory hash.
/// If a change to the physics alters it on purpose, update GOLDEN to the new value printed by
/// `cargo run -p wallwheel-cli -- hash scenes/golden.toml` and say why in the commit message.
#[test]
fn golden_hash_of_a_long_scenario() {
    const GOLDEN: &str = "aac4443025b59d3f";
    let scene = root().join("scenes/golden.toml");
    let out = run(&["hash", scene.to_str().unwrap()]);
    assert!(out.status.success());
    let h = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        h.trim(),
        GOLDEN,
        "the trajectory hash of scenes/golden.toml changed. If the physics changed on purpose, set GOLDEN in {} to the new value and say why in the commit message",
        file!()
    );
}

/// Exit `code` with exactly one line on stderr containing `expect`, and no panic.
fn one_line_error(out: &Output, code: i32, expect: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains(expect), "expected {expect:?} in {err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// Files in `dir` whose name ends in `.tmp` (left-over temporary outputs).
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

/// A folder of its own for a test.
fn folder(name: &str) -> PathBuf {
    let d = tmp(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `--out` naming the scenario itself, by the same path, another spelling, a hard link or a
/// symbolic link, is refused before anything is written (it used to overwrite the scenario).
#[test]
fn out_never_aliases_the_input() {
    let d = folder("alias");
    let scene = d.join("in.toml");
    let text = std::fs::read(root().join("scenes/straight.toml")).unwrap();
    std::fs::write(&scene, &text).unwrap();
    let mut outs = vec![
        scene.clone(),
        d.join(".").join("in.toml"),
        d.join("..").join("alias").join("in.toml"),
    ];
    #[cfg(unix)]
    {
        std::fs::hard_link(&scene, d.join("hard.toml")).unwrap();
        std::os::unix::fs::symlink(&scene, d.join("soft.toml")).unwrap();
        outs.push(d.join("hard.toml"));
        outs.push(d.join("soft.toml"));
    }
    for out in outs {
        let o = run(&[
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        one_line_error(&o, 2, "is the scenario file itself");
        assert_eq!(std::fs::read(&scene).unwrap(), text, "{out:?}");
    }
    assert!(temporaries(&d).is_empty());
}

/// A run that fails (here: no ground under the start) leaves an existing output exactly as it
/// was (it used to truncate it), and no temporary file behind.
#[test]
fn an_error_never_truncates_an_existing_output() {
    let d = folder("keep");
    let scene = d.join("noground.toml");
    std::fs::write(&scene, "dt = 0.01\nduration = 1.0\n[terrain]\nkind = \"slope\"\nsize = 10\n[initial]\nposition = [100.0, 0.0, 0.0]\n").unwrap();
    let csv = d.join("out.csv");
    std::fs::write(&csv, "precious\n").unwrap();
    let o = run(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    one_line_error(&o, 2, "noground.toml: `initial.position`: no ground");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "precious\n");
    assert!(temporaries(&d).is_empty());
}

/// A write that fails (a 4 KiB file size limit) stops the run at once, exit 1, and the old
/// output is untouched: 360 000 steps would take minutes; the error comes at the first buffer.
#[cfg(unix)]
#[test]
fn a_write_error_stops_the_run_at_once() {
    let d = folder("full");
    let scene = d.join("long.toml");
    std::fs::write(&scene, "dt = 0.01\nduration = 3600.0\n").unwrap();
    let csv = d.join("out.csv");
    std::fs::write(&csv, "precious\n").unwrap();
    let o = Command::new("sh")
        .arg("-c")
        .arg("trap '' XFSZ; ulimit -f 8; exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_wallwheel"))
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    one_line_error(&o, 1, "cannot write (row ");
    let err = String::from_utf8_lossy(&o.stderr);
    let row: u64 = err
        .split("(row ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!(row < 100, "stopped at row {row} of 360001: {err}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "precious\n");
    assert!(temporaries(&d).is_empty());
}

/// Output estimated above the cap (1 GiB, or --max-output) is refused before running; the
/// option raises it.
#[test]
fn output_over_the_cap_is_refused_unless_raised() {
    let d = folder("cap");
    let long = d.join("long.toml");
    // 3.6 million rows: about 3.9 GB of CSV.
    std::fs::write(&long, "dt = 0.001\nduration = 3600.0\n").unwrap();
    let csv = d.join("out.csv");
    let l = long.to_str().unwrap();
    let c = csv.to_str().unwrap();
    one_line_error(&run(&["run", l, "--out", c]), 2, "--max-output 1073741824");
    assert!(!csv.exists());
    let straight = root().join("scenes/straight.toml");
    let s = straight.to_str().unwrap();
    one_line_error(
        &run(&["run", s, "--out", c, "--max-output", "100K"]),
        2,
        "1801 rows",
    );
    let o = run(&["run", s, "--out", c, "--max-output", "2M"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 1801);
    one_line_error(
        &run(&["run", s, "--out", c, "--max-output", "lots"]),
        2,
        "--max-output lots",
    );
}

/// `hash /dev/zero` used to read without bound; input is read up to 64 MiB and refused after.
#[cfg(unix)]
#[test]
fn input_is_read_with_a_size_cap() {
    one_line_error(&run(&["hash", "/dev/zero"]), 2, "larger than 64 MiB");
    let d = folder("big");
    let big = d.join("big.toml");
    let mut text = b"dt = 0.01\nduration = 0.01\n".to_vec();
    text.resize((64 << 20) + 1, b'#');
    std::fs::write(&big, text).unwrap();
    one_line_error(
        &run(&["hash", big.to_str().unwrap()]),
        2,
        "larger than 64 MiB",
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// Arguments are OS strings: a scenario and an output whose names are not UTF-8 work (they
/// used to panic), and the summary names the scenario in valid JSON.
#[cfg(unix)]
#[test]
fn non_utf8_file_names_work() {
    use std::ffi::OsString;
    use std::os::unix::ffi::OsStringExt;
    let d = folder("bytes");
    let scene = d.join(OsString::from_vec(b"sc\xffne.toml".to_vec()));
    std::fs::copy(root().join("scenes/straight.toml"), &scene).unwrap();
    let csv = d.join(OsString::from_vec(b"o\xfeut.csv".to_vec()));
    let o = bin()
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(&csv)
        .arg("--summary")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 1801);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["scenario"]
        .as_str()
        .unwrap()
        .ends_with("sc\u{fffd}ne.toml"));
    let o = bin()
        .arg(OsString::from_vec(b"h\xffsh".to_vec()))
        .output()
        .unwrap();
    one_line_error(&o, 2, "unknown command h\u{fffd}sh");
}

/// `--summary` is written by serde_json: a file name with quotes, backslashes, a newline and
/// an escape character is valid JSON (it used to be invalid for some names), in the documented
/// field order.
#[cfg(unix)]
#[test]
fn summary_is_valid_json_for_any_file_name() {
    let d = folder("json");
    let name = "a \"quoted\" \\ name\nwith\u{1b}[31m escapes\t.toml";
    let scene = d.join(name);
    std::fs::copy(root().join("scenes/straight.toml"), &scene).unwrap();
    let o = bin()
        .arg("run")
        .arg(&scene)
        .arg("--summary")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text.lines().count(), 1);
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(j["scenario"].as_str(), scene.to_str());
    assert_eq!(j["steps"].as_u64(), Some(1800));
    let keys = [
        "scenario",
        "model",
        "steps",
        "t",
        "position",
        "velocity",
        "yaw",
        "pitch",
        "roll",
        "speed",
        "yaw_rate",
        "distance",
        "max_lat_speed",
        "hash",
    ];
    let mut at = 0;
    for k in keys {
        let p = text[at..]
            .find(&format!("\"{k}\":"))
            .unwrap_or_else(|| panic!("{k} in order"));
        at += p;
    }
    // The error for the same name is one line, its control characters escaped.
    let bad = d.join("bad\nname\u{1b}.toml");
    std::fs::write(&bad, "dt = 5\n").unwrap();
    let o = bin().arg("hash").arg(&bad).output().unwrap();
    one_line_error(&o, 2, "bad\\nname\\u{1b}.toml:1:");
}

/// Messages are one line of bounded length: a megabyte-long value or argument is shown as its
/// first 100 characters (it used to be echoed whole, twice).
#[test]
fn messages_are_one_line_and_bounded() {
    let d = folder("long");
    let long = "k".repeat(1_000_000);
    let cases = [
        format!("dt = 0.01\nduration = 1\nmodel = \"{long}\"\n"),
        format!("dt = 0.01\nduration = 1\n{long} = 1\n"),
        format!("dt = 0.01\nduration = 1\n[vehicle]\nmass = \"{long}\"\n"),
    ];
    for (i, text) in cases.iter().enumerate() {
        let p = d.join(format!("{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let o = run(&["hash", p.to_str().unwrap()]);
        one_line_error(&o, 2, &format!("{i}.toml:"));
        assert!(o.stderr.len() < 700, "{} bytes", o.stderr.len());
    }
    // One argument may be at most 128 KiB on Linux.
    let o = run(&["run", "x.toml", &format!("--{}", &long[..100_000])]);
    one_line_error(&o, 2, "unknown option");
    assert!(o.stderr.len() < 400, "{} bytes", o.stderr.len());
}

/// `-h` / `--help` anywhere prints the usage and exits 0, as in the game.
#[test]
fn help_anywhere_prints_the_usage() {
    for args in [
        &["--help"][..],
        &["run", "--bogus", "--help"],
        &["hash", "-h"],
        &["help"],
    ] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(0), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stdout).starts_with("usage: wallwheel run"));
    }
}

/// Bad meshes for a `mesh` terrain: exit code 2 and one line naming the file and what is wrong
/// with it: missing, no triangles, NaN vertices, only degenerate triangles, a format the
/// loaders do not know, more than 5 M triangles (counted from the glTF's accessors before
/// anything is read: the file here is 600 bytes).
#[test]
fn bad_meshes_exit_2_with_named_errors() {
    let dir = tmp("meshes");
    std::fs::create_dir_all(&dir).unwrap();
    let files: [(&str, &str); 5] = [
        ("empty.obj", "# no faces\nv 0 0 0\nv 1 0 0\nl 1 2\n"),
        ("nan.obj", "v 0 0 0\nv NaN 0 0\nv 0 0 1\nf 1 2 3\n"),
        ("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n"),
        ("track.stl", "solid x\n"),
        (
            "huge.gltf",
            r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":15000003,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}],
"bufferViews":[{"buffer":0,"byteLength":36}],
"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAAAAAAIA/"}]}"#,
        ),
    ];
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    for (mesh, expect) in [
        ("missing.obj", "cannot read the file"),
        ("empty.obj", "the mesh has no triangles"),
        (
            "nan.obj",
            "vertex 1 is (NaN, 0, 0): every coordinate must be finite",
        ),
        ("flat.obj", "all 2 triangles are degenerate"),
        ("track.stl", "unsupported mesh format \".stl\""),
        ("huge.gltf", "5000001 triangles: at most 5000000"),
    ] {
        let scene = dir.join(format!("{mesh}.toml"));
        std::fs::write(
            &scene,
            format!("dt = 0.01\nduration = 0.1\n[terrain]\nkind = \"mesh\"\npath = \"{mesh}\"\n"),
        )
        .unwrap();
        let out = run(&["hash", scene.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{mesh}: {err}");
        assert_eq!(err.lines().count(), 1, "{mesh}: {err}");
        assert!(
            err.contains("`terrain.path`") && err.contains(mesh),
            "{err}"
        );
        assert!(err.contains(expect), "{mesh}: expected {expect:?} in {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

/// A mesh scene's start height picks the surface: the same (x, z) under the bridge of
/// scenes/meshes/overpass.glb with y = 0 is the road, with y = 5 the deck 5 m up.
#[test]
fn a_mesh_start_is_placed_on_the_surface_below_its_height() {
    let dir = tmp("placing");
    std::fs::create_dir_all(&dir).unwrap();
    let glb = root().join("scenes/meshes/overpass.glb");
    // y + 2 m: from 2 m and 4 m the deck (underside 4.5 m) is above; from 7 m it is below.
    for (y, lo, hi) in [(0.0, 0.3, 1.0), (2.0, 0.3, 1.0), (5.0, 5.3, 6.0)] {
        let scene = dir.join("start.toml");
        std::fs::write(
            &scene,
            format!(
                "dt = 0.01\nduration = 0.01\n[terrain]\nkind = \"mesh\"\npath = \"{}\"\n[initial]\nposition = [0.0, {y}, 0.0]\n",
                glb.display()
            ),
        )
        .unwrap();
        let csv = dir.join("start.csv");
        let out = run(&[
            "run",
            scene.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let y_car = numbers(text.lines().nth(1).unwrap())[2];
        assert!(y_car > lo && y_car < hi, "start y = {y}: car at {y_car}");
    }
}

/// docs/validation.md and its figures are what `wallwheel repro` writes today: the page, and
/// every figure's SVG, have the bytes committed under docs/, and every committed SVG of the
/// page's is written. A change that moves a reproduced number reruns `cargo run --release -p
/// wallwheel-cli -- repro --out docs` from the repository root and commits the result. The
/// figures' layout is measured with their font: the committed ones were drawn with Debian's DejaVu
/// Sans (`scripts/deps.sh` installs it), so the SVGs are compared where that font is there (and
/// used whatever `WALLWHEEL_FONT` says), the page always. A PNG's pixels follow the font's
/// rasterizer too, and are not compared.
#[test]
fn repro_writes_the_committed_docs() {
    let out = std::env::temp_dir().join(format!("wallwheel-cli-repro-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let dejavu = Path::new("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf");
    let mut repro = bin();
    if dejavu.exists() {
        repro.env("WALLWHEEL_FONT", dejavu);
    }
    let o = repro
        .args(["repro", "--out", out.to_str().unwrap(), "--scenes"])
        .arg(root().join("scenes"))
        .output()
        .unwrap();
    let compared = |p: &Path| match p.extension().and_then(|e| e.to_str()) {
        Some("md") => true,
        Some("svg") => dejavu.exists(),
        _ => false,
    };
    fn files(dir: &Path, rel: &Path, keep: &dyn Fn(&Path) -> bool, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).into_iter().flatten() {
            let p = e.unwrap().path();
            let r = rel.join(p.file_name().unwrap());
            if p.is_dir() {
                files(&p, &r, keep, out);
            } else if keep(&p) {
                out.push(r);
            }
        }
    }
    let mut written = Vec::new();
    files(&out, Path::new(""), &compared, &mut written);
    let docs = root().join("docs");
    let mut stale: Vec<String> = written
        .iter()
        .filter(|r| std::fs::read(out.join(r)).ok() != std::fs::read(docs.join(r)).ok())
        .map(|r| r.display().to_string())
        .collect();
    // Committed figures of the page's (docs/rapier.md's are `rapier-*`) that repro no longer
    // writes.
    let mut committed = Vec::new();
    let page_svg = |p: &Path| {
        compared(p)
            && p.extension().is_some_and(|e| e == "svg")
            && !p
                .file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("rapier-")
    };
    files(
        &docs.join("figures"),
        Path::new("figures"),
        &page_svg,
        &mut committed,
    );
    stale.extend(
        committed
            .iter()
            .filter(|r| !written.contains(r))
            .map(|r| format!("{} (not written)", r.display())),
    );
    let _ = std::fs::remove_dir_all(&out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        written.iter().any(|r| r == Path::new("validation.md")),
        "{written:?}"
    );
    assert!(
        stale.is_empty(),
        "docs/ differs from what `wallwheel repro` writes in {stale:?}: rerun `cargo run \
         --release -p wallwheel-cli -- repro --out docs` from the repository root"
    );
}
