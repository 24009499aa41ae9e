//! The game as a whole: its screens (start menu, settings, controls, the race, the pause menu,
//! confirmations, results, replays), what each input does on each, and the frame: input →
//! simulation → drawing → sound.

use crate::camera::{Camera, Mode as Cam};
use crate::hud::{self, fmt_time};
use crate::platform::{self, Pads, NATIVE};
use crate::render::{self, Scenery};
use crate::session::{Mode as Play, Session};
use crate::sound::{self, Cue, Sound};
use crate::ui::{self, Pointer};
use macroquad::prelude::*;
use race::driver::Keys;
use race::DT;
use racer::input::{self, Button, Held};
use racer::layout::{Hud, MenuLayout, Rect, Shown, TouchButton};
use racer::menu::{self, Item, Menu, Nav, Outcome};
use racer::options::Options;
use racer::replay::{Event, Replay, Tune};
use racer::settings::{self, car_hint, Prefs, Setup};
use wallwheel::{Model, SurfaceKind};

/// Where a page goes back to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Back {
    Menu,
    Pause,
    Race,
}

/// What a confirmation is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ask {
    Restart,
    QuitToMenu,
    QuitGame,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Screen {
    Menu,
    Settings(Back),
    Controls(Back),
    Race,
    Pause,
    Confirm(Ask),
    Results,
    Replay,
    /// The replay's own pause menu.
    ReplayMenu,
    /// A bad URL parameter (browser).
    Error(String),
}

impl Screen {
    fn name(&self) -> &'static str {
        match self {
            Screen::Menu => "menu",
            Screen::Settings(_) => "settings",
            Screen::Controls(_) => "controls",
            Screen::Race => "race",
            Screen::Pause => "pause",
            Screen::Confirm(_) => "confirm",
            Screen::Results => "results",
            Screen::Replay => "replay",
            Screen::ReplayMenu => "replay-menu",
            Screen::Error(_) => "error",
        }
    }
}

/// Replay speeds offered by [ and ].
const SPEEDS: [f64; 6] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0];

pub struct App {
    pub opts: Options,
    pub setup: Setup,
    pub prefs: Prefs,
    pub screen: Screen,
    /// The menu on screen (when the screen has one).
    menu: Menu,
    pub session: Session,
    camera: Camera,
    scenery: Scenery,
    /// The track the scenery was built for.
    scenery_track: String,
    sound: Sound,
    pads: Pads,
    pointer: Pointer,
    /// The player's wheel model (kept across races).
    model: Model,
    pub telemetry: bool,
    forces: bool,
    help: bool,
    /// Touch buttons shown, and those held this frame.
    pub touch: bool,
    touch_held: Vec<TouchButton>,
    pub frames: u64,
    real_time: f64,
    message: Option<(String, f64)>,
    /// Frame-time meter: (sum of frame times, of physics times, frames) since the race began,
    /// and the smoothed frame time for the counter.
    pub meter: (f64, f64, u64),
    /// The longest physics time of a frame (s).
    physics_max: f64,
    fps_smooth: f64,
    /// The player finished at this real time (the results follow).
    finished_at: Option<f64>,
    /// Whether the settings may be read and written (not in scripted runs).
    persist: bool,
    /// Set when the game should end (native).
    pub quit: bool,
    /// A replay watched to its end matched its recorded end state.
    pub replay_match: Option<bool>,
    /// Menu rows last logged, so that the tests' log has each menu once.
    logged_menu: String,
    /// A finished `frames` run in the browser: the last frame stays on screen, still.
    frozen: bool,
    /// F12 was pressed: save this frame (native).
    shot_wanted: bool,
    keys: ui::KeyQueue,
    /// The touches of the last frame.
    touch_ids: Vec<u64>,
    /// This frame's key presses, in order.
    pressed: Vec<KeyCode>,
}

impl App {
    pub async fn new(opts: Result<Options, String>) -> App {
        let (opts, error) = match opts {
            Ok(o) => (o, None),
            Err(e) => (Options::default(), Some(e)),
        };
        let persist = opts.frames.is_none();
        let (mut setup, mut prefs) = (Setup::default(), Prefs::default());
        if persist {
            if let Some(text) = platform::load_settings() {
                let (s, p, problems) = settings::from_text(&text);
                for m in problems {
                    macroquad::logging::warn!("racer: settings: {}", m);
                }
                setup = s;
                prefs = p;
            }
        }
        let setup = setup.with_options(&opts);
        let model = opts.model;
        let session = Session::new(setup.clone(), model, false)
            .or_else(|_| Session::new(Setup::default(), model, false))
            .expect("the default race builds");
        let scenery = Scenery::build(&session.race.track);
        let camera = Camera::new(Cam::LIVE[setup.camera.min(3)], &session.race);
        // Loaded even when muted, so that the settings can turn it on.
        let sound = Sound::load(sound::available()).await;
        let mut app = App {
            menu: setup.menu(NATIVE),
            scenery_track: setup.track.clone(),
            telemetry: opts.tuning || opts.forces,
            forces: opts.forces,
            help: opts.help,
            opts,
            setup,
            prefs,
            screen: Screen::Menu,
            session,
            camera,
            scenery,
            sound,
            pads: Pads::new(),
            // Where the pointer rests at the start is no choice: only moving it hovers.
            pointer: {
                let (x, y) = mouse_position();
                Pointer {
                    x,
                    y,
                    ..Pointer::default()
                }
            },
            model,
            touch: platform::touch_capable(),
            touch_held: Vec::new(),
            frames: 0,
            real_time: 0.0,
            message: None,
            meter: (0.0, 0.0, 0),
            physics_max: 0.0,
            fps_smooth: 1.0 / 60.0,
            finished_at: None,
            persist,
            quit: false,
            replay_match: None,
            logged_menu: String::new(),
            frozen: false,
            shot_wanted: false,
            keys: ui::KeyQueue::new(),
            touch_ids: Vec::new(),
            pressed: Vec::new(),
        };
        if let Some(e) = error {
            macroquad::logging::error!("racer: {}", e);
            app.screen = Screen::Error(e);
        } else if let Some(path) = app.opts.replay.clone() {
            app.watch_file(&path);
        } else if app.opts.direct() {
            let autopilot = app.opts.autopilot;
            app.start_race(autopilot);
        }
        app
    }

