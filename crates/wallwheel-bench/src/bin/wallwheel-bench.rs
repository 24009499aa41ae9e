//! Runs the scene of `wallwheel_bench` for each engine, model, ground, N and thread count, and
//! prints vehicle-steps per second, the ratios to the peers, and CSV rows.
//!
//! ```text
//! wallwheel-bench [--engines wallwheel,rapier,bullet] [--models default,paper,...]
//!                 [--scenes flat,heightfield,mesh,mesh-1m,heightfield-1m] [--n 1,16,256,4096,65536] [--threads 1,2]
//!                 [--budget VEHICLE_STEPS] [--bullet PATH] [--csv FILE]
//! ```
//! `--budget` caps N × measured steps for one run (the step count is cut, never below 20, and
//! recorded in the CSV); `--bullet` is the C++ harness that `benches/run.sh` builds.

use std::time::Instant;
use wallwheel::Model;
use wallwheel_bench::*;

#[derive(Clone, Debug)]
struct Row {
    engine: String,
    model: String,
    scene: &'static str,
    n: usize,
    threads: usize,
    steps: usize,
    seconds: f64,
    far: f64,
    ok: bool,
}

impl Row {
    fn rate(&self) -> f64 {
        (self.n * self.steps) as f64 / self.seconds
    }
}

fn list<T>(args: &[String], key: &str, default: &str, parse: impl Fn(&str) -> Option<T>) -> Vec<T> {
    let v = args
        .iter()
        .position(|a| a == key)
        .map(|i| args.get(i + 1).expect("value after option").as_str())
        .unwrap_or(default);
    v.split(',')
        .map(|s| parse(s).unwrap_or_else(|| panic!("{key}: cannot read `{s}`")))
        .collect()
}

fn steps_for(n: usize, budget: usize) -> usize {
    (budget / n).clamp(20, STEPS)
}

/// The fleet's serial step on this thread, no pool (the native twin of the wasm run); prints
/// the state hash so that the wasm run can be checked bit for bit.
fn run_serial(model: Model, scene: SceneKind, n: usize, steps: usize) -> Row {
    let ground = ground(scene, n);
    let mut fleet = fleet(model, &ground, n);
    warm_up_serial(&mut fleet, &ground);
    let t = Instant::now();
    measured_steps_serial(&mut fleet, &ground, WARMUP, steps);
    let seconds = t.elapsed().as_secs_f64();
    println!("state hash {:016x}", fleet.hash());
    let (ok, far) = sanity(&fleet, n);
    Row {
        engine: "wallwheel-serial".into(),
        model: model.name().into(),
        scene: scene.name(),
        n,
        threads: 1,
        steps,
        seconds,
        far,
        ok,
    }
}

fn run_wallwheel(model: Model, scene: SceneKind, n: usize, threads: usize, steps: usize) -> Row {
    let ground = ground(scene, n);
    let mut fleet = fleet(model, &ground, n);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool");
    let seconds = pool.install(|| {
        warm_up(&mut fleet, &ground);
        let t = Instant::now();
        measured_steps(&mut fleet, &ground, WARMUP, steps);
        t.elapsed().as_secs_f64()
    });
    let (ok, far) = sanity(&fleet, n);
    Row {
        engine: "wallwheel".into(),
        model: model.name().into(),
        scene: scene.name(),
        n,
        threads,
        steps,
        seconds,
        far,
        ok,
    }
}

