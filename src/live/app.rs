//! The live window (winit 0.30): the pipeline's output (or any texture) on the left, the egui panel on the right,
//! hot reload from the file watcher, mouse orbit / pan / zoom, and scripted runs for tests.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::window::{Window, WindowId};

use super::clock::Clock;
use super::orbit::Orbit;
use super::panel::{Action, PanelState};
use super::pointer::{self as pointer_map, Pointer};
use super::reload::{FileState, ReloadDone};
use super::script::{self, Step};
use super::session::LiveSession;
use super::starter::{Run, Starter};
use super::watch::Watcher;
use crate::Error;
use crate::gpu::{Gpu, WindowSurface};
use crate::scene::Camera;
use crate::spec::UniformSpec;

mod frame;
mod input;
mod scripted;

/// Width of the side panel, logical pixels.
pub const PANEL_WIDTH: f32 = 320.0;

/// How to run the live window.
#[derive(Clone, Debug)]
pub struct LiveOptions {
    /// The pipeline file.
    pub pipeline: PathBuf,
    /// Size of the pipeline's output (the window adds the panel).
    pub size: (u32, u32),
    /// Close after this many frames.
    pub frames: Option<u32>,
    /// Save the window here when closing (with `frames`).
    pub screenshot: Option<PathBuf>,
    /// Steps to run (see [`script`]).
    pub script: Vec<Step>,
}

/// Reads a script file (see [`script::read`]).
pub fn read_script(path: &Path) -> Result<Vec<Step>, Error> {
    script::read(path)
}

enum UserEvent {
    /// A reload finished on a worker thread.
    Built(Box<ReloadDone>),
}

/// Opens the window and runs until it is closed (or the frames/script end). Returns an error for a failed
/// `expect` step, so scripted tests can fail.
pub fn run(options: LiveOptions) -> Result<(), Error> {
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| window_error("cannot open a window (is a display available?)", e))?;
    // Frames are drawn on a change (input, reload, panel edit), continuously only while something animates.
    event_loop.set_control_flow(ControlFlow::Wait);
    let mut app = App { options, proxy: event_loop.create_proxy(), running: None, failure: None };
    // The window system's crate unwraps its connection (winit's X11 backend, when the X server goes away): a panic
    // out of the event loop ends live mode with a message, not a backtrace. The window, surface and device are left
    // as they are (dropping them would talk to the lost display again); the process is ending.
    match crate::process::catch_panic(|| event_loop.run_app(&mut app)) {
        Ok(result) => result.map_err(|e| window_error("window event loop failed", e))?,
        Err(panic) => {
            std::mem::forget(app);
            return Err(window_error("the window system failed (did the display go away?)", panic));
        }
    }
    match app.failure {
        Some(failure) => Err(failure),
        None => Ok(()),
    }
}

struct App {
    options: LiveOptions,
    proxy: EventLoopProxy<UserEvent>,
    running: Option<Running>,
    failure: Option<Error>,
}

