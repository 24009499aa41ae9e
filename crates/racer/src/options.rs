//! Command-line options (natively) and URL parameters (in the browser), parsed without panics.

use wallwheel::Model;

/// How the game runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The computer drives the player's car (demo, end-to-end tests).
    pub autopilot: bool,
    /// Quit after this many frames (end-to-end tests); frames then advance the simulation by a
    /// fixed 1/60 s each, so that a run is reproducible however fast the machine draws.
    pub frames: Option<u64>,
    /// Save a PNG screenshot of the last frame here (native only).
    pub screenshot: Option<String>,
    /// Write a JSON report of the run here at exit (native only).
    pub report: Option<String>,
    /// Computer opponents, 0–5.
    pub opponents: usize,
    /// The player's wheel model.
    pub model: Model,
    /// Start camera: 0 chase, 1 hood, 2 TV, 3 top.
    pub camera: usize,
    /// Overlays open at the start: help, tuning, forces (F).
    pub help: bool,
    pub tuning: bool,
    pub forces: bool,
}

/// Camera names for `--camera`, in the order the C key cycles them.
pub const CAMERAS: [&str; 4] = ["chase", "hood", "tv", "top"];

impl Default for Options {
    fn default() -> Self {
        Options {
            autopilot: false,
            frames: None,
            screenshot: None,
            report: None,
            opponents: 3,
            model: Model::Default,
            camera: 0,
            help: false,
            tuning: false,
            forces: false,
        }
    }
}

pub const USAGE: &str = "usage: racer [--autopilot] [--frames N] [--screenshot FILE.png] \
[--report FILE.json] [--opponents 0-5] [--model default|paper|angular-velocity|front-wheel|pacejka] \
[--camera chase|hood|tv|top] [--overlay help|tuning|forces]...";

impl Options {
    /// Parse arguments (without the program name). Errors say what was wrong.
    pub fn parse<I: IntoIterator<Item = String>>(args: I) -> Result<Options, String> {
        let mut o = Options::default();
        let mut it = args.into_iter();
        while let Some(a) = it.next() {
            let mut value = |name: &str| it.next().ok_or_else(|| format!("`{name}` needs a value"));
            match a.as_str() {
                "--autopilot" => o.autopilot = true,
                "--frames" => {
                    let v = value("--frames")?;
                    o.frames =
                        Some(v.parse::<u64>().ok().filter(|n| *n > 0).ok_or_else(|| {
                            format!("`--frames {v}`: must be a whole number > 0")
                        })?);
                }
                "--screenshot" => {
                    let v = value("--screenshot")?;
                    if !v.to_ascii_lowercase().ends_with(".png") {
                        return Err(format!("`--screenshot {v}`: the file must end in .png"));
                    }
                    o.screenshot = Some(v);
                }
                "--report" => o.report = Some(value("--report")?),
                "--opponents" => {
                    let v = value("--opponents")?;
                    o.opponents = v
                        .parse::<usize>()
                        .ok()
                        .filter(|n| *n <= 5)
                        .ok_or_else(|| format!("`--opponents {v}`: must be 0 to 5"))?;
                }
                "--model" => {
                    let v = value("--model")?;
                    o.model = Model::from_name(&v)
                        .ok_or_else(|| format!("`--model {v}`: unknown wheel model"))?;
                }
                "--camera" => {
                    let v = value("--camera")?;
                    o.camera = CAMERAS
                        .iter()
                        .position(|c| *c == v)
                        .ok_or_else(|| format!("`--camera {v}`: one of {}", CAMERAS.join(", ")))?;
                }
                "--overlay" => match value("--overlay")?.as_str() {
                    "help" => o.help = true,
                    "tuning" => o.tuning = true,
                    "forces" => o.forces = true,
                    v => return Err(format!("`--overlay {v}`: one of help, tuning, forces")),
                },
                "-h" | "--help" => return Err(USAGE.to_string()),
                other => return Err(format!("unknown argument `{other}`")),
            }
        }
        Ok(o)
    }

    /// From browser URL parameters: `autopilot` (0/1), `frames` (0 = run forever) and
    /// `opponents`, each NaN when absent; out-of-range values fall back to the defaults.
    pub fn from_url(autopilot: f64, frames: f64, opponents: f64) -> Options {
        let mut o = Options {
            autopilot: autopilot >= 1.0,
            ..Options::default()
        };
        if (1.0..1e12).contains(&frames) {
            o.frames = Some(frames as u64);
        }
        if opponents.is_finite() && (0.0..=5.0).contains(&opponents) {
            o.opponents = opponents as usize;
        }
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<Options, String> {
        Options::parse(s.split_whitespace().map(String::from))
    }

    #[test]
    fn parses_the_test_flags() {
        let o = parse("--autopilot --frames 300 --screenshot a.png --report r.json --opponents 1 --model paper").unwrap();
        assert!(o.autopilot);
        assert_eq!(o.frames, Some(300));
        assert_eq!(o.screenshot.as_deref(), Some("a.png"));
        assert_eq!(o.report.as_deref(), Some("r.json"));
        assert_eq!(o.opponents, 1);
        assert_eq!(o.model, Model::Paper);
        let o = parse("--camera top --overlay tuning --overlay help").unwrap();
        assert!(o.camera == 3 && o.tuning && o.help && !o.forces);
        assert_eq!(parse("").unwrap(), Options::default());
    }

    #[test]
    fn bad_arguments_are_errors_not_panics() {
        for bad in [
            "--frames",
            "--frames -3",
            "--frames 0",
            "--frames x",
            "--opponents 9",
            "--model warp",
            "--camera sky",
            "--screenshot shot.jpg",
            "--overlay x",
            "--fly",
        ] {
            assert!(parse(bad).is_err(), "{bad}");
        }
        assert!(parse("--help").unwrap_err().starts_with("usage"));
    }

    #[test]
    fn url_parameters_fall_back_to_defaults() {
        let o = Options::from_url(f64::NAN, f64::NAN, f64::NAN);
        assert_eq!(o, Options::default());
        let o = Options::from_url(1.0, 240.0, 0.0);
        assert!(o.autopilot && o.frames == Some(240) && o.opponents == 0);
        let o = Options::from_url(0.0, -5.0, 99.0);
        assert_eq!(o, Options::default());
    }
}
