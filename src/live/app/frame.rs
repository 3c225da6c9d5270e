//! One redraw of the live window: the pipeline runs only when one of its inputs changed (camera, uniforms, the
//! pointer's `mouse`, the clock of a pipeline that reads it, a reload, an edit or a resize); otherwise the panel is
//! composed over the output the last run left (a hover costs the panel, not the pipeline). Then the panel's actions.

use std::time::{Duration, Instant};

use super::{Continue, Drawn, Inputs, LiveOptions, PANEL_WIDTH, Running};
use crate::Error;
use crate::gpu::{FrameTimings, PanelDraw, Shown, TimingMode, ViewMapping};
use crate::live::panel::{self, Action};

impl Running {
    /// What the pipeline reads from the window this frame, the clock aside.
    pub(super) fn inputs(&self) -> Inputs {
        let executor = self.session.executor();
        Inputs { camera: executor.camera(), mouse: self.pointer.value(), uniforms: executor.uniform_values().to_vec() }
    }

    /// Whether the next redraw must run the pipeline.
    pub(super) fn pipeline_due(&self) -> bool {
        self.rendered != Some(self.session.generation())
            || self.last_inputs.as_ref() != Some(&self.inputs())
            || (self.session.animated() && self.clock.wants_frame())
    }

    /// Runs the pipeline when it is due, at the clock's time and frame; returns the timings that came back.
    fn run_pipeline(&mut self, now: Instant) -> Option<FrameTimings> {
        if !self.pipeline_due() {
            return None;
        }
        let inputs = self.inputs();
        let (time, frame) = (self.clock.seconds(now) as f32, self.clock.frame());
        let executor = self.session.executor_mut();
        // The running executor may be new since the last frame (a reload): it gets the pointer and clock here.
        executor.set_mouse(self.pointer.value());
        let previous = self.drawn.map_or(time, |d| d.time);
        executor.time_delta = (time - previous).max(0.0);
        executor.date = Some(super::super::clock::wall_clock_date(std::time::SystemTime::now()));
        executor.time = time;
        executor.frame = frame;
        // Timestamps go into the executor's ring; figures of an earlier frame show up once the GPU finished it.
        let rendered = self.session.run_frame(&self.gpu, TimingMode::Async);
        let timings = match rendered.and_then(|_| self.session.executor_mut().poll_timings(&self.gpu)) {
            Ok(t) => t,
            Err(error) => {
                self.panel.message = Some(format!("frame failed: {error}"));
                None
            }
        };
        if self.session.animated() {
            self.clock.drawn();
        }
        let generation = self.session.generation();
        self.runs_here = match self.runs_here {
            (g, first, n) if g == generation => (g, first, n + 1),
            _ => (generation, frame, 1),
        };
        self.drawn = Some(Drawn { at: now, time, frame });
        self.rendered = Some(generation);
        self.last_inputs = Some(inputs);
        self.ran_this_frame = true;
        timings
    }

    /// A redraw: the system's (an expose) always presents; this window's own presents only what changed.
    pub(super) fn redraw(&mut self, options: &LiveOptions) -> Result<Continue, Error> {
        let forced = !std::mem::replace(&mut self.redraw_asked, false);
        self.frame(options, forced)
    }

