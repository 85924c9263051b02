//! A window onto the module: fly through a scene with MSSAO embedded in a swapchain loop, toggle
//! it, look at the AO alone, switch presets, compare it live with the evaluation's peer methods,
//! and read each pass's GPU time in the title.
//!
//! `cargo run --release --example viewer [-- --scene FILE --view NAME]`. Keys: WASD move, Q/E
//! down/up, drag with the left mouse button to look, O AO on/off, V AO only, P next preset,
//! X estimator (published or horizon),
//! M next AO method (MSSAO, Blizzard 16, HBAO 8x6, GTAO 3x(2x3)), Esc quit. `--frames N
//! --script` drives it with synthetic input and exits (the smoke test).

mod camera;
mod renderer;
mod script;

#[path = "../common/cli.rs"]
mod cli;
#[path = "../common/scene_args.rs"]
mod scene_args;

use ash::vk;
use camera::FlyCamera;
use clap::Parser;
use glam::Vec2;
use mssao::harness::peers::Peer;
use mssao::harness::views::View;
use mssao::{Estimator, PassTiming, Preset, Settings};
use renderer::{AoMethod, AoTimings, FrameOutcome, Renderer, ViewMode};
use scene_args::SceneArgs;
use script::Script;
use std::collections::HashSet;
use std::error::Error;
use std::process::ExitCode;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::{ElementState, KeyEvent, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

#[derive(Parser)]
#[command(about = "Fly through a scene with MSSAO live in a swapchain loop")]
struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// Window size WxH.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Starting preset: low, medium, high or ultra.
    #[arg(long, default_value = "medium")]
    preset: String,
    /// Radius of influence in scene units (default: 1/8 of the scene's bounding-box diagonal).
    #[arg(long)]
    radius: Option<f32>,
    /// Exit after this many presented frames.
    #[arg(long)]
    frames: Option<u64>,
    /// Drive the run with synthetic input (camera path, a resize, every toggle); needs --frames.
    #[arg(long, requires = "frames")]
    script: bool,
    /// Run under the validation layer; any warning or error it reports fails the run.
    #[arg(long)]
    validate: bool,
}

/// The AO methods key M cycles through: the module, then the peers at the evaluation's budgets.
const METHODS: [AoMethod; 4] = [
    AoMethod::Mssao,
    AoMethod::Peer(Peer::Blizzard { samples: 16 }),
    AoMethod::Peer(Peer::Hbao { directions: 8, steps: 6 }),
    AoMethod::Peer(Peer::Gtao { slices: 3, steps: 3 }),
];
/// Seconds between title updates in interactive runs (every frame in scripted ones).
const TITLE_INTERVAL: f32 = 0.5;
/// Time step of scripted frames, so the camera path does not depend on the machine's speed.
const SCRIPT_DT: f32 = 1.0 / 30.0;

fn main() -> ExitCode {
    cli::run(|| run(Args::parse()))
}

fn run(args: Args) -> Result<(), Box<dyn Error>> {
    let extent = cli::parse_size("--size", &args.size)?;
    let size = PhysicalSize::new(extent.width, extent.height);
    let preset: Preset = args.preset.parse()?;
    let script = if args.script { args.frames.map(Script::new).transpose()? } else { None };
    if let Some(path) = &args.scene.scene {
        println!("loading {} ...", path.display());
    }
    let view = args.scene.resolve()?;
    println!("scene: {}: {} triangles, loaded in {:.0} ms", view.name, view.mesh.triangle_count(), view.load_ms);
    println!(
        "keys: WASD move, Q/E down/up, left-drag look, O AO on/off, V AO only, P next preset, X estimator, M next AO method, \
         Esc quit"
    );
    let event_loop = EventLoop::new().map_err(|e| format!("cannot open a window: {e}"))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App {
        start: Some(Start { view, size, radius: args.radius, preset, validate: args.validate }),
        frame_limit: args.frames,
        script,
        running: None,
        outcome: Ok(()),
    };
    event_loop.run_app(&mut app)?;
    app.outcome
}

/// What the window and renderer are made from once the event loop runs.
struct Start {
    view: View,
    size: PhysicalSize<u32>,
    radius: Option<f32>,
    preset: Preset,
    validate: bool,
}

struct App {
    start: Option<Start>,
    frame_limit: Option<u64>,
    script: Option<Script>,
    running: Option<Running>,
    outcome: Result<(), Box<dyn Error>>,
}

/// The live viewer. Field order matters: the renderer (and its surface) goes before the window.
struct Running {
    renderer: Renderer,
    window: Window,
    validate: bool,
    scene_name: String,
    radius: f32,
    preset: Preset,
    estimator: Estimator,
    mode: ViewMode,
    camera: FlyCamera,
    held: HashSet<KeyCode>,
    drag: Vec2,
    dragging: bool,
    cursor: Option<PhysicalPosition<f64>>,
    presented: u64,
    last_frame: Instant,
    last_title: Option<Instant>,
    /// The current method's GPU time has been printed since it was chosen.
    timing_printed: bool,
    /// The size the script asked the window for.
    requested_size: Option<PhysicalSize<u32>>,
}