struct Running {
    window: Arc<Window>,
    /// The surface, the composed frame and the draws into it.
    surface: WindowSurface,
    gpu: Arc<Gpu>,
    session: LiveSession,
    /// The ready reload job the watcher starts (see [`Starter`]).
    starter: Arc<Starter>,
    /// Runs a job on a worker thread and sends the result to the event loop.
    run_job: Arc<Run>,
    /// The changed files as the last finished reload read them.
    reload_read: Vec<(PathBuf, FileState)>,
    /// Panel edits made while a reload ran, applied after it.
    deferred: Vec<Action>,
    /// Where the pointer is (physical pixels), to keep panel input away from the camera.
    cursor: Option<(f32, f32)>,
    /// The `mouse` built-in (Shadertoy's `iMouse`), handed to the running executor each frame.
    pointer: Pointer,
    /// The output remembered by the last `expect-frame headless`.
    remembered: Option<Vec<[f32; 4]>>,
    /// The executor generation that drew the last frame (see [`LiveSession::generation`]).
    rendered: Option<u64>,
    /// egui asked to be drawn again at once (an animation, a widget settling).
    egui_repaint: bool,
    /// `mark-memory`: RSS and the driver's texture + buffer bytes.
    memory_mark: Option<(u64, i64, u32)>,
    watcher: Watcher,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    panel: PanelState,
    orbit: Orbit,
    frames: u32,
    script: VecDeque<Step>,
    /// Set by a file step: when it wrote, the file and its state after, and how many reloads had happened before.
    last_write: Option<(Instant, PathBuf, FileState, u64)>,
    /// A `wait-reload` step in progress: its deadline.
    waiting: Option<Instant>,
    pending_frames: u32,
    /// A reload finished; the next presented frame measures write → first frame: (write, noticed, built, rebuild).
    measure_from: Option<(Instant, Instant, Instant, Duration)>,
    /// The `time` and `frame` built-ins (wall clock, pause, step, reset).
    clock: Clock,
    /// What the last pipeline run read (see [`Running::pipeline_due`]).
    last_inputs: Option<Inputs>,
    /// The clock as the last pipeline run saw it.
    drawn: Option<Drawn>,
    /// Runs of the running executor: (generation, its first `frame`, how many), for `expect-frame headless`.
    runs_here: (u64, u32, u32),
    /// Whether this redraw ran the pipeline.
    ran_this_frame: bool,
    /// Pointer events a script made, for egui.
    scripted_events: Vec<egui::Event>,
    /// `mark-clock`, `mark-runs`, `mark-cpu`.
    marks: scripted::Marks,
    /// Shift is held (Shift + click inspects a pixel).
    shift: bool,
    /// This window asked for the redraw that comes next (one it did not ask for is the system's: an expose).
    redraw_asked: bool,
    /// The panel as last presented: a redraw that runs no pipeline and changes no shape presents nothing.
    last_shapes: Vec<egui::epaint::ClippedShape>,
    /// The viewer mapping last presented.
    presented_mapping: crate::gpu::ViewMapping,
    /// The texture, level and view width the view part of the window was last drawn with.
    presented_view: Option<(crate::graph::PhysicalId, u32, u32)>,
}

/// What a pipeline run reads from the window, the clock aside: a redraw with the same inputs runs nothing.
#[derive(Clone, Debug, PartialEq)]
struct Inputs {
    camera: Camera,
    mouse: [f32; 4],
    uniforms: Vec<UniformSpec>,
}

