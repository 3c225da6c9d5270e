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

use super::orbit::Orbit;
use super::panel::{self, Action, PanelState};
use super::pointer::{self as pointer_map, Pointer};
use super::reload::{FileState, ReloadDone};
use super::script::{self, Step};
use super::session::LiveSession;
use super::starter::{Run, Starter};
use super::watch::Watcher;
use crate::Error;
use crate::gpu::{Gpu, PanelDraw, Shown, TimingMode, ViewMapping, WindowSurface};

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
    event_loop.run_app(&mut app).map_err(|e| window_error("window event loop failed", e))?;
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
        running.window.request_redraw();
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(running) = &mut self.running else { return };
        let response = running.egui_state.on_window_event(&running.window, &event);
        if !matches!(event, WindowEvent::RedrawRequested) {
            // Input, resize, focus...: draw the change. Without input and animation the window stays idle.
            running.window.request_redraw();
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => running.resize(size.width, size.height),
            WindowEvent::RedrawRequested => match running.frame(&self.options) {
                Ok(Continue::Yes) => {
                    if running.keep_drawing(&self.options) {
                        running.window.request_redraw();
                    }
                }
                Ok(Continue::No) => event_loop.exit(),
                Err(error) => {
                    self.failure = Some(error);
                    event_loop.exit();
                }
            },
            WindowEvent::CursorMoved { position, .. } => {
                running.cursor = Some((position.x as f32, position.y as f32));
                if response.consumed {
                    return;
                }
                let mut camera = running.session.executor().camera();
                if running.orbit.moved((position.x as f32, position.y as f32), &mut camera) {
                    running.session.executor_mut().set_camera(camera);
                }
                if let Some(at) = running.view_pixel() {
                    running.pointer.moved(at);
                }
            }
            WindowEvent::CursorLeft { .. } => running.cursor = None,
            // Releases always reach the orbit, so a drag that ends over the panel does not stick.
            WindowEvent::MouseInput { state: ElementState::Released, button, .. } => {
                running.orbit.button(button, false);
                if button == MouseButton::Left {
                    running.pointer.release();
                }
            }
            _ if response.consumed || running.over_panel() => {}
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
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(running) = &self.running else { return };
        if running.keep_drawing(&self.options) {
            running.window.request_redraw();
        }
        // A script waiting for a reload sleeps until the reload's event or its deadline, then checks again.
        match running.waiting {
            Some(deadline) if Instant::now() >= deadline => running.window.request_redraw(),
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
        scripted || options.frames.is_some() || self.session.animated() || self.egui_repaint || shown_changed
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

    fn frame(&mut self, options: &LiveOptions) -> Result<Continue, Error> {
        if let Continue::No = self.run_script(options)? {
            return Ok(Continue::No);
        }
        // A script waiting for a reload leaves the window idle, as it is while a person saves in an editor (the
        // window redraws on a change only): the finished reload wakes it.
        if self.yields_to_rebuild() || self.waiting.is_some() {
            return Ok(Continue::Yes);
        }
        let started = Instant::now();
        self.sync_shown();
        // Timestamps go into the executor's ring; figures of an earlier frame show up once the GPU finished it.
        let executor = self.session.executor_mut();
        // The running executor may be new since the last frame (a reload): it gets the pointer here.
        executor.set_mouse(self.pointer.value());
        let rendered = executor.render_frame(&self.gpu, TimingMode::Async);
        let timings = match rendered.and_then(|_| executor.poll_timings(&self.gpu)) {
            Ok(t) => t,
            Err(error) => {
                self.panel.message = Some(format!("frame failed: {error}"));
                None
            }
        };
        self.session.executor_mut().time += 1.0 / 60.0;
        self.rendered = Some(self.session.generation());

        // The panel.
        let input = self.egui_state.take_egui_input(&self.window);
        let session = &self.session;
        let panel = &mut self.panel;
        let mut actions = Vec::new();
        let output = self.egui_ctx.run_ui(input, |ui| actions = panel::ui(ui, PANEL_WIDTH, session, panel));
        self.egui_state.handle_platform_output(&self.window, output.platform_output);
        self.egui_repaint =
            output.viewport_output.get(&egui::ViewportId::ROOT).is_some_and(|v| v.repaint_delay.is_zero());
        for action in actions {
            self.apply(action);
        }

        // Compose: the shown texture on the left, the panel on the right, into the offscreen frame; present it.
        let plan = self.session.plan();
        // Only what the plan keeps intact to the end of the frame (the shown texture is retained, see
        // `sync_shown`); anything else shows the output.
        let (physical, mapping) = match self.panel.shown.as_ref().and_then(|name| plan.texture_by_name(name)) {
            Some(id) => match plan.readable(id) {
                Ok(p) => (p, self.panel.mapping),
                Err(_) => (plan.output.1, ViewMapping::default()),
            },
            None => (plan.output.1, ViewMapping { channel: None, ..ViewMapping::default() }),
        };
        let width = self.surface.size().0 as f32 - PANEL_WIDTH;
        let level = self.panel.level.min(plan.physical[physical.0].mip_levels.saturating_sub(1));
        let shown = Shown { executor: self.session.executor(), physical, level, mapping, width };
        let primitives = self.egui_ctx.tessellate(output.shapes, output.pixels_per_point);
        let mut textures = output.textures_delta;
        let panel = PanelDraw { primitives: &primitives, textures: &mut textures };
        if let Err(error) = self.surface.draw(&self.gpu, &self.window, shown, panel) {
            self.panel.message = Some(format!("cannot draw the window: {error}"));
        }
        self.frames += 1;
        if let Some((written, noticed, built, rebuild)) = self.measure_from.take() {
            let ms = |d: Duration| d.as_secs_f64() * 1e3;
            println!(
                "reload latency: {:.1} ms (file write → first frame with the new pipeline; write → seen {:.1}, \
                 seen → built {:.1} of which rebuild {:.1}, built → frame done {:.1}, this frame {:.1}, \
                 frames before {:.1})",
                ms(written.elapsed()),
                ms(noticed.saturating_duration_since(written)),
                ms(built.saturating_duration_since(noticed)),
                ms(rebuild),
                ms(built.elapsed()),
                ms(started.elapsed()),
                self.panel.frame_ms,
            );
        }
        self.panel.smooth(timings.as_ref(), started.elapsed().as_secs_f64() * 1e3);
        Ok(Continue::Yes)
    }

    fn apply(&mut self, action: Action) {
        match action {
            // The reload running now builds from the edits it started with: edits wait for it.
            action @ Action::Edit(_) if self.building() => self.deferred.push(action),
            Action::Edit(edit) => self.with_job_held(|this| match this.session.edit(&this.gpu, &edit) {
                Ok(()) => this.panel.message = None,
                Err(reason) => this.panel.message = Some(format!("refused: {reason}")),
            }),
            Action::SetUniform(name, value) => self.session.set_uniform(&name, value),
            Action::ResetUniform(name) => self.session.reset_uniform(&name),
            Action::SaveBeside => {
                self.panel.message = Some(match super::save::save_beside(&self.session) {
                    Ok(path) => format!("wrote {}", path.display()),
                    Err(e) => format!("not saved: {e}"),
                })
            }
            Action::SaveShown(file) => {
                let shown = (self.panel.shown.as_deref(), self.panel.level);
                self.panel.message = Some(match super::save::save_shown(&self.session, &self.gpu, shown, file) {
                    Ok((path, note)) => format!("wrote {} ({note})", path.display()),
                    Err(e) => format!("not saved: {e}"),
                })
            }
        }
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
