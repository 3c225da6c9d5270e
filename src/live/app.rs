//! The live window (winit 0.30): the pipeline's output (or any texture) on the left, the egui panel on the right,
//! hot reload from the file watcher, mouse orbit / pan / zoom, and scripted runs for tests.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::window::{Window, WindowId};

use super::orbit::Orbit;
use super::panel::{self, Action, PanelState};
use super::script::{self, Step};
use super::session::LiveSession;
use super::view::{TextureView, ViewMapping};
use super::watch::Watcher;
use crate::Error;
use crate::gpu::{Gpu, TimingMode};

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

/// Reads a script file.
pub fn read_script(path: &Path) -> Result<Vec<Step>, Error> {
    let text =
        std::fs::read_to_string(path).map_err(|e| Error::Usage(format!("cannot read {}: {e}", path.display())))?;
    script::parse(&text).map_err(Error::Usage)
}

enum UserEvent {
    FilesChanged(Vec<PathBuf>, Instant),
}

/// Opens the window and runs until it is closed (or the frames/script end). Returns an error for a failed
/// `expect` step, so scripted tests can fail.
pub fn run(options: LiveOptions) -> Result<(), Error> {
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .map_err(|e| Error::Usage(format!("cannot open a window (is a display available?): {e}")))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App { options, proxy: event_loop.create_proxy(), running: None, failure: None };
    event_loop.run_app(&mut app).map_err(|e| Error::Usage(format!("window event loop failed: {e}")))?;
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
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    session: LiveSession,
    watcher: Watcher,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    frame_texture: wgpu::Texture,
    frame_view: wgpu::TextureView,
    compose: TextureView,
    present: TextureView,
    panel: PanelState,
    orbit: Orbit,
    frames: u32,
    script: VecDeque<Step>,
    /// Set by a file step: when it wrote, and how many reloads had happened before.
    last_write: Option<(Instant, u64)>,
    /// A `wait-reload` step in progress: its deadline.
    waiting: Option<Instant>,
    pending_frames: u32,
    /// A reload finished; the next presented frame measures write → first frame.
    measure_from: Option<Instant>,
}