/// The clock as one pipeline run saw it.
#[derive(Clone, Copy, Debug)]
struct Drawn {
    at: Instant,
    time: f32,
    frame: u32,
}

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match Running::new(event_loop, &self.options, self.proxy.clone()) {
            Ok(running) => self.running = Some(running),
            Err(error) => {
                self.failure = Some(error);
                event_loop.exit();
            }
        }
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, event: UserEvent) {
        let Some(running) = &mut self.running else { return };
        match event {
            UserEvent::Built(done) => running.built(*done),
        }
        running.ask_redraw();
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(running) = &mut self.running else { return };
        let response = running.egui_state.on_window_event(&running.window, &event);
        if !matches!(event, WindowEvent::RedrawRequested) {
            // Input, resize, focus...: draw the change. Without input and animation the window stays idle.
            running.ask_redraw();
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => running.resize(size.width, size.height),
            WindowEvent::RedrawRequested => match running.redraw(&self.options) {
                Ok(Continue::Yes) => {
                    if running.keep_drawing(&self.options) {
                        running.ask_redraw();
                    }
                }
                Ok(Continue::No) => event_loop.exit(),
                Err(error) => {
                    self.failure = Some(error);
                    event_loop.exit();
                }
            },
            WindowEvent::CursorMoved { position, .. } => {
                running.cursor_moved((position.x as f32, position.y as f32), response.consumed)
            }
            WindowEvent::KeyboardInput { event, .. } if !response.consumed => running.key(&event),
            WindowEvent::CursorLeft { .. } => running.cursor = None,
            WindowEvent::ModifiersChanged(modifiers) => running.shift = modifiers.state().shift_key(),
            // Releases always reach the orbit, so a drag that ends over the panel does not stick.
            WindowEvent::MouseInput { state: ElementState::Released, button, .. } => {
                running.orbit.button(button, false);
                if button == MouseButton::Left {
                    running.pointer.release();
                }
            }
            _ if response.consumed || running.over_panel() => {}
            // Shift + click: the pixel inspector, not the camera.
            WindowEvent::MouseInput { state: ElementState::Pressed, button: MouseButton::Left, .. }
                if running.shift && running.view_pixel().is_some() =>
            {
                if let Some((x, y)) = running.view_pixel() {
                    running.apply(Action::Inspect(x as u32, y as u32));
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                running.orbit.button(button, state == ElementState::Pressed);
                if button == MouseButton::Left
                    && let Some(at) = running.view_pixel()
                {
                    running.pointer.press(at);
                }
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                let mut camera = running.session.executor().camera();
                Orbit::zoom(lines, &mut camera);
                running.session.executor_mut().set_camera(camera);
            }
            _ => {}
        }
        // A lost device (a driver reset, the `lose-device` step) ends live mode with that error.
        if let Some(reason) = self.running.as_ref().and_then(|r| r.gpu.lost()) {
            self.failure = Some(crate::gpu::GpuError::DeviceLost { reason }.into());
            event_loop.exit();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(running) = &mut self.running else { return };
        if running.keep_drawing(&self.options) {
            running.ask_redraw();
        }
        // A script waiting for a reload sleeps until the reload's event or its deadline, then checks again.
        match running.waiting {
            Some(deadline) if Instant::now() >= deadline => running.ask_redraw(),
            Some(deadline) => event_loop.set_control_flow(ControlFlow::WaitUntil(deadline)),
            None => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }
}

enum Continue {
    Yes,
    No,
}

impl Running {
    fn new(
        event_loop: &ActiveEventLoop,
        options: &LiveOptions,
        proxy: EventLoopProxy<UserEvent>,
    ) -> Result<Self, Error> {
        let scale = 1.0;
        let width = options.size.0 + PANEL_WIDTH as u32;
        let attributes = Window::default_attributes()
            .with_title(format!("pipewright — {}", options.pipeline.display()))
            .with_inner_size(winit::dpi::PhysicalSize::new(width, options.size.1));
        let window =
            Arc::new(event_loop.create_window(attributes).map_err(|e| window_error("cannot create a window", e))?);
        let (gpu, surface) = WindowSurface::open(window.clone())?;
        let gpu = Arc::new(gpu);
        eprintln!("adapter: {}", gpu.describe());
        let size = window.inner_size();

        let session = LiveSession::open(&gpu, &options.pipeline, output_size(size.width, size.height, scale))?;
        let job_proxy = proxy.clone();
        let job_gpu = gpu.clone();
        let run_job: Arc<Run> = Arc::new(move |job| {
            let (gpu, proxy) = (job_gpu.clone(), job_proxy.clone());
            let spawned = std::thread::Builder::new().name("pipewright reload".into()).spawn(move || {
                let done = job.run(&gpu);
                let _ = proxy.send_event(UserEvent::Built(Box::new(done)));
            });
            if let Err(e) = spawned {
                log::error!("cannot start a reload thread: {e}");
            }
        });
        let mut session = session;
        let starter = Arc::new(Starter::default());
        starter.ready(session.begin_reload(&[], Instant::now()), &*run_job);
        let (watch_starter, watch_run) = (starter.clone(), run_job.clone());
        let mut watcher = Watcher::new(move |burst| watch_starter.burst(burst, &*watch_run))?;
        watcher.set_files(&session.watched_files());

        let egui_ctx = egui::Context::default();
        let max_side = gpu.device_limits().max_texture_side as usize;
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(scale),
            None,
            Some(max_side),
        );
        let orbit = Orbit::default();
        Ok(Self {
            clock: Clock::new(Instant::now()),
            last_inputs: None,
            drawn: None,
            runs_here: (0, 0, 0),
            ran_this_frame: false,
            scripted_events: Vec::new(),
            marks: scripted::Marks::default(),
            shift: false,
            redraw_asked: false,
            last_shapes: Vec::new(),
            presented_mapping: crate::gpu::ViewMapping::default(),
            presented_view: None,
            window,
            surface,
            gpu,
            session,
            starter,
            run_job,
            reload_read: Vec::new(),
            deferred: Vec::new(),
            cursor: None,
            pointer: Pointer::default(),
            remembered: None,
            memory_mark: None,
            egui_repaint: false,
            rendered: None,
            watcher,
            egui_ctx,
            egui_state,
            panel: PanelState::default(),
            orbit,
            frames: 0,
            script: options.script.iter().cloned().collect(),
            last_write: None,
            waiting: None,
            pending_frames: 0,
            measure_from: None,
        })
    }

    /// Asks for a redraw (see `redraw_asked`).
    fn ask_redraw(&mut self) {
        self.redraw_asked = true;
        self.window.request_redraw();
    }

    /// Whether a reload job is running.
    fn building(&self) -> bool {
        self.starter.running()
    }

    /// Takes the ready job back before changing what it would build; hands a fresh one over after.
    fn with_job_held(&mut self, change: impl FnOnce(&mut Self)) {
        match self.starter.take() {
            Some(job) => {
                self.session.cancel_reload(job);
                change(self);
                self.starter.ready(self.session.begin_reload(&[], Instant::now()), &*self.run_job);
            }
            None => change(self),
        }
    }

    /// A reload came back from the worker: swap it in (or keep the error), watch what it read, go on.
    fn built(&mut self, done: ReloadDone) {
        if done.skipped {
            // Late events of a save the running pipeline already read: one reload per save, whatever the style.
            self.session.finish_reload(done);
            self.starter.ready(self.session.begin_reload(&[], Instant::now()), &*self.run_job);
            return;
        }
        self.reload_read = done.read.clone();
        // Latency counts from the scripted write when there was one, else from the watcher's first event.
        let noticed = done.noticed;
        let started = self.last_write.as_ref().map_or(noticed, |(written, ..)| *written);
        let outcome = self.session.finish_reload(done);
        let names: Vec<String> = outcome.changed.iter().map(|p| p.display().to_string()).collect();
        eprintln!(
            "reload {} after a change to {} ({:.0} ms to rebuild, {} attempt{})",
            if outcome.ok { "ok" } else { "FAILED" },
            names.join(", "),
            outcome.rebuild.as_secs_f64() * 1e3,
            outcome.attempts,
            if outcome.attempts == 1 { "" } else { "s" }
        );
        if outcome.ok {
            self.measure_from = Some((started, noticed, Instant::now(), outcome.rebuild));
            // A refusal or note from before is stale now.
            self.panel.message = None;
        }
        self.watcher.set_files(&self.session.watched_files());
        // The window may have been resized while the job planned for the old size.
        let (width, height) = self.surface.size();
        let wanted = output_size(width, height, 1.0);
        if self.session.plan().output_size != wanted
            && let Err(error) = self.session.resize(&self.gpu, wanted)
        {
            self.panel.message = Some(format!("cannot re-plan at the new size: {error}"));
        }
        // The next job, ready for the watcher (a burst that came meanwhile starts it now).
        self.starter.ready(self.session.begin_reload(&[], Instant::now()), &*self.run_job);
        for action in std::mem::take(&mut self.deferred) {
            self.apply(action);
        }
    }

    /// Whether the pointer is over the panel (its input is the panel's, never the camera's).
    /// The pointer in output pixels, when it is over the view (for the `mouse` built-in).
    fn view_pixel(&self) -> Option<(f32, f32)> {
        let (width, height) = self.surface.size();
        let view = ((width as f32 - PANEL_WIDTH).max(1.0), height as f32);
        pointer_map::to_output(self.cursor?, view, self.session.plan().output_size)
    }

    fn over_panel(&self) -> bool {
        let view_width = self.surface.size().0 as f32 - PANEL_WIDTH;
        self.cursor.is_some_and(|(x, _)| x >= view_width) || self.egui_ctx.egui_wants_pointer_input()
    }

    /// Whether frames wait for the reload in progress: on a CPU adapter (lavapipe) the "GPU" is the cores the
    /// rebuild runs on, so a frame drawn meanwhile only delays the new pipeline; the window keeps the last frame, and
    /// the finished reload asks for the next one. A real GPU keeps drawing. A pipeline just swapped in is drawn once
    /// first, so saves that keep coming cannot starve the window.
    fn yields_to_rebuild(&self) -> bool {
        self.gpu.is_cpu() && self.building() && self.rendered == Some(self.session.generation())
    }

    /// Whether to draw again without waiting for an event.
    fn keep_drawing(&self, options: &LiveOptions) -> bool {
        if self.yields_to_rebuild() || self.waiting.is_some() {
            return false;
        }
        let scripted = !self.script.is_empty() || self.pending_frames > 0;
        let shown_changed = self.panel.shown.as_deref() != self.session.shown();
        let clock = self.session.animated() && self.clock.wants_frame();
        scripted || options.frames.is_some() || clock || self.egui_repaint || shown_changed || self.pipeline_due()
    }

    /// The pointer moved to `at` (physical pixels): the orbit while a button drags, the `mouse` built-in over the
    /// view. Nothing else: a hover changes no input of the pipeline.
    fn cursor_moved(&mut self, at: (f32, f32), consumed_by_panel: bool) {
        self.cursor = Some(at);
        if consumed_by_panel {
            return;
        }
        let mut camera = self.session.executor().camera();
        if self.orbit.moved(at, &mut camera) {
            self.session.executor_mut().set_camera(camera);
        }
        if let Some(at) = self.view_pixel() {
            self.pointer.moved(at);
        }
    }

    /// Re-plans with the texture the panel shows retained when the running plan does not keep it intact (the
    /// viewer never shows memory a later texture reused). Waits while a reload runs: it plans for the old choice,
    /// and the first frame after it checks again.
    fn sync_shown(&mut self) {
        let wanted = self.panel.shown.clone();
        if self.building() || (wanted.as_deref() == self.session.shown() && self.session.shown_intact()) {
            return;
        }
        self.with_job_held(|this| {
            if let Err(error) = this.session.show(&this.gpu, wanted) {
                this.panel.shown = None;
                this.panel.message = Some(format!("cannot show that texture: {error}"));
            }
        });
    }

    fn resize(&mut self, width: u32, height: u32) {
        if width == 0 || height == 0 {
            return;
        }
        if let Err(error) = self.surface.resize(&self.gpu, width, height) {
            self.panel.message = Some(format!("cannot resize the window's surface: {error}"));
            return;
        }
        self.with_job_held(|this| {
            if let Err(error) = this.session.resize(&this.gpu, output_size(width, height, 1.0)) {
                this.panel.message = Some(format!("cannot re-plan at the new size: {error}"));
            }
        });
    }
}

fn mib(bytes: f64) -> f64 {
    bytes / (1024.0 * 1024.0)
}

fn output_size(width: u32, height: u32, scale: f32) -> (u32, u32) {
    (((width as f32 - PANEL_WIDTH * scale).max(16.0)) as u32, height.max(16))
}

/// A window-system failure.
fn window_error(what: &'static str, reason: impl std::fmt::Display) -> Error {
    Error::Window { what, reason: reason.to_string() }
}

/// A script step that failed (the step's own text is not known here).
fn script_error(reason: String) -> Error {
    Error::Script { file: None, line: None, reason }
}