impl Running {
    fn new(event_loop: &ActiveEventLoop, start: Start) -> Result<Self, Box<dyn Error>> {
        let Start { view, size, radius, preset, validate } = start;
        let attributes = Window::default_attributes().with_title("mssao viewer").with_inner_size(size);
        let window = event_loop.create_window(attributes)?;
        let radius = radius.unwrap_or_else(|| view.showcase_radius());
        println!("radius of influence: {radius:.2} scene units");
        let renderer = Renderer::new(&window, &view, Settings::preset(preset, radius), validate)?;
        let (lo, hi) = view.mesh.bounds();
        // A fifth of the scene's diagonal per second: a few seconds across any scene.
        let camera = FlyCamera::looking_at(view.eye, view.target, 0.2 * (hi - lo).length());
        Ok(Self {
            renderer,
            window,
            validate,
            scene_name: view.name,
            radius,
            preset,
            estimator: Settings::preset(preset, radius).estimator,
            mode: ViewMode { ao: true, ao_only: false, method: AoMethod::Mssao },
            camera,
            held: HashSet::new(),
            drag: Vec2::ZERO,
            dragging: false,
            cursor: None,
            presented: 0,
            last_frame: Instant::now(),
            last_title: None,
            timing_printed: false,
            requested_size: None,
        })
    }

    /// The module's settings: the preset at the radius, with the chosen estimator (the preset's
    /// own until X is pressed).
    fn settings(&self) -> Settings {
        let mut s = Settings::preset(self.preset, self.radius);
        s.estimator = self.estimator;
        s
    }

    /// A key press: a toggle, or (held) a movement key.
    fn press(&mut self, key: KeyCode) -> Result<(), Box<dyn Error>> {
        match key {
            KeyCode::KeyO => {
                self.mode.ao = !self.mode.ao;
                self.renderer.set_mode(self.mode)?;
                println!("key O: AO {}", if self.mode.ao { "on" } else { "off" });
            }
            KeyCode::KeyV => {
                self.mode.ao_only = !self.mode.ao_only;
                self.renderer.set_mode(self.mode)?;
                println!("key V: {}", if self.mode.ao_only { "AO-only view" } else { "lit view" });
            }
            KeyCode::KeyP => {
                let next =
                    Preset::ALL.iter().position(|&p| p == self.preset).map_or(0, |i| (i + 1) % Preset::ALL.len());
                self.preset = Preset::ALL[next];
                self.estimator = Settings::preset(self.preset, self.radius).estimator;
                self.renderer.set_settings(self.settings())?;
                println!(
                    "key P: preset {:?} ({} finest samples, {:?})",
                    self.preset,
                    self.renderer.settings().finest_samples,
                    self.estimator
                );
            }
            KeyCode::KeyX => {
                self.estimator = match self.estimator {
                    Estimator::Published => Estimator::Horizon,
                    // Estimators added later cycle back to the published one.
                    _ => Estimator::Published,
                };
                self.renderer.set_settings(self.settings())?;
                println!("key X: estimator {:?}", self.estimator);
            }
            KeyCode::KeyM => {
                let next = METHODS.iter().position(|&m| m == self.mode.method).map_or(0, |i| (i + 1) % METHODS.len());
                self.mode.method = METHODS[next];
                self.renderer.set_mode(self.mode)?;
                self.timing_printed = false;
                println!("key M: {}", self.mode.method.label());
            }
            _ if camera::is_move_key(key) => {
                self.held.insert(key);
            }
            _ => {}
        }
        Ok(())
    }

    fn title(&self) -> String {
        let extent = self.renderer.extent();
        let view = if self.mode.ao_only { "AO only" } else { "lit" };
        let mut title = format!(
            "mssao viewer: {} {}x{} | {:?}, {:?} | {view} | ",
            self.scene_name, extent.width, extent.height, self.preset, self.estimator
        );
        match (self.mode.ao, self.renderer.timings()) {
            (false, _) => title.push_str("AO off"),
            (true, None) => title.push_str(&format!("{}: timing...", self.mode.method.label())),
            (true, Some(timings)) => title.push_str(&self.timing_summary(timings)),
        }
        title
    }

    /// "MSSAO 12.3 ms: d1 0.8 d2 0.2 S2 0.3 L2 0.2 S1 1.6 L1 1.5 finest 7.5", or "HBAO (8 directions x 6
    /// steps) 9.1 ms: raw 8.2 blur 0.9", from the current method's GPU times.
    fn timing_summary(&self, timings: &AoTimings) -> String {
        match timings {
            AoTimings::Mssao(passes) => mssao_summary(passes),
            AoTimings::Peer(t) => {
                format!("{} {:.1} ms: raw {:.1} blur {:.1}", self.mode.method.label(), t.raw + t.blur, t.raw, t.blur)
            }
        }
    }