    /// Stop the simulation and the sound; keep drawing the last state.
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    pub fn freeze(&mut self) {
        self.frozen = true;
        self.sound.hush();
    }

    fn say(&mut self, text: String) {
        self.message = Some((text, self.real_time + 2.5));
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn watch_file(&mut self, path: &std::path::Path) {
        match crate::native::read_replay(path) {
            Ok(r) => self.watch(r),
            Err(e) => {
                macroquad::logging::error!("racer: {}", e);
                self.screen = Screen::Error(e);
            }
        }
    }

    #[cfg(target_arch = "wasm32")]
    fn watch_file(&mut self, _path: &std::path::Path) {}

    /// Start a race with the current setup.
    fn start_race(&mut self, autopilot: bool) {
        match Session::new(self.setup.clone(), self.model, autopilot) {
            Ok(s) => {
                self.session = s;
                self.after_new_session();
                self.camera.mode = Cam::LIVE[self.setup.camera.min(3)];
                self.screen = Screen::Race;
                self.finished_at = None;
                if self.persist && !self.opts.direct() {
                    self.save_settings();
                }
            }
            Err(e) => self.say(format!("cannot start: {e}")),
        }
    }

    /// Watch `replay` from the start.
    fn watch(&mut self, replay: Replay) {
        match Session::playback(replay) {
            Ok(s) => {
                self.session = s;
                self.after_new_session();
                self.camera.mode = Cam::Tv;
                self.screen = Screen::Replay;
                self.replay_match = None;
            }
            Err(e) => self.say(format!("cannot play the replay: {e}")),
        }
    }

    fn after_new_session(&mut self) {
        if self.scenery_track != self.session.setup.track {
            self.scenery = Scenery::build(&self.session.race.track);
            self.scenery_track = self.session.setup.track.clone();
        }
        let mode = self.camera.mode;
        self.camera = Camera::new(mode, &self.session.race);
        self.meter = (0.0, 0.0, 0);
        self.physics_max = 0.0;
    }

    /// The start menu's showcase: the grid of the chosen race, not running.
    fn showcase(&mut self) {
        if let Ok(s) = Session::new(self.setup.clone(), self.model, false) {
            self.session = s;
            self.after_new_session();
        }
    }

    fn save_settings(&mut self) {
        if !self.persist {
            return;
        }
        if let Err(e) = platform::save_settings(&settings::to_text(&self.setup, &self.prefs)) {
            macroquad::logging::warn!("racer: settings not saved: {}", e);
            self.persist = false;
        }
    }

    fn open(&mut self, screen: Screen) {
        self.menu = match &screen {
            Screen::Menu => self.setup.menu(NATIVE),
            Screen::Settings(_) => self.prefs.menu(self.opts.mute),
            Screen::Pause => {
                let mut items = vec![
                    Item::action("resume", "Resume"),
                    Item::action("restart", "Restart race"),
                    Item::action("settings", "Settings"),
                    Item::action("controls", "Controls"),
                    Item::action("menu", "Quit to menu"),
                ];
                if NATIVE {
                    items.push(Item::action("quit", "Quit game"));
                }
                Menu::new("Paused", items)
            }
            Screen::Confirm(Ask::Restart) => {
                menu::confirm("Restart the race?", "Restart", "Keep racing")
            }
            Screen::Confirm(Ask::QuitToMenu) => {
                menu::confirm("Leave the race?", "Quit to menu", "Keep racing")
            }
            Screen::Confirm(Ask::QuitGame) => {
                menu::confirm("Quit the game?", "Quit", "Keep playing")
            }
            Screen::Results => Menu::new(
                "Results",
                vec![
                    Item::action("again", "Race again"),
                    Item::action("watch", "Watch replay"),
                    Item::action("save", "Save replay"),
                    Item::action("menu", "Main menu"),
                ],
            ),
            Screen::ReplayMenu => Menu::new(
                "Replay",
                vec![
                    Item::action("resume", "Resume"),
                    Item::action("restart", "Watch from the start"),
                    Item::action("save", "Save replay"),
                    Item::action("menu", "Main menu"),
                ],
            ),
            _ => Menu::new("", vec![]),
        };
        if screen == Screen::Menu {
            self.showcase();
        }
        self.screen = screen;
    }

    /// Menu inputs this frame from keys (in the order pressed), the pad and the pointer (laid
    /// out as `l`).
    fn navs(&mut self, l: &MenuLayout) -> Vec<Nav> {
        let mut v: Vec<Nav> = self
            .pressed
            .iter()
            .filter_map(|k| match k {
                KeyCode::Up | KeyCode::W => Some(Nav::Up),
                KeyCode::Down | KeyCode::S => Some(Nav::Down),
                KeyCode::Left | KeyCode::A => Some(Nav::Left),
                KeyCode::Right | KeyCode::D => Some(Nav::Right),
                KeyCode::Enter | KeyCode::KpEnter | KeyCode::Space => Some(Nav::Select),
                KeyCode::Escape | KeyCode::Backspace => Some(Nav::Back),
                _ => None,
            })
            .collect();
        let pad = self.pads.pad;
        for (b, nav) in [
            (Button::Up, Nav::Up),
            (Button::Down, Nav::Down),
            (Button::Left, Nav::Left),
            (Button::Right, Nav::Right),
            (Button::South, Nav::Select),
            (Button::East, Nav::Back),
        ] {
            if pad.just_pressed(b) {
                v.push(nav);
            }
        }
        if let Some(n) = ui::pointer_nav(l, &self.pointer) {
            v.push(n);
        }
        v
    }

    fn menu_layout(&self) -> MenuLayout {
        let (w, h) = (screen_width(), screen_height());
        if self.screen == Screen::Results {
            // The standings take the top; the menu the bottom third.
            let k = (w / 1280.0).min(h / 720.0);
            return MenuLayout::in_area(
                Rect::new(0.0, 0.64 * h, w, 0.36 * h),
                self.menu.items.len(),
                ui::advance(),
                k,
            );
        }
        MenuLayout::new(w, h, self.menu.items.len(), ui::advance())
    }

    /// One frame of `dt` s (fixed 1/60 in a `--frames` run).
    pub fn frame(&mut self, dt: f64) {
        if self.frozen {
            let hud = self.hud_layout();
            let menu_l = self.menu_layout();
            self.draw(&hud, &menu_l);
            return;
        }
        self.real_time += dt;
        self.pressed = self.keys.take();
        self.pads.update();
        self.pointer = Pointer::read(&self.pointer);
        let touches = touches();
        if !touches.is_empty() {
            self.touch = true;
        }
        let real_dt = f64::from(get_frame_time());
        self.fps_smooth += (real_dt - self.fps_smooth) * 0.05;
        if is_key_pressed(KeyCode::F2) {
            self.prefs.fps = !self.prefs.fps;
        }
        if is_key_pressed(KeyCode::F12) {
            self.shot_wanted = true;
        }
        let hud = self.hud_layout();
        let menu_l = self.menu_layout();
        match self.screen.clone() {
            Screen::Error(_) => {}
            Screen::Race => self.race_input(&hud, dt),
            Screen::Replay => self.replay_input(dt),
            Screen::Controls(back) => {
                let go = [
                    KeyCode::Escape,
                    KeyCode::Enter,
                    KeyCode::Space,
                    KeyCode::H,
                    KeyCode::F1,
                ]
                .iter()
                .any(|k| is_key_pressed(*k))
                    || self.pointer.clicked
                    || self.pads.pad.just_pressed(Button::East)
                    || self.pads.pad.just_pressed(Button::South);
                if go {
                    self.help = false;
                    match back {
                        Back::Race => self.screen = Screen::Race,
                        Back::Menu => self.open(Screen::Menu),
                        Back::Pause => self.open(Screen::Pause),
                    }
                }
            }
            _ => {
                // In order; a key that leads to another menu acts on it with the keys after it.
                for nav in self.navs(&menu_l) {
                    let out = self.menu.input(nav);
                    self.menu_outcome(out);
                    if self.quit {
                        return;
                    }
                    if matches!(
                        self.screen,
                        Screen::Race | Screen::Replay | Screen::Controls(_) | Screen::Error(_)
                    ) {
                        break;
                    }
                }
            }
        }
        // The race runs under the results (cars finish their laps) but not under menus.
        let controls = match self.screen {
            Screen::Race => {
                let held = self.held(&hud);
                let car = &self.session.race.cars[0].vehicle;
                input::controls(
                    &held,
                    &mut self.session.steering,
                    car,
                    &self.session.setup.assists,
                    dt,
                )
            }
            _ => wallwheel::Controls::default(),
        };
        let running =
            matches!(self.screen, Screen::Race | Screen::Results | Screen::Replay) && !self.help;
        if running {
            self.session.update(dt, controls);
            // The meter counts racing frames only (not the grid's).
            if self.session.race.countdown().is_none() {
                self.meter.0 += real_dt;
                self.meter.1 += self.session.physics_time;
                self.meter.2 += 1;
                self.physics_max = self.physics_max.max(self.session.physics_time);
            }
        } else {
            self.session.impact = 0.0;
        }
        if self.screen == Screen::Race && self.session.race.player_finished() {
            let at = *self.finished_at.get_or_insert(self.real_time);
            if self.real_time - at > 2.5 {
                self.open(Screen::Results);
            }
        }
        if self.screen == Screen::Replay {
            let (k, n) = self.session.progress();
            if k == n && self.replay_match.is_none() {
                let want = self.session.replay().end_hash;
                self.replay_match = Some(want.is_none_or(|h| h == self.session.race.hash()));
                let msg = if self.replay_match == Some(true) {
                    "replay over: the same race, to the bit"
                } else {
                    "replay over: it did not rebuild the same race (made by another version?)"
                };
                self.say(msg.into());
            }
        }
        self.draw(&hud, &menu_l);
        if std::mem::take(&mut self.shot_wanted) {
            self.snapshot();
        }
        self.update_sound(dt);
        self.log_menu(&menu_l);
    }

    /// Keys, pad and touch held this frame.
    fn held(&mut self, hud: &Hud) -> Held {
        let down = |keys: &[KeyCode]| keys.iter().any(|k| is_key_down(*k));
        let mut keys = Keys {
            accelerate: down(&[KeyCode::Up, KeyCode::W]),
            brake: down(&[KeyCode::Down, KeyCode::S]),
            left: down(&[KeyCode::Left, KeyCode::A]),
            right: down(&[KeyCode::Right, KeyCode::D]),
            handbrake: down(&[KeyCode::Space]),
        };
        for b in &self.touch_held {
            match b {
                TouchButton::Left => keys.left = true,
                TouchButton::Right => keys.right = true,
                TouchButton::Throttle => keys.accelerate = true,
                TouchButton::Brake => keys.brake = true,
                TouchButton::Handbrake => keys.handbrake = true,
                _ => {}
            }
        }
        let _ = hud;
        Held {
            keys,
            pad: self.pads.pad,
        }
    }

    fn race_input(&mut self, hud: &Hud, _dt: f64) {
        // Touch buttons under the fingers (the pause and camera ones act on a new touch).
        let mut held = Vec::new();
        let now = touches();
        let before = std::mem::replace(&mut self.touch_ids, now.iter().map(|t| t.id).collect());
        for t in now {
            if let Some(b) = hud.touch_at(t.position.x, t.position.y) {
                // New this frame (a quick tap may start and end within one frame).
                let new = t.phase == TouchPhase::Started || !before.contains(&t.id);
                match b {
                    TouchButton::Pause if new => {
                        self.open(Screen::Pause);
                        return;
                    }
                    TouchButton::Camera if new => self.next_camera(false),
                    TouchButton::Reset if new => {
                        self.event(Event::Reset);
                        self.say("back on the track".into());
                    }
                    _ => {}
                }
                if !matches!(t.phase, TouchPhase::Ended | TouchPhase::Cancelled) {
                    held.push(b);
                }
            }
        }
        self.touch_held = held;
        let pad = self.pads.pad;
        let pressed = |k: KeyCode| is_key_pressed(k);
        if pressed(KeyCode::Escape) || pressed(KeyCode::P) || pad.just_pressed(Button::Start) {
            self.open(Screen::Pause);
            return;
        }
        if pressed(KeyCode::H) || pressed(KeyCode::F1) {
            self.help = true;
            self.screen = Screen::Controls(Back::Race);
            return;
        }
        if pressed(KeyCode::C) || pad.just_pressed(Button::North) {
            self.next_camera(false);
        }
        if pressed(KeyCode::T) || pressed(KeyCode::F3) {
            self.telemetry = !self.telemetry;
        }
        if pressed(KeyCode::R) || pad.just_pressed(Button::Select) {
            self.event(Event::Reset);
            self.say("back on the track".into());
        }
        if pressed(KeyCode::O) {
            let on = !self.session.race.autopilot;
            self.event(Event::Autopilot(on));
            self.say(format!("autopilot {}", if on { "on" } else { "off" }));
        }
        if self.telemetry {
            self.telemetry_keys();
        }
    }

    fn event(&mut self, e: Event) {
        if let Err(msg) = self.session.event(e) {
            self.say(format!("refused: {msg}"));
        }
    }

    /// The telemetry overlay's keys: the wheel model, the tuning, the force lines.
    fn telemetry_keys(&mut self) {
        if is_key_pressed(KeyCode::F) {
            self.forces = !self.forces;
        }
        if is_key_pressed(KeyCode::M) {
            let now = self.session.race.cars[0].vehicle.model();
            let k = Model::ALL.iter().position(|m| *m == now).unwrap_or(0);
            let next = Model::ALL[(k + 1) % Model::ALL.len()];
            self.event(Event::Model(next));
            self.model = next;
            self.say(format!("wheel model: {}", next.name()));
        }
        let s = self.session.race.cars[0].vehicle.settings().clone();
        let tunes = [
            (KeyCode::Minus, Tune::MuMax, (s.wall.mu_max - 0.05).max(0.0)),
            (KeyCode::Equal, Tune::MuMax, (s.wall.mu_max + 0.05).min(1.0)),
            (
                KeyCode::LeftBracket,
                Tune::VTheta,
                (s.wall.v_theta - 5.0).max(5.0),
            ),
            (
                KeyCode::RightBracket,
                Tune::VTheta,
                (s.wall.v_theta + 5.0).min(200.0),
            ),
            (KeyCode::Key9, Tune::Grip, (s.tyre.tyre_grip - 0.1).max(0.1)),
            (KeyCode::Key0, Tune::Grip, (s.tyre.tyre_grip + 0.1).min(3.0)),
        ];
        for (key, t, v) in tunes {
            if is_key_pressed(key) {
                // Rounded, so that repeated steps land on round numbers.
                self.event(Event::Tune(t, (v * 100.0).round() / 100.0));
            }
        }
        for (down, up, kind) in [
            (KeyCode::Key5, KeyCode::Key6, SurfaceKind::Asphalt),
            (KeyCode::Key7, KeyCode::Key8, SurfaceKind::Grass),
        ] {
            let step = if is_key_pressed(down) {
                -0.05
            } else if is_key_pressed(up) {
                0.05
            } else {
                continue;
            };
            if let Some(f) = self.session.race.surface_friction(kind) {
                self.event(Event::Friction(kind, ((f + step) * 100.0).round() / 100.0));
            }
        }
    }

    fn next_camera(&mut self, replay: bool) {
        self.camera.mode = self.camera.mode.next(replay);
        self.say(format!("camera: {}", self.camera.mode.name()));
    }

    fn replay_input(&mut self, _dt: f64) {
        let pad = self.pads.pad;
        let pressed = |k: KeyCode| is_key_pressed(k);
        if pressed(KeyCode::Escape) || pad.just_pressed(Button::Start) {
            self.open(Screen::ReplayMenu);
            return;
        }
        if pressed(KeyCode::C) || pad.just_pressed(Button::North) {
            self.next_camera(true);
        }
        if pressed(KeyCode::Tab) || pad.just_pressed(Button::RightShoulder) {
            self.camera.car = (self.camera.car + 1) % self.session.race.cars.len();
            let name = self.session.race.cars[self.camera.car].name;
            self.say(format!("watching {name}"));
        }
        if pressed(KeyCode::T) || pressed(KeyCode::F3) {
            self.telemetry = !self.telemetry;
        }
        if pressed(KeyCode::R) {
            let r = self.session.replay();
            self.watch(r);
            return;
        }
        if let Play::Playback { speed, paused, .. } = &mut self.session.mode {
            if pressed(KeyCode::Space) || pressed(KeyCode::P) || pad.just_pressed(Button::South) {
                *paused = !*paused;
            }
            let k = SPEEDS.iter().position(|s| s >= speed).unwrap_or(2);
            if pressed(KeyCode::RightBracket) || pad.just_pressed(Button::Right) {
                *speed = SPEEDS[(k + 1).min(SPEEDS.len() - 1)];
            }
            if pressed(KeyCode::LeftBracket) || pad.just_pressed(Button::Left) {
                *speed = SPEEDS[k.saturating_sub(1)];
            }
        }
        // The free camera: arrows or a drag turn it, the wheel or +/− zoom.
        if self.camera.mode == Cam::Free {
            let (yaw, pitch, dist) = &mut self.camera.orbit;
            let rate = 1.8 * get_frame_time();
            if is_key_down(KeyCode::Left) {
                *yaw -= rate;
            }
            if is_key_down(KeyCode::Right) {
                *yaw += rate;
            }
            if is_key_down(KeyCode::Up) {
                *pitch = (*pitch + rate).min(1.4);
            }
            if is_key_down(KeyCode::Down) {
                *pitch = (*pitch - rate).max(0.05);
            }
            if is_mouse_button_down(MouseButton::Left) {
                let d = mouse_delta_position();
                *yaw += 3.0 * d.x;
                *pitch = (*pitch - 3.0 * d.y).clamp(0.05, 1.4);
            }
            let (_, wheel) = mouse_wheel();
            if wheel != 0.0 {
                *dist = (*dist * if wheel > 0.0 { 0.9 } else { 1.1 }).clamp(3.0, 80.0);
            }
            if is_key_down(KeyCode::Equal) {
                *dist = (*dist * 0.98).max(3.0);
            }
            if is_key_down(KeyCode::Minus) {
                *dist = (*dist * 1.02).min(80.0);
            }
        }
    }

    fn menu_outcome(&mut self, out: Outcome) {
        let screen = self.screen.clone();
        match (screen, out) {
            (_, Outcome::Nothing | Outcome::Moved) => {}
            (Screen::Menu, Outcome::Changed(id)) => {
                self.setup.read_menu(&self.menu);
                let hint = match id {
                    "car" => Some(car_hint(&self.setup.car)),
                    "track" => Some(racer::catalogue::track_summary(&self.setup.track)),
                    _ => None,
                };
                if let Some(hint) = hint {
                    if let Some(it) = self.menu.items.iter_mut().find(|i| i.id == id) {
                        it.hint = hint;
                    }
                }
                if matches!(id, "car" | "track" | "opponents") {
                    self.showcase();
                }
            }
            (Screen::Menu, Outcome::Activated("start")) => self.start_race(false),
            (Screen::Menu, Outcome::Activated("settings")) => {
                self.open(Screen::Settings(Back::Menu))
            }
            (Screen::Menu, Outcome::Activated("controls")) => {
                self.screen = Screen::Controls(Back::Menu)
            }
            (Screen::Menu, Outcome::Activated("quit")) => self.open(Screen::Confirm(Ask::QuitGame)),
            (Screen::Menu, Outcome::Back) => {}
            (Screen::Settings(back), Outcome::Changed(_)) => {
                let msaa = self.prefs.msaa;
                self.prefs.read_menu(&self.menu, &mut self.opts.mute);
                if self.prefs.msaa != msaa {
                    self.say("antialiasing changes the next time the game starts".into());
                }
                let _ = back;
            }
            (Screen::Settings(back), Outcome::Activated("back") | Outcome::Back) => {
                self.save_settings();
                match back {
                    Back::Menu => self.open(Screen::Menu),
                    _ => self.open(Screen::Pause),
                }
            }
            (Screen::Pause, Outcome::Activated("resume") | Outcome::Back) => {
                self.screen = Screen::Race
            }
            (Screen::Pause, Outcome::Activated("restart")) => {
                self.open(Screen::Confirm(Ask::Restart))
            }
            (Screen::Pause, Outcome::Activated("settings")) => {
                self.open(Screen::Settings(Back::Pause))
            }
            (Screen::Pause, Outcome::Activated("controls")) => {
                self.screen = Screen::Controls(Back::Pause)
            }
            (Screen::Pause, Outcome::Activated("menu")) => {
                self.open(Screen::Confirm(Ask::QuitToMenu))
            }
            (Screen::Pause, Outcome::Activated("quit")) => {
                self.open(Screen::Confirm(Ask::QuitGame))
            }
            (Screen::Confirm(ask), Outcome::Activated("yes")) => match ask {
                Ask::Restart => {
                    let autopilot = self.session.race.autopilot;
                    self.start_race(autopilot)
                }
                Ask::QuitToMenu => self.open(Screen::Menu),
                Ask::QuitGame => self.quit = true,
            },
            (Screen::Confirm(ask), Outcome::Activated(_) | Outcome::Back) => match ask {
                Ask::QuitGame if !self.session.race.cars.is_empty() && self.was_menu() => {
                    self.open(Screen::Menu)
                }
                _ => self.open(Screen::Pause),
            },
            (Screen::Results, Outcome::Activated("again")) => self.start_race(false),
            (Screen::Results, Outcome::Activated("watch")) => {
                let r = self.session.replay();
                self.watch(r);
            }
            (Screen::Results | Screen::ReplayMenu, Outcome::Activated("save")) => {
                self.save_replay()
            }
            (Screen::Results | Screen::ReplayMenu, Outcome::Activated("menu")) => {
                self.open(Screen::Menu)
            }
            (Screen::ReplayMenu, Outcome::Activated("resume") | Outcome::Back) => {
                self.screen = Screen::Replay
            }
            (Screen::ReplayMenu, Outcome::Activated("restart")) => {
                let r = self.session.replay();
                self.watch(r);
            }
            _ => {}
        }
    }

    /// Whether the race on screen is only the start menu's showcase (no step taken).
    fn was_menu(&self) -> bool {
        self.session.race.ticks == 0
    }

    /// Save the frame on screen as `racer-FRAME.png` in the current folder (F12, native).
    fn snapshot(&mut self) {
        #[cfg(not(target_arch = "wasm32"))]
        {
            let img = get_screen_data();
            let path = std::path::PathBuf::from(format!("racer-{}.png", self.frames));
            let r = crate::native::png(&img)
                .and_then(|b| wallwheel::files::write_whole(&path, &b).map_err(|e| e.to_string()));
            match r {
                Ok(()) => self.say(format!("screenshot: {}", path.display())),
                Err(e) => self.say(format!("screenshot not saved: {e}")),
            }
        }
    }

    fn save_replay(&mut self) {
        let text = self.session.replay().to_text();
        match platform::save_replay(&text, self.opts.save_replay.as_deref()) {
            Ok(at) => self.say(format!("replay saved: {at}")),
            Err(e) => self.say(format!("replay not saved: {e}")),
        }
    }

    fn hud_layout(&self) -> Hud {
        let shown = Shown {
            telemetry: self.telemetry,
            touch: self.touch && self.screen == Screen::Race,
            fps: self.prefs.fps,
        };
        Hud::new(screen_width(), screen_height(), shown, ui::advance())
    }

    fn draw(&mut self, hud: &Hud, menu_l: &MenuLayout) {
        if let Screen::Error(e) = &self.screen {
            ui::error_page(e);
            return;
        }
        ui::prepare_fonts(&[
            hud.font,
            0.9 * hud.font,
            0.8 * hud.font,
            0.7 * hud.font,
            0.72 * hud.font,
            1.3 * hud.font,
            2.2 * hud.font,
            racer::layout::content::BANNER_SCALE * hud.font,
            menu_l.font,
            0.8 * menu_l.font,
            1.35 * menu_l.font,
        ]);
        clear_background(Color::from_rgba(SKY[0], SKY[1], SKY[2], 255));
        let poses = self.session.poses();
        if self.screen == Screen::Menu
            || matches!(self.screen, Screen::Settings(Back::Menu))
            || matches!(self.screen, Screen::Controls(Back::Menu))
        {
            // The start menu turns slowly around the grid, from above the cars.
            let n = poses.len() as f32;
            let p = poses
                .iter()
                .fold(Vec3::ZERO, |a, q| a + crate::render::v3(q.position_ws))
                / n;
            let a = 0.1 * self.real_time as f32 + 0.8;
            self.camera.pos = p + vec3(20.0 * a.sin(), 7.0, 20.0 * a.cos());
            self.camera.target = p;
            self.camera.fovy = 55f32.to_radians();
        } else {
            self.camera
                .update(&self.session.race, &poses, f64::from(get_frame_time()));
        }
        set_camera(&self.camera.camera3d());
        self.scenery.draw();
        let race = &self.session.race;
        render::skids(&self.session.skids, race.time);
        render::props(race);
        let alpha = (self.session.accumulator / DT).clamp(0.0, 1.0);
        let ghost = race.ghost.as_ref().filter(|g| g.running()).map(|g| {
            (
                &g.vehicle,
                g.prev_pose.lerp(&race::Pose::of(&g.vehicle), alpha),
            )
        });
        render::cars(&race.cars, &poses, ghost, &race.track.ground);
        self.session.smoke.draw(self.camera.pos);
        if self.telemetry && self.forces {
            for w in race.cars[0]
                .vehicle
                .telemetry()
                .iter()
                .filter(|w| w.in_contact)
            {
                let a = render::v3(w.contact_point_ws);
                let top = a + render::v3(w.normal_ws) * (w.load / 3000.0) as f32;
                draw_line_3d(a, top, if w.sliding { RED } else { GREEN });
            }
        }
        set_default_camera();
        let message = self
            .message
            .as_ref()
            .filter(|(_, until)| self.real_time < *until)
            .map(|(m, _)| m.as_str());
        let fps = self.prefs.fps.then(|| {
            format!(
                "{:>3.0} fps {:>5.1} ms",
                1.0 / self.fps_smooth.max(1e-4),
                1000.0 * self.fps_smooth
            )
        });
        match &self.screen {
            Screen::Race | Screen::Results | Screen::Replay => {
                let extras = hud::Extras {
                    fps,
                    message: if self.screen == Screen::Replay {
                        None
                    } else {
                        message
                    },
                    touch_held: &self.touch_held,
                    banner: self.screen != Screen::Results,
                };
                hud::draw(&self.session, hud, &extras);
                if self.screen == Screen::Results {
                    draw_rectangle(0.0, 0.0, screen_width(), screen_height(), ui::DIM);
                    self.results(menu_l);
                    ui::menu(&self.menu, menu_l, false);
                }
                if self.screen == Screen::Replay {
                    self.replay_bar(hud, message);
                }
            }
            Screen::Controls(_) => ui::controls_page(NATIVE),
            Screen::Menu
            | Screen::Settings(_)
            | Screen::Pause
            | Screen::Confirm(_)
            | Screen::ReplayMenu => {
                ui::menu(&self.menu, menu_l, true);
                if let Some(m) = message {
                    let f = menu_l.font * 0.8;
                    ui::text_centred(
                        m,
                        0.5 * screen_width(),
                        menu_l.panel.bottom() + f,
                        f,
                        ui::ACCENT,
                    );
                }
            }
            Screen::Error(_) => {}
        }
    }

    /// The standings over the top of the screen, with the player's lap and sector times.
    fn results(&self, menu_l: &MenuLayout) {
        let (w, h) = (screen_width(), screen_height());
        let race = &self.session.race;
        let laps = self
            .session
            .timing
            .cars
            .first()
            .map_or(0, |t| t.laps.len().min(5));
        let rows = race.cars.len() + laps + 2;
        let adv = ui::advance();
        let line = 1.3;
        let f = (0.58 * h / (rows as f32 * line + 1.5))
            .min(w / (46.0 * adv))
            .min(menu_l.font * 1.1);
        let tw = 42.0 * adv * f;
        let r = Rect::new(
            0.5 * (w - tw) - f,
            0.03 * h,
            tw + 2.0 * f,
            (rows as f32 * line + 1.2) * f + 0.4 * f,
        );
        ui::panel(&r, Color::new(0.05, 0.06, 0.09, 0.94));
        let (x, mut y) = (r.x + f, r.y + 0.6 * f);
        let leader = race
            .standings()
            .first()
            .and_then(|&i| race.cars[i].finished);
        let total = f64::from(race.laps) * race.track.length;
        ui::text("POS  DRIVER          TIME  BEST LAP", x, y, f, ui::ACCENT);
        y += line * f;
        for (k, &i) in race.standings().iter().enumerate() {
            let c = &race.cars[i];
            let time = match (c.finished, leader) {
                (Some(t), Some(l)) if k > 0 => format!("+{:.1}", t - l),
                (Some(t), _) => fmt_time(t),
                // Still driving: how far from the line.
                _ => format!("{:.0} m to go", (total - c.progress).max(0.0)),
            };
            let best = c.best_lap.map_or("-".to_string(), fmt_time);
            let col = if i == 0 { WHITE } else { ui::SOFT };
            ui::text(
                &format!("{:>2}.  {:<10}  {:>10}  {:>8}", k + 1, c.name, time, best),
                x,
                y,
                f,
                col,
            );
            y += line * f;
        }
        ui::text(
            "YOUR LAPS     S1     S2     S3     LAP",
            x,
            y,
            f,
            ui::ACCENT,
        );
        y += line * f;
        if let Some(t) = self.session.timing.cars.first() {
            let best = t.best().map(|b| b.time());
            for (n, lap) in t.laps.iter().enumerate().take(5) {
                let s: Vec<String> = (0..3).map(|k| format!("{:>6.2}", lap.sector(k))).collect();
                let col = if Some(lap.time()) == best {
                    ui::GOOD
                } else {
                    WHITE
                };
                ui::text(
                    &format!(
                        "lap {:<4} {} {} {} {:>7}",
                        n + 1,
                        s[0],
                        s[1],
                        s[2],
                        fmt_time(lap.time())
                    ),
                    x,
                    y,
                    f,
                    col,
                );
                y += line * f;
            }
        }
    }

    /// The replay's controls and progress, at the bottom.
    fn replay_bar(&self, hud: &Hud, message: Option<&str>) {
        let (w, _) = (screen_width(), screen_height());
        let r = hud.message;
        let (k, n) = self.session.progress();
        let (speed, paused) = match &self.session.mode {
            Play::Playback { speed, paused, .. } => (*speed, *paused),
            _ => (1.0, false),
        };
        let f = hud.font * 0.8;
        let bar = Rect::new(0.2 * w, r.y - 0.2 * f, 0.6 * w, r.h + 1.6 * f);
        ui::panel(&bar, ui::PANEL);
        let t = |steps: usize| fmt_time(steps as f64 * DT);
        let state = if paused {
            "paused".to_string()
        } else {
            format!("x{speed}")
        };
        let line = format!(
            "REPLAY {state}  {} / {}  {} cam, {}",
            t(k),
            t(n),
            self.camera.mode.name(),
            self.session.race.cars[self.camera.car].name
        );
        ui::text(&line, bar.x + 0.5 * f, bar.y + 0.3 * f, f, WHITE);
        let frac = if n > 0 { k as f32 / n as f32 } else { 0.0 };
        let pb = Rect::new(bar.x + 0.5 * f, bar.y + 1.5 * f, bar.w - f, 0.3 * f);
        draw_rectangle(pb.x, pb.y, pb.w, pb.h, Color::new(1.0, 1.0, 1.0, 0.2));
        draw_rectangle(pb.x, pb.y, pb.w * frac, pb.h, ui::ACCENT);
        let help =
            message.unwrap_or("Space pause  [ ] speed  C camera  Tab car  R restart  Esc menu");
        ui::text(help, bar.x + 0.5 * f, bar.y + 2.0 * f, 0.8 * f, ui::SOFT);
    }

    fn update_sound(&mut self, dt: f64) {
        let race = &self.session.race;
        let me = &race.cars[0];
        let on_track =
            matches!(self.screen, Screen::Race | Screen::Results | Screen::Replay) && !self.help;
        // What the engine got after the assists, not the pedal.
        let throttle = me.vehicle.vehicle_telemetry().throttle;
        let squeal: f32 = me
            .vehicle
            .telemetry()
            .iter()
            .filter(|w| w.in_contact && w.sliding)
            .map(|w| {
                let slip =
                    me.vehicle.body().velocity_ws.length() * libm::fabs(libm::sin(w.slip_angle));
                (slip / 6.0).min(1.0) as f32
            })
            .sum::<f32>()
            / 2.5;
        let cue = if on_track {
            let (rpm, _) = hud::drivetrain_readout(&self.session);
            Cue {
                engine: Some((rpm, throttle)),
                squeal: squeal.min(1.0),
                impact: self.session.impact,
                countdown: race
                    .countdown()
                    .map(|l| libm::ceil(l) as i32)
                    .or((race.race_time() > 0.0 && race.race_time() < 0.5).then_some(0)),
            }
        } else {
            Cue::default()
        };
        let paused_playback = matches!(self.session.mode, Play::Playback { paused: true, .. });
        // `--mute` silences this run without changing the saved setting.
        let gain = if paused_playback || self.opts.mute {
            0.0
        } else {
            self.prefs.gain()
        };
        self.sound.update(&cue, gain, dt);
    }

    /// Log each menu as it appears, with its rows' places, for the end-to-end tests.
    fn log_menu(&mut self, l: &MenuLayout) {
        let key = match &self.screen {
            Screen::Race | Screen::Replay | Screen::Controls(_) | Screen::Error(_) => {
                self.screen.name().to_string()
            }
            _ => format!(
                "{}:{}:{}",
                self.screen.name(),
                self.menu.title,
                self.menu.cursor
            ),
        };
        if key == self.logged_menu {
            return;
        }
        self.logged_menu = key;
        let rows: Vec<String> = if matches!(
            self.screen,
            Screen::Race | Screen::Replay | Screen::Controls(_) | Screen::Error(_)
        ) {
            Vec::new()
        } else {
            self.menu
                .items
                .iter()
                .zip(&l.rows)
                .map(|(it, r)| {
                    format!(
                        "{{\"id\":\"{}\",\"value\":\"{}\",\"x\":{:.0},\"y\":{:.0},\"w\":{:.0},\"h\":{:.0}}}",
                        it.id,
                        it.value_text(),
                        r.x,
                        r.y,
                        r.w,
                        r.h
                    )
                })
                .collect()
        };
        let touch: Vec<String> = if self.screen == Screen::Race {
            self.hud_layout()
                .touch
                .iter()
                .map(|(b, r)| {
                    format!(
                        "{{\"button\":\"{b:?}\",\"x\":{:.0},\"y\":{:.0},\"w\":{:.0},\"h\":{:.0}}}",
                        r.x, r.y, r.w, r.h
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        macroquad::logging::info!(
            "RACER_SCREEN {{\"screen\":\"{}\",\"cursor\":{},\"items\":[{}],\"touch\":[{}]}}",
            self.screen.name(),
            self.menu.cursor,
            rows.join(","),
            touch.join(",")
        );
    }

    /// One line of JSON about the run so far (the end-to-end tests read it). New fields only
    /// at the end.
    pub fn report(&self) -> String {
        let s = &self.session;
        let r = &s.race;
        let me = &r.cars[0];
        let p = me.vehicle.body().position_ws;
        let (ft, pt, n) = self.meter;
        let n = n.max(1) as f64;
        let sectors: Vec<String> = s
            .timing
            .cars
            .first()
            .map(|t| {
                t.laps
                    .iter()
                    .map(|l| format!("[{:.3},{:.3},{:.3}]", l.splits[0], l.splits[1], l.splits[2]))
                    .collect()
            })
            .unwrap_or_default();
        format!(
            "{{\"frames\":{},\"ticks\":{},\"sim_time\":{:.4},\"hash\":\"{:016x}\",\"player_progress\":{:.3},\"player_distance\":{:.3},\"player_max_speed\":{:.3},\"player_laps\":{},\"player_position\":{},\"finite\":{},\"barrier_contacts\":{},\"car_contacts\":{},\"resets\":{},\"cars\":{},\"model\":\"{}\",\"autopilot\":{},\"car\":\"{}\",\"track\":\"{}\",\"difficulty\":\"{}\",\"laps\":{},\"screen\":\"{}\",\"sound\":{},\"gamepad\":{},\"touch_controls\":{},\"camera\":\"{}\",\"telemetry\":{},\"frame_ms\":{:.3},\"physics_ms\":{:.4},\"smoke\":{},\"player_sectors\":[{}],\"replay_steps\":{},\"replay_match\":{},\"heading_error\":{:.3},\"player_lateral\":{:.3},\"physics_ms_max\":{:.4},\"racing_frames\":{},\"props_knocked\":{}}}",
            self.frames,
            r.ticks,
            r.time,
            r.hash(),
            me.progress,
            me.progress - s.start_progress,
            s.max_speed,
            me.laps_done(&r.track),
            r.position_of(0),
            p.is_finite() && me.vehicle.body().velocity_ws.is_finite(),
            r.stats.barrier_contacts,
            r.stats.car_contacts,
            r.cars.iter().map(|c| c.resets).sum::<u32>(),
            r.cars.len(),
            me.vehicle.model().name(),
            r.autopilot,
            s.setup.car,
            s.setup.track,
            s.setup.difficulty.name(),
            r.laps,
            self.screen.name(),
            sound::available() && !self.prefs.mute && !self.opts.mute,
            self.pads.pad.connected,
            self.touch,
            self.camera.mode.name(),
            self.telemetry,
            1000.0 * ft / n,
            1000.0 * pt / n,
            s.smoke.len(),
            sectors.join(","),
            s.progress().1,
            self.replay_match.map_or("null".to_string(), |m| m.to_string()),
            racer::timing::heading_error(r, 0),
            me.projection.lateral,
            1000.0 * self.physics_max,
            self.meter.2,
            r.props_knocked(),
        )
    }
}

/// The sky's clear colour (sRGB).
pub const SKY: [u8; 3] = [140, 190, 235];