/// Run the Bullet harness for one configuration; it prints `seconds far ok` on one line.
fn run_bullet(path: &str, scene: SceneKind, n: usize, steps: usize) -> Option<Row> {
    if !matches!(scene, SceneKind::Flat | SceneKind::Heightfield) {
        eprintln!(
            "bullet: skipped on {} (the harness has flat and heightfield)",
            scene.name()
        );
        return None;
    }
    let out = std::process::Command::new(path)
        .args([scene.name(), &n.to_string(), &steps.to_string()])
        .output()
        .ok()?;
    if !out.status.success() {
        eprintln!(
            "bullet harness failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let f: Vec<&str> = text.split_whitespace().collect();
    Some(Row {
        engine: "bullet".into(),
        model: "btRaycastVehicle".into(),
        scene: scene.name(),
        n,
        threads: 1,
        steps,
        seconds: f.first()?.parse().ok()?,
        far: f.get(1)?.parse().ok()?,
        ok: f.get(2)? == &"1",
    })
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let engines = list(&args, "--engines", "wallwheel", |s| Some(s.to_string()));
    let models = list(&args, "--models", "default", Model::from_name);
    let scenes = list(&args, "--scenes", "flat,heightfield", SceneKind::from_name);
    let ns = list(&args, "--n", "1,16,256", |s| s.parse().ok());
    let threads = list(&args, "--threads", "1", |s| s.parse().ok());
    let budget = list(&args, "--budget", "10000000", |s| s.parse().ok())[0];
    let bullet = args
        .iter()
        .position(|a| a == "--bullet")
        .map(|i| args[i + 1].clone());
    let csv = args
        .iter()
        .position(|a| a == "--csv")
        .map(|i| args[i + 1].clone());

    let mut rows = Vec::new();
    for &scene in &scenes {
        for &n in &ns {
            let steps = steps_for(n, budget);
            for e in &engines {
                let mut new = Vec::new();
                match e.as_str() {
                    "wallwheel" => {
                        for &m in &models {
                            for &t in &threads {
                                new.push(run_wallwheel(m, scene, n, t, steps));
                            }
                        }
                    }
                    "wallwheel-serial" => {
                        for &m in &models {
                            new.push(run_serial(m, scene, n, steps));
                        }
                    }
                    "rapier" => {
                        #[cfg(feature = "rapier")]
                        {
                            let (seconds, ok, far) =
                                wallwheel_bench::rapier_peer::run(scene, n, steps);
                            new.push(Row {
                                engine: "rapier".into(),
                                model: "DynamicRayCastVehicle".into(),
                                scene: scene.name(),
                                n,
                                threads: 1,
                                steps,
                                seconds,
                                far,
                                ok,
                            });
                        }
                        #[cfg(not(feature = "rapier"))]
                        eprintln!("rapier: skipped (build with --features rapier)");
                    }
                    "bullet" => match &bullet {
                        Some(p) => new.extend(run_bullet(p, scene, n, steps)),
                        None => eprintln!("bullet: skipped (no --bullet harness given)"),
                    },
                    other => panic!("unknown engine `{other}`"),
                }
                for r in new {
                    println!(
                        "{:9} {:16} {:11} N={:5} threads={} steps={:3}  {:>12.0} vehicle-steps/s  (farthest car {:.0} m{})",
                        r.engine,
                        r.model,
                        r.scene,
                        r.n,
                        r.threads,
                        r.steps,
                        r.rate(),
                        r.far,
                        if r.ok { "" } else { ", NOT all upright on the ground" }
                    );
                    rows.push(r);
                }
            }
        }
    }

    // Ratios: wallwheel's default model, one thread, against each peer on the same scene and N.
    let base = |s: &str, n: usize| {
        rows.iter()
            .find(|r| {
                r.engine == "wallwheel"
                    && r.model == "default"
                    && r.threads == 1
                    && r.scene == s
                    && r.n == n
            })
            .map(Row::rate)
    };
    let mut header = false;
    for r in rows.iter().filter(|r| !r.engine.starts_with("wallwheel")) {
        if let Some(b) = base(r.scene, r.n) {
            if !header {
                println!("\nratio: wallwheel default (1 thread) vehicle-steps/s over the peer's");
                header = true;
            }
            println!(
                "  {:9} {:11} N={:5}: {:.1}x",
                r.engine,
                r.scene,
                r.n,
                b / r.rate()
            );
        }
    }

    if let Some(path) = csv {
        let mut s = String::from(
            "engine,model,scene,n,threads,warmup,steps,seconds,vehicle_steps_per_s,farthest_m,ok\n",
        );
        for r in &rows {
            s += &format!(
                "{},{},{},{},{},{},{},{:.6},{:.0},{:.1},{}\n",
                r.engine,
                r.model,
                r.scene,
                r.n,
                r.threads,
                WARMUP,
                r.steps,
                r.seconds,
                r.rate(),
                r.far,
                r.ok
            );
        }
        std::fs::write(&path, s).expect("write CSV");
        eprintln!("wrote {path}");
    }
}