    /// Draws a frame after applying the script's input for it (if scripted) and moving the
    /// camera; returns whether it was presented.
    fn frame(&mut self, script: Option<&Script>) -> Result<bool, Box<dyn Error>> {
        let dt = if script.is_some() {
            SCRIPT_DT
        } else {
            let now = Instant::now();
            let dt = (now - self.last_frame).as_secs_f32();
            self.last_frame = now;
            dt
        };
        if let Some(script) = script {
            let step = script.step(self.presented);
            if step.resize && self.requested_size.is_none() {
                let e = self.renderer.extent();
                let size = PhysicalSize::new(e.width * 5 / 4, e.height * 5 / 4);
                println!("script: requesting a window of {}x{}", size.width, size.height);
                // X11 answers later, with a Resized event.
                let _ = self.window.request_inner_size(size);
                self.requested_size = Some(size);
            }
            if let Some(key) = step.press {
                self.press(key)?;
            }
            self.held = step.held.iter().copied().collect();
            self.drag = step.drag;
        }
        self.camera.update(self.held.iter().copied(), self.drag, dt);
        self.drag = Vec2::ZERO;
        let size = self.window.inner_size();
        let window_extent = vk::Extent2D { width: size.width, height: size.height };
        let outcome = self.renderer.draw(self.camera.view(), window_extent, |old, new| {
            println!(
                "resize: {}x{} -> {}x{} (swapchain, G-buffer, module)",
                old.width, old.height, new.width, new.height
            )
        })?;
        if !matches!(outcome, FrameOutcome::Presented) {
            return Ok(false);
        }
        self.presented += 1;
        if let (false, Some(timings)) = (self.timing_printed, self.renderer.timings()) {
            println!("timing: {}", self.timing_summary(timings));
            self.timing_printed = true;
        }
        let due = self.last_title.map_or(true, |t| script.is_some() || t.elapsed().as_secs_f32() > TITLE_INTERVAL);
        if due {
            self.window.set_title(&self.title());
            self.last_title = Some(Instant::now());
        }
        Ok(true)
    }

    /// Tears down the Vulkan side; with validation on, any message it reported is the error.
    fn finish(self) -> Result<(), Box<dyn Error>> {
        let title = self.title();
        let Running { renderer, window, validate, presented, .. } = self;
        let messages = renderer.finish();
        drop(window);
        println!("viewer: {presented} frames presented; last title: {title}");
        if validate && !messages.is_empty() {
            let list: Vec<String> = messages.iter().map(|m| m.to_string()).collect();
            return Err(format!("validation reported {} message(s):\n{}", list.len(), list.join("\n")).into());
        }
        Ok(())
    }
}

/// "MSSAO 12.3 ms: d1 0.8 d2 0.2 S2 0.3 L2 0.2 S1 1.6 L1 1.5 finest 7.5" from the passes' times.
fn mssao_summary(passes: &[PassTiming]) -> String {
    let total: f64 = passes.iter().map(|p| p.ms).sum();
    let parts: Vec<String> = passes
        .iter()
        .map(|p| {
            let short = p.name.replace("downsample ", "d").replace("samples ", "S").replace("level ", "L");
            format!("{short} {:.1}", p.ms)
        })
        .collect();
    format!("MSSAO {total:.1} ms: {}", parts.join(" "))
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, error: Box<dyn Error>) {
        if self.outcome.is_ok() {
            self.outcome = Err(error);
        }
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        let Some(start) = self.start.take() else { return };
        match Running::new(event_loop, start) {
            Ok(running) => self.running = Some(running),
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(running) = self.running.as_mut() else { return };
        let result = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(_) => {
                running.renderer.window_resized();
                Ok(())
            }
            WindowEvent::KeyboardInput {
                event: KeyEvent { physical_key: PhysicalKey::Code(key), state, repeat: false, .. },
                ..
            } => match state {
                ElementState::Pressed if key == KeyCode::Escape => {
                    event_loop.exit();
                    Ok(())
                }
                ElementState::Pressed => running.press(key),
                ElementState::Released => {
                    running.held.remove(&key);
                    Ok(())
                }
            },
            WindowEvent::MouseInput { state, button: MouseButton::Left, .. } => {
                running.dragging = state == ElementState::Pressed;
                Ok(())
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let (true, Some(last)) = (running.dragging, running.cursor) {
                    running.drag += Vec2::new((position.x - last.x) as f32, (position.y - last.y) as f32);
                }
                running.cursor = Some(position);
                Ok(())
            }
            WindowEvent::RedrawRequested => running.frame(self.script.as_ref()).map(|presented| {
                if presented && self.frame_limit.is_some_and(|n| running.presented >= n) {
                    event_loop.exit();
                }
            }),
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(running) = &self.running {
            running.window.request_redraw();
        }
    }

    fn exiting(&mut self, _: &ActiveEventLoop) {
        let Some(running) = self.running.take() else { return };
        let requested = running.requested_size;
        let extent = running.renderer.extent();
        let finished = running.finish();
        let resize_missing = requested.filter(|s| (s.width, s.height) != (extent.width, extent.height));
        let result = finished.and_then(|()| match resize_missing {
            Some(s) => {
                Err(format!("the scripted resize to {}x{} never reached the swapchain", s.width, s.height).into())
            }
            None => Ok(()),
        });
        if let (Ok(()), Err(e)) = (&self.outcome, result) {
            self.outcome = Err(e);
        }
    }
}