    fn frame(&mut self, options: &LiveOptions, forced: bool) -> Result<Continue, Error> {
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
        self.ran_this_frame = false;
        let timings = self.run_pipeline(started);
        if self.gpu.lost().is_some() {
            // Nothing more can be drawn on this device: live mode ends after this event.
            return Ok(Continue::Yes);
        }

        // The panel.
        let mut input = self.egui_state.take_egui_input(&self.window);
        input.events.append(&mut self.scripted_events);
        let session = &self.session;
        let panel = &mut self.panel;
        let view = panel::View { session, clock: &self.clock, drawn: self.drawn.map(|d| (d.time, d.frame)) };
        let mut actions = Vec::new();
        let output = self.egui_ctx.run_ui(input, |ui| actions = panel::ui(ui, PANEL_WIDTH, &view, panel));
        self.egui_state.handle_platform_output(&self.window, output.platform_output);
        self.egui_repaint =
            output.viewport_output.get(&egui::ViewportId::ROOT).is_some_and(|v| v.repaint_delay.is_zero());
        for action in actions {
            self.apply(action);
        }
        self.auto_range();

        // Compose: the shown texture on the left, the panel on the right, into the offscreen frame; present it.
        let plan = self.session.plan();
        // Only what the plan keeps intact to the end of the frame (the shown texture is retained, see
        // `sync_shown`); anything else shows the output.
        let (physical, mapping) = match self.panel.shown.as_ref().and_then(|name| plan.texture_by_name(name)) {
            Some(id) => match plan.readable(id) {
                Ok(p) => (p, self.panel.mapping_for(plan.textures[id.0].format)),
                Err(_) => (plan.output.1, ViewMapping::default()),
            },
            None => (plan.output.1, ViewMapping { channel: None, ..ViewMapping::default() }),
        };
        let width = self.surface.size().0 as f32 - PANEL_WIDTH;
        let level = self.panel.level.min(plan.physical[physical.0].mip_levels.saturating_sub(1));
        // Nothing new to show (a hover that changes no widget): the window keeps what it shows.
        let unchanged = !forced && !self.ran_this_frame && output.textures_delta.is_empty();
        if unchanged && output.shapes == self.last_shapes && mapping == self.presented_mapping {
            self.frames += 1;
            return Ok(Continue::Yes);
        }
        let view_key = (physical, level, width.to_bits());
        let recompose = forced
            || self.ran_this_frame
            || mapping != self.presented_mapping
            || self.presented_view != Some(view_key)
            || shapes_over_view(&self.last_shapes, width)
            || shapes_over_view(&output.shapes, width);
        self.last_shapes.clone_from(&output.shapes);
        self.presented_mapping = mapping;
        self.presented_view = Some(view_key);
        let shown = Shown { executor: self.session.executor(), physical, level, mapping, width, recompose };
        let primitives = self.egui_ctx.tessellate(output.shapes, output.pixels_per_point);
        let mut textures = output.textures_delta;
        let panel = PanelDraw { primitives: &primitives, textures: &mut textures };
        // egui's renderer panics on a device that went away before the GPU layer reported it: that is a lost device too.
        let drawn = crate::process::catch_panic(|| self.surface.draw(&self.gpu, &self.window, shown, panel));
        match drawn {
            Ok(Ok(())) => {}
            Ok(Err(error)) => self.panel.message = Some(format!("cannot draw the window: {error}")),
            Err(_) if self.gpu.check_lost().is_err() => return Ok(Continue::Yes),
            Err(panic) => return Err(Error::Window { what: "cannot draw the window", reason: panic }),
        }
        self.frames += 1;
        self.report_latency(started);
        if self.ran_this_frame {
            self.panel.smooth(timings.as_ref(), started.elapsed().as_secs_f64() * 1e3);
        }
        Ok(Continue::Yes)
    }

    /// Sets the viewer's range to the shown texture's smallest and largest finite value (of the shown channel, or
    /// of r, g and b), once it has been drawn; asked for by the panel.
    fn auto_range(&mut self) {
        if !self.panel.auto_range || self.rendered != Some(self.session.generation()) {
            return;
        }
        self.panel.auto_range = false;
        let plan = self.session.plan();
        let Some(id) = self.panel.shown.as_deref().and_then(|name| plan.texture_by_name(name)) else { return };
        let Ok(physical) = plan.readable(id) else { return };
        let level = self.panel.level.min(plan.physical[physical.0].mip_levels.saturating_sub(1));
        let data = match self.session.executor().read_physical(&self.gpu, physical, level) {
            Ok(data) => data,
            Err(error) => {
                self.panel.message = Some(format!("cannot read the texture for its range: {error}"));
                return;
            }
        };
        let channels: Vec<usize> = match self.panel.mapping_for(plan.textures[id.0].format).channel {
            Some(c) => vec![usize::from(c)],
            None => vec![0, 1, 2],
        };
        let values = data.texels.iter().flat_map(|t| channels.iter().map(move |&c| t[c])).filter(|v| v.is_finite());
        let (lo, hi) = values.fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if lo < hi {
            (self.panel.mapping.lo, self.panel.mapping.hi) = (lo, hi);
        }
    }