const FRAME_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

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
            UserEvent::FilesChanged(changed, noticed) => running.reload(&changed, noticed),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(running) = &mut self.running else { return };
        let response = running.egui_state.on_window_event(&running.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => running.resize(size.width, size.height),
            WindowEvent::RedrawRequested => match running.frame(&self.options) {
                Ok(Continue::Yes) => running.window.request_redraw(),
                Ok(Continue::No) => event_loop.exit(),
                Err(error) => {
                    self.failure = Some(error);
                    event_loop.exit();
                }
            },
            _ if response.consumed => {}
            WindowEvent::MouseInput { state, button, .. } => {
                running.orbit.button(button, state == ElementState::Pressed);
            }
            WindowEvent::CursorMoved { position, .. } => {
                let mut camera = running.session.executor().camera();
                if running.orbit.moved((position.x as f32, position.y as f32), &mut camera) {
                    running.session.executor_mut().set_camera(camera);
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

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(running) = &self.running {
            running.window.request_redraw();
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
        let window = Arc::new(
            event_loop.create_window(attributes).map_err(|e| Error::Usage(format!("cannot create a window: {e}")))?,
        );
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| Error::Usage(format!("cannot create a surface for the window: {e}")))?;
        let gpu = Gpu::with_instance(instance, Some(&surface))?;
        eprintln!("adapter: {}", gpu.describe());
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| Error::Usage("the adapter cannot present to this window".into()))?;
        // egui and the pipeline's 8-bit outputs hold display values: present them without another sRGB encode.
        let caps = surface.get_capabilities(&gpu.adapter);
        if let Some(linear) = caps.formats.iter().find(|f| !f.is_srgb()) {
            config.format = *linear;
        }
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&gpu.device, &config);

        let session = LiveSession::open(&gpu, &options.pipeline, output_size(size.width, size.height, scale))?;
        let mut watcher = Watcher::new(move |changed| {
            let _ = proxy.send_event(UserEvent::FilesChanged(changed, Instant::now()));
        })
        .map_err(Error::Usage)?;
        watcher.set_files(&session.watched_files());

        let egui_ctx = egui::Context::default();
        let max_side = gpu.device.limits().max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(scale),
            None,
            Some(max_side),
        );
        let egui_renderer = egui_wgpu::Renderer::new(&gpu.device, FRAME_FORMAT, egui_wgpu::RendererOptions::default());
        let (frame_texture, frame_view) = frame_target(&gpu, size.width, size.height);
        let compose = TextureView::new(&gpu, FRAME_FORMAT)?;
        let present = TextureView::new(&gpu, config.format)?;
        let orbit = Orbit::default();
        Ok(Self {
            window,
            surface,
            config,
            gpu,
            session,
            watcher,
            egui_ctx,
            egui_state,
            egui_renderer,
            frame_texture,
            frame_view,
            compose,
            present,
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

    fn reload(&mut self, changed: &[PathBuf], noticed: Instant) {
        // Latency counts from the scripted write when there was one, else from the watcher's notice.
        let started = self.last_write.map_or(noticed, |(written, _)| written);
        let outcome = self.session.reload(&self.gpu, changed, noticed);
        let names: Vec<String> = changed.iter().map(|p| p.display().to_string()).collect();
        eprintln!(
            "reload {} after a change to {} ({:.0} ms to rebuild)",
            if outcome.ok { "ok" } else { "FAILED" },
            names.join(", "),
            outcome.latency.as_secs_f64() * 1e3
        );
        if outcome.ok {
            self.measure_from = Some(started);
        }
        self.watcher.set_files(&self.session.watched_files());
    }

    fn resize(&mut self, width: u32, height: u32) {
        if width == 0 || height == 0 {
            return;
        }
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.gpu.device, &self.config);
        let (texture, view) = frame_target(&self.gpu, width, height);
        self.frame_texture = texture;
        self.frame_view = view;
        if let Err(error) = self.session.resize(&self.gpu, output_size(width, height, 1.0)) {
            self.panel.message = Some(format!("cannot re-plan at the new size: {error}"));
        }
    }

    /// Runs script steps that do not need a frame; returns whether to keep running.
    fn run_script(&mut self, options: &LiveOptions) -> Result<Continue, Error> {
        if self.pending_frames > 0 {
            self.pending_frames -= 1;
            return Ok(Continue::Yes);
        }
        if let Some(deadline) = self.waiting {
            if self.reloaded_since_write() {
                self.waiting = None;
            } else if Instant::now() > deadline {
                return Err(Error::Usage("script: no reload happened before the wait timed out".into()));
            } else {
                return Ok(Continue::Yes);
            }
        }
        while let Some(step) = self.script.pop_front() {
            match step {
                Step::Frames(n) => {
                    self.pending_frames = n.saturating_sub(1);
                    return Ok(Continue::Yes);
                }
                Step::Screenshot(path) => self.screenshot(&path)?,
                Step::SaveOutput(path) => {
                    let data = self.session.executor().read_output(&self.gpu)?;
                    crate::output::save_png(&data, crate::output::auto_mapping(&data), &path).map_err(Error::Usage)?;
                    println!("saved output {}", path.display());
                }
                Step::Copy(from, to) => {
                    let text = std::fs::read(&from).map_err(|e| Error::Usage(format!("{}: {e}", from.display())))?;
                    let tmp = to.with_extension("tmp-save");
                    std::fs::write(&tmp, text).map_err(|e| Error::Usage(format!("{}: {e}", tmp.display())))?;
                    std::fs::rename(&tmp, &to).map_err(|e| Error::Usage(format!("{}: {e}", to.display())))?;
                    self.mark_write();
                }
                Step::Truncate(path) => {
                    std::fs::write(&path, "").map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
                    self.mark_write();
                }
                Step::WaitReload(seconds) => {
                    if !self.reloaded_since_write() {
                        self.waiting = Some(Instant::now() + Duration::from_secs_f32(seconds.max(0.1)));
                        return Ok(Continue::Yes);
                    }
                }
                Step::Expect(ok) => {
                    let good = self.session.error.is_none() && self.session.last_reload.as_ref().is_none_or(|r| r.ok);
                    if good != ok {
                        let state = self.session.error.clone().unwrap_or_else(|| "no error".into());
                        return Err(Error::Usage(format!(
                            "script: expected {}, found {state}",
                            if ok { "a good reload" } else { "an error" }
                        )));
                    }
                    println!("expect {}: yes", if ok { "ok" } else { "error" });
                }
                Step::Quit => return Ok(Continue::No),
            }
        }
        if let Some(limit) = options.frames
            && self.frames >= limit
        {
            if let Some(path) = &options.screenshot {
                self.screenshot(path)?;
            }
            return Ok(Continue::No);
        }
        if options.frames.is_none() && !options.script.is_empty() && self.script.is_empty() {
            return Ok(Continue::No);
        }
        Ok(Continue::Yes)
    }

    fn mark_write(&mut self) {
        self.last_write = Some((Instant::now(), self.session.reloads));
    }

    fn reloaded_since_write(&self) -> bool {
        self.last_write.is_none_or(|(_, before)| self.session.reloads > before)
    }

    fn screenshot(&self, path: &Path) -> Result<(), Error> {
        let size = (self.config.width, self.config.height);
        let data = crate::gpu::readback::read_texture(
            &self.gpu,
            &self.frame_texture,
            crate::spec::Format::Rgba8Unorm,
            size,
            "window",
        )?;
        crate::output::save_png(&data, crate::output::Mapping::Unit, path).map_err(Error::Usage)?;
        println!("screenshot {}", path.display());
        Ok(())
    }

    fn frame(&mut self, options: &LiveOptions) -> Result<Continue, Error> {
        if let Continue::No = self.run_script(options)? {
            return Ok(Continue::No);
        }
        let started = Instant::now();
        // Timestamps go into the executor's ring; figures of an earlier frame show up once the GPU finished it.
        let executor = self.session.executor_mut();
        let rendered = executor.render_frame(&self.gpu, TimingMode::Async);
        let timings = match rendered.and_then(|_| executor.poll_timings(&self.gpu)) {
            Ok(t) => t,
            Err(error) => {
                self.panel.message = Some(format!("frame failed: {error}"));
                None
            }
        };
        self.session.executor_mut().time += 1.0 / 60.0;

        // The panel.
        let input = self.egui_state.take_egui_input(&self.window);
        let session = &self.session;
        let panel = &mut self.panel;
        let mut actions = Vec::new();
        let output = self.egui_ctx.run_ui(input, |ui| actions = panel::ui(ui, PANEL_WIDTH, session, panel));
        self.egui_state.handle_platform_output(&self.window, output.platform_output);
        for action in actions {
            self.apply(action);
        }

        // Compose: the shown texture on the left, the panel on the right, into the offscreen frame.
        let mut encoder =
            self.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("window") });
        let plan = self.session.plan();
        let (physical, mapping) = match self.panel.shown.as_ref().and_then(|name| plan.texture_by_name(name)) {
            Some(id) => match plan.textures[id.0].last {
                Some(p) => (p, self.panel.mapping),
                None => (plan.output.1, ViewMapping::default()),
            },
            None => (plan.output.1, ViewMapping { channel: None, ..ViewMapping::default() }),
        };
        let view_width = (self.config.width as f32 - PANEL_WIDTH).max(1.0);
        self.compose.draw(
            &self.gpu,
            &mut encoder,
            self.session.executor().view(physical),
            &self.frame_view,
            (0.0, 0.0, view_width, self.config.height as f32),
            mapping,
        );
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: 1.0,
        };
        let primitives = self.egui_ctx.tessellate(output.shapes, output.pixels_per_point);
        let mut textures_delta = output.textures_delta;
        for (id, deltas) in &textures_delta.set {
            for delta in deltas {
                self.egui_renderer.update_texture(&self.gpu.device, &self.gpu.queue, *id, delta);
            }
        }
        self.egui_renderer.update_buffers(&self.gpu.device, &self.gpu.queue, &mut encoder, &primitives, &screen);
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("panel"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.frame_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let mut pass = pass.forget_lifetime();
            self.egui_renderer.render(&mut pass, &primitives, &screen);
        }
        for id in &textures_delta.free {
            self.egui_renderer.free_texture(id);
        }
        // egui insists the deltas were consumed.
        textures_delta.clear();

        // Present.
        let surface_texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                None
            }
            _ => None,
        };
        if let Some(texture) = &surface_texture {
            let target = texture.texture.create_view(&wgpu::TextureViewDescriptor::default());
            let full = (0.0, 0.0, self.config.width as f32, self.config.height as f32);
            self.present.draw(&self.gpu, &mut encoder, &self.frame_view, &target, full, ViewMapping::default());
        }
        self.gpu.queue.submit([encoder.finish()]);
        if let Some(texture) = surface_texture {
            self.window.pre_present_notify();
            self.gpu.queue.present(texture);
        }
        self.frames += 1;
        if let Some(since) = self.measure_from.take() {
            println!(
                "reload latency: {:.1} ms (file write → first frame with the new pipeline)",
                since.elapsed().as_secs_f64() * 1e3
            );
        }
        self.panel.smooth(timings.as_ref(), started.elapsed().as_secs_f64() * 1e3);
        Ok(Continue::Yes)
    }

    fn apply(&mut self, action: Action) {
        match action {
            Action::Edit(edit) => match self.session.edit(&self.gpu, &edit) {
                Ok(()) => self.panel.message = None,
                Err(reason) => self.panel.message = Some(format!("refused: {reason}")),
            },
            Action::SetUniform(name, value) => self.session.set_uniform(&name, value),
            Action::ResetUniform(name) => self.session.reset_uniform(&name),
            Action::SaveBeside => {
                self.panel.message = Some(match super::save::save_beside(&self.session) {
                    Ok(path) => format!("wrote {}", path.display()),
                    Err(e) => format!("not saved: {e}"),
                })
            }
        }
    }
}

fn output_size(width: u32, height: u32, scale: f32) -> (u32, u32) {
    (((width as f32 - PANEL_WIDTH * scale).max(16.0)) as u32, height.max(16))
}

fn frame_target(gpu: &Gpu, width: u32, height: u32) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("window frame"),
        size: wgpu::Extent3d { width: width.max(1), height: height.max(1), depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: FRAME_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    (texture, view)
}