    /// After the first frame of a reload's pipeline: write → first frame, with its parts, on the terminal and in
    /// the panel (the same figures).
    fn report_latency(&mut self, started: Instant) {
        if !self.ran_this_frame {
            return;
        }
        let Some((written, noticed, built, rebuild)) = self.measure_from.take() else { return };
        let ms = |d: Duration| d.as_secs_f64() * 1e3;
        let latency = crate::live::panel::Latency {
            total_ms: ms(written.elapsed()),
            seen_ms: ms(noticed.saturating_duration_since(written)),
            built_ms: ms(built.saturating_duration_since(noticed)),
            rebuild_ms: ms(rebuild),
            frame_ms: ms(built.elapsed()),
        };
        println!(
            "reload latency: {:.1} ms (file write → first frame with the new pipeline; write → seen {:.1}, \
             seen → built {:.1} of which rebuild {:.1}, built → frame done {:.1}, this frame {:.1}, \
             frames before {:.1})",
            latency.total_ms,
            latency.seen_ms,
            latency.built_ms,
            latency.rebuild_ms,
            latency.frame_ms,
            ms(started.elapsed()),
            self.panel.frame_ms,
        );
        self.panel.latency = Some(latency);
    }

    /// The pixel history of output pixel `at`: one frame of the running pipeline (the panel's edits, this camera,
    /// clock and pointer) with every texture copied out after each pass that writes it.
    fn inspect(&self, at: (u32, u32)) -> Result<String, crate::probe::ProbeError> {
        let executor = self.session.executor();
        let (camera, mouse) = (executor.camera(), self.pointer.value());
        let (time, frame) = self.drawn.map_or((0.0, 0), |d| (d.time, d.frame));
        let size = self.session.plan().output_size;
        let history = crate::probe::pixel_history(&self.gpu, self.session.pipeline(), size, at, |e| {
            e.set_camera(camera);
            e.set_mouse(mouse);
            e.time = time;
            e.frame = frame;
        })?;
        Ok(history.table())
    }

    pub(super) fn apply(&mut self, action: Action) {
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
                self.panel.message = Some(match crate::live::save::save_beside(&self.session) {
                    Ok(path) => format!("wrote {}", path.display()),
                    Err(e) => format!("not saved: {e}"),
                })
            }
            Action::SaveShown(file) => {
                let shown = (self.panel.shown.as_deref(), self.panel.level);
                self.panel.message = Some(match crate::live::save::save_shown(&self.session, &self.gpu, shown, file) {
                    Ok((path, note)) => format!("wrote {} ({note})", path.display()),
                    Err(e) => format!("not saved: {e}"),
                })
            }
            Action::Clock(what) => what.apply(&mut self.clock, Instant::now()),
            Action::ResetCamera => self.session.reset_camera(),
            Action::Screenshot => {
                self.panel.message = Some(match self.screenshot_beside() {
                    Ok(path) => format!("wrote {}", path.display()),
                    Err(e) => format!("no screenshot: {e}"),
                })
            }
            Action::Inspect(x, y) => {
                let table = self.inspect((x, y)).unwrap_or_else(|e| format!("cannot inspect: {e}"));
                self.panel.inspected = Some(((x, y), table));
            }
            Action::Fullscreen => {
                let full = self.window.fullscreen().is_some();
                self.window.set_fullscreen((!full).then_some(winit::window::Fullscreen::Borderless(None)));
            }
        }
    }
}

/// Whether any of egui's shapes reaches into the view (left of `width`): a tooltip or note drawn over the view, or
/// one that was and is gone, needs the view drawn again under it.
fn shapes_over_view(shapes: &[egui::epaint::ClippedShape], width: f32) -> bool {
    shapes.iter().any(|s| {
        let r = s.shape.visual_bounding_rect().intersect(s.clip_rect);
        r.is_positive() && r.min.x < width
    })
}
