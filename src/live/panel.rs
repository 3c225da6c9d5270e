//! The egui side panel: passes (enable, repeat, reorder), uniforms (sliders, colour pickers, vectors, reset), the
//! texture viewer's choice, timings, and the current error. It only reads state and returns [`Action`]s; the app
//! applies them through the reload transaction.

use std::collections::VecDeque;

use crate::gpu::FrameTimings;
use crate::gpu::ViewMapping;
use crate::live::clock::{Clock, ClockAction};
use crate::live::session::{LiveSession, PassEdit};
use crate::spec::Format;
use crate::spec::UniformSpec;

/// What the panel shows besides its own state: the session, the clock, the clock's `(time, frame)` of the last run.
pub struct View<'a> {
    /// The running session.
    pub session: &'a LiveSession,
    /// The window's clock.
    pub clock: &'a Clock,
    /// `time` and `frame` of the last pipeline run.
    pub drawn: Option<(f32, u32)>,
}

/// Write → first frame of a reload, with its parts (ms); the terminal prints the same figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Latency {
    /// File write (or the watcher's first event) → the first frame with the new pipeline done.
    pub total_ms: f64,
    /// Write → the watcher saw it.
    pub seen_ms: f64,
    /// Seen → built (settle, load, compile, build).
    pub built_ms: f64,
    /// Of which loading, compiling and building.
    pub rebuild_ms: f64,
    /// Built → first frame done.
    pub frame_ms: f64,
}

/// How many frame times the graph keeps.
pub const FRAME_HISTORY: usize = 120;

/// What the user asked for this frame.
#[derive(Clone, Debug)]
pub enum Action {
    /// Change the pass chain.
    Edit(PassEdit),
    /// Change a uniform.
    SetUniform(String, UniformSpec),
    /// Back to the file's value.
    ResetUniform(String),
    /// Write the panel's pass order and uniform values to a new file beside the pipeline file.
    SaveBeside,
    /// Write the shown texture (and level) as EXR or NPY beside the pipeline file, under the first free name.
    SaveShown(crate::output::TextureFile),
    /// Pause, step or reset the clock.
    Clock(ClockAction),
    /// The camera back to the scene file's.
    ResetCamera,
    /// Save the window beside the pipeline file under a new name.
    Screenshot,
    /// Fullscreen on or off.
    Fullscreen,
    /// The pixel history of this output pixel.
    Inspect(u32, u32),
}

/// Panel state that lives across frames.
#[derive(Clone, Debug, Default)]
pub struct PanelState {
    /// Texture shown in the main view (`None`: the output).
    pub shown: Option<String>,
    /// Its channel and range.
    pub mapping: ViewMapping,
    /// The mip level shown (clamped to the texture's last level).
    pub level: u32,
    /// Smoothed per-pass GPU times (ms), by pass name.
    pub pass_ms: Vec<(String, f64)>,
    /// Smoothed frame time (ms), CPU wall clock.
    pub frame_ms: f64,
    /// The last refusal or note from an action.
    pub message: Option<String>,
    /// The last reload's write → first frame.
    pub latency: Option<Latency>,
    /// The last [`FRAME_HISTORY`] frame times (ms) of frames that ran the pipeline, oldest first.
    pub history: VecDeque<f32>,
    /// The viewer's range is to be set from the shown texture's values once it is drawn.
    pub auto_range: bool,
    /// The pixel inspector: the pixel and its history table (or why there is none).
    pub inspected: Option<((u32, u32), String)>,
}

impl PanelState {
    /// Folds a frame's timings into the smoothed figures (exponential moving average, 10 % per frame).
    pub fn smooth(&mut self, timings: Option<&FrameTimings>, frame_ms: f64) {
        let blend = |old: f64, new: f64| if old == 0.0 { new } else { old * 0.9 + new * 0.1 };
        self.frame_ms = blend(self.frame_ms, frame_ms);
        if self.history.len() == FRAME_HISTORY {
            self.history.pop_front();
        }
        self.history.push_back(frame_ms as f32);
        if let Some(t) = timings {
            let mut next = Vec::new();
            for pass in &t.passes {
                let old = self.pass_ms.iter().find(|(n, _)| n == &pass.name).map_or(0.0, |(_, v)| *v);
                next.push((pass.name.clone(), blend(old, pass.ms)));
            }
            self.pass_ms = next;
        }
    }

    /// The viewer's mapping for a texture of `format`: a one-channel texture in "rgb" shows its channel as grey.
    pub fn mapping_for(&self, format: Format) -> ViewMapping {
        let mut mapping = self.mapping;
        if mapping.channel.is_none() && format.channels() == 1 {
            mapping.channel = Some(0);
        }
        mapping
    }
}

/// Draws the panel; returns what the user did.
pub fn ui(root: &mut egui::Ui, width: f32, view: &View, state: &mut PanelState) -> Vec<Action> {
    let session = view.session;
    let mut actions = Vec::new();
    egui::Panel::right("pipewright panel").exact_size(width).resizable(false).show(root, |ui| {
        ui.spacing_mut().slider_width = 180.0;
        // The body starts at the top and the error and notes sit below it, so neither moves a widget of the body.
        let status = status_height(ui.available_height(), session.error.is_some(), state.message.is_some());
        let body = (ui.available_height() - status).max(0.0);
        egui::ScrollArea::vertical().id_salt("panel body").max_height(body).auto_shrink([false, false]).show(
            ui,
            |ui| {
                clock(ui, view, &mut actions);
                ui.separator();
                passes(ui, session, state, &mut actions);
                ui.separator();
                uniforms(ui, session, &mut actions);
                ui.separator();
                if let Some(file) = viewer(ui, session, state) {
                    actions.push(Action::SaveShown(file));
                }
                ui.separator();
                inspector(ui, state, &mut actions);
                ui.separator();
                timing(ui, session, state);
                ui.separator();
                if ui.button("Save order and values beside the file").clicked() {
                    actions.push(Action::SaveBeside);
                }
                ui.separator();
                shortcuts(ui, &mut actions);
            },
        );
        if let Some(error) = &session.error {
            ui.separator();
            error_box(ui, error, session.error_count);
        }
        if let Some(message) = &state.message {
            ui.separator();
            ui.add(egui::Label::new(egui::RichText::new(message).color(egui::Color32::from_rgb(255, 200, 90))).wrap());
        }
    });
    actions
}

/// Height kept below the body for the error and the last note.
fn status_height(available: f32, error: bool, message: bool) -> f32 {
    let error = if error { available * ERROR_SHARE } else { 0.0 };
    let message = if message { 48.0 } else { 0.0 };
    error + message
}

/// The clock: `time` and `frame` of the last run, pause / step / reset.
fn clock(ui: &mut egui::Ui, view: &View, actions: &mut Vec<Action>) {
    let (time, frame) = view.drawn.unwrap_or((0.0, 0));
    let state = if view.clock.paused() { "paused" } else { "running" };
    ui.label(egui::RichText::new(format!("time {time:.3} s  frame {frame}  ({state})")).monospace());
    ui.horizontal(|ui| {
        let label = if view.clock.paused() { "resume" } else { "pause" };
        for (text, action) in
            [(label, ClockAction::TogglePause), ("step", ClockAction::Step), ("reset", ClockAction::Reset)]
        {
            if ui.button(text).clicked() {
                actions.push(Action::Clock(action));
            }
        }
    });
}

/// Frame and pass times, a graph of the last frames, the last reload's latency with its parts.
fn timing(ui: &mut egui::Ui, session: &LiveSession, state: &PanelState) {
    ui.heading("Timing");
    ui.label(format!("frame {:.1} ms", state.frame_ms));
    frame_graph(ui, &state.history);
    for (name, ms) in &state.pass_ms {
        ui.label(format!("{name:<14} {ms:8.2} ms"));
    }
    if let Some(reload) = &session.last_reload {
        let status = if reload.ok { "ok" } else { "failed" };
        match (&state.latency, reload.ok) {
            (Some(l), true) => ui.label(format!(
                "last reload: ok, {:.0} ms write → frame (seen {:.0}, built {:.0} of which rebuild {:.0}, frame {:.0})",
                l.total_ms, l.seen_ms, l.built_ms, l.rebuild_ms, l.frame_ms
            )),
            _ => ui.label(format!("last reload: {status}, {:.0} ms to rebuild", reload.rebuild.as_secs_f64() * 1e3)),
        };
    }
}

/// The frame times of the last [`FRAME_HISTORY`] runs as bars, scaled to the largest.
fn frame_graph(ui: &mut egui::Ui, history: &VecDeque<f32>) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(ui.available_width(), 40.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, egui::Color32::from_gray(24));
    let top = history.iter().copied().fold(1.0f32, f32::max);
    let bar = rect.width() / FRAME_HISTORY as f32;
    for (i, ms) in history.iter().enumerate() {
        let x = rect.left() + i as f32 * bar;
        let h = rect.height() * (ms / top).clamp(0.0, 1.0);
        let bar_rect = egui::Rect::from_min_max(egui::pos2(x, rect.bottom() - h), egui::pos2(x + bar, rect.bottom()));
        painter.rect_filled(bar_rect, 0.0, egui::Color32::from_rgb(90, 170, 255));
    }
    painter.text(
        rect.right_top(),
        egui::Align2::RIGHT_TOP,
        format!("{top:.0} ms"),
        egui::FontId::monospace(9.0),
        egui::Color32::GRAY,
    );
}

/// The pixel inspector: Shift + click a pixel of the view; every texture after every pass that wrote it.
fn inspector(ui: &mut egui::Ui, state: &PanelState, actions: &mut Vec<Action>) {
    ui.heading("Pixel");
    match &state.inspected {
        None => ui.label("Shift + click a pixel of the view: every texture after every pass that wrote it"),
        Some(((x, y), table)) => {
            if ui.button("inspect again").clicked() {
                actions.push(Action::Inspect(*x, *y));
            }
            egui::ScrollArea::horizontal()
                .id_salt("pixel history")
                .show(ui, |ui| ui.add(egui::Label::new(egui::RichText::new(table).monospace().size(10.0)).extend()))
                .inner
        }
    };
}

/// The keyboard shortcuts, each also a button.
fn shortcuts(ui: &mut egui::Ui, actions: &mut Vec<Action>) {
    ui.heading("Keys");
    for (keys, shortcut, what) in crate::live::keys::SHORTCUTS {
        ui.label(egui::RichText::new(format!("{keys:<10} {what}")).monospace().size(11.0));
        let _ = shortcut;
    }
    for (pointer, what) in crate::live::keys::POINTER {
        ui.label(egui::RichText::new(format!("{pointer:<10} {what}")).monospace().size(11.0));
    }
    ui.horizontal(|ui| {
        if ui.button("reset camera").clicked() {
            actions.push(Action::ResetCamera);
        }
        if ui.button("screenshot").clicked() {
            actions.push(Action::Screenshot);
        }
    });
}

/// Most of the panel's height the error may take; the passes stay in view below it.
pub const ERROR_SHARE: f32 = 0.4;

/// The current error: monospace, lines longer than the panel wrapped (nothing is clipped), in its own scrolling
/// box below the panel's body.
fn error_box(ui: &mut egui::Ui, error: &str, count: usize) {
    let title = match count {
        0 | 1 => "Reload failed — showing the last good pipeline".to_owned(),
        n => format!("Reload failed ({n} errors) — showing the last good pipeline"),
    };
    ui.colored_label(egui::Color32::from_rgb(255, 110, 110), title);
    egui::ScrollArea::vertical().id_salt("error").auto_shrink([false, false]).show(ui, |ui| {
        ui.add(egui::Label::new(egui::RichText::new(error).monospace().size(10.0)).wrap());
    });
}

fn passes(ui: &mut egui::Ui, session: &LiveSession, state: &mut PanelState, actions: &mut Vec<Action>) {
    ui.heading("Passes");
    let passes = &session.pipeline().loaded.doc.value.passes;
    let count = passes.len();
    let culled: Vec<&str> = session.plan().culled.iter().map(|c| c.name.as_str()).collect();
    for (index, pass) in passes.iter().enumerate() {
        ui.horizontal(|ui| {
            let mut enabled = pass.common.enabled;
            if ui.checkbox(&mut enabled, "").changed() {
                actions.push(Action::Edit(PassEdit::SetEnabled { index, enabled }));
            }
            let name = if culled.contains(&pass.common.name.as_str()) && pass.common.enabled {
                format!("{} (culled)", pass.common.name)
            } else {
                pass.common.name.clone()
            };
            ui.label(name);
            if ui.add_enabled(index > 0, egui::Button::new("up")).clicked() {
                actions.push(Action::Edit(PassEdit::Move { from: index, to: index - 1 }));
            }
            if ui.add_enabled(index + 1 < count, egui::Button::new("down")).clicked() {
                actions.push(Action::Edit(PassEdit::Move { from: index, to: index + 1 }));
            }
            let mut repeat = pass.common.repeat;
            let response =
                ui.add(egui::DragValue::new(&mut repeat).range(1..=crate::graph::compile::MAX_REPEAT).prefix("×"));
            if response.changed() {
                actions.push(Action::Edit(PassEdit::SetRepeat { index, repeat }));
            }
        });
    }
    let _ = state;
}

fn uniforms(ui: &mut egui::Ui, session: &LiveSession, actions: &mut Vec<Action>) {
    ui.heading("Uniforms");
    let plan = session.plan();
    let values = session.executor().uniform_values();
    let edited_names = &session.overlay().uniforms;
    for (uniform, value) in plan.uniforms.iter().zip(values) {
        // The full name on its own row (a mark when the panel changed it), the widget beneath.
        ui.horizontal(|ui| {
            if ui.small_button("reset").on_hover_text("back to the file's value").clicked() {
                actions.push(Action::ResetUniform(uniform.name.clone()));
            }
            let mark = if edited_names.contains_key(&uniform.name) { " •" } else { "" };
            ui.label(egui::RichText::new(format!("{}{mark}", uniform.name)).monospace()).on_hover_text(format!(
                "{} ({})",
                uniform.name,
                if uniform.used { "read by a pass" } else { "unused" }
            ));
        });
        let mut edited = value.clone();
        let changed = ui.horizontal(|ui| widget(ui, &mut edited)).inner;
        if changed {
            actions.push(Action::SetUniform(uniform.name.clone(), edited));
        }
    }
}

/// The widget for one uniform value; returns whether the user changed it.
fn widget(ui: &mut egui::Ui, edited: &mut UniformSpec) -> bool {
    match edited {
        UniformSpec::F32 { value, min, max, step } => {
            let range = min.unwrap_or(0.0)..=max.unwrap_or(value.abs().max(1.0) * 4.0);
            // `Edits`: the file's value is shown as it is, not clamped or put on the step grid until the user moves it.
            let mut slider = egui::Slider::new(value, range).clamping(egui::SliderClamping::Edits);
            if let Some(step) = step {
                slider = slider.step_by(f64::from(*step));
            }
            ui.add(slider).changed()
        }
        UniformSpec::I32 { value, min, max } => {
            let range = min.unwrap_or(-100)..=max.unwrap_or(100);
            ui.add(egui::Slider::new(value, range).clamping(egui::SliderClamping::Edits)).changed()
        }
        UniformSpec::U32 { value, min, max } => {
            let range = min.unwrap_or(0)..=max.unwrap_or(100);
            ui.add(egui::Slider::new(value, range).clamping(egui::SliderClamping::Edits)).changed()
        }
        UniformSpec::Bool { value } => ui.checkbox(value, "").changed(),
        UniformSpec::Color { value } => ui.color_edit_button_rgba_unmultiplied(value).changed(),
        UniformSpec::Vec2 { value } => vector(ui, value),
        UniformSpec::Vec3 { value } => vector(ui, value),
        UniformSpec::Vec4 { value } => vector(ui, value),
    }
}

fn vector<const N: usize>(ui: &mut egui::Ui, value: &mut [f32; N]) -> bool {
    let mut changed = false;
    for component in value.iter_mut() {
        changed |= ui.add(egui::DragValue::new(component).speed(0.01)).changed();
    }
    changed
}

/// The texture viewer's controls; a file type when a save button was pressed.
fn viewer(ui: &mut egui::Ui, session: &LiveSession, state: &mut PanelState) -> Option<crate::output::TextureFile> {
    ui.heading("View");
    let plan = session.plan();
    let output_name = plan.textures[plan.output.0.0].name.clone();
    let current = state.shown.clone().unwrap_or_else(|| format!("{output_name} (output)"));
    egui::ComboBox::from_label("texture").selected_text(current).show_ui(ui, |ui| {
        if ui.selectable_label(state.shown.is_none(), format!("{output_name} (output)")).clicked() {
            state.shown = None;
            state.mapping = ViewMapping::default();
        }
        for texture in plan.textures.iter().filter(|t| t.name != output_name) {
            // The viewer reads float data; depth and integer textures are read back with `render --texture`.
            let viewable = texture.last.is_some() && !texture.format.is_depth() && !texture.format.is_uint();
            if viewable && ui.selectable_label(state.shown.as_deref() == Some(&texture.name), &texture.name).clicked() {
                state.shown = Some(texture.name.clone());
                // A float texture's values are rarely 0..1 (view depth is distance): its own range to start with.
                state.auto_range = is_float(texture.format);
            }
        }
    });
    ui.horizontal(|ui| {
        let mut channel = state.mapping.channel.map_or(4, usize::from);
        for (index, label) in ["r", "g", "b", "a", "rgb"].iter().enumerate() {
            if ui.selectable_value(&mut channel, index, *label).changed() {
                state.mapping.channel = (channel < 4).then_some(channel as u8);
            }
        }
    });
    ui.horizontal(|ui| {
        ui.label("range");
        ui.add(egui::DragValue::new(&mut state.mapping.lo).speed(0.01));
        ui.add(egui::DragValue::new(&mut state.mapping.hi).speed(0.01));
        if ui.button("auto").on_hover_text("the shown texture's smallest and largest value").clicked() {
            state.auto_range = true;
        }
    });
    let levels = state
        .shown
        .as_deref()
        .and_then(|name| plan.texture_by_name(name))
        .map_or(1, |id| plan.textures[id.0].mip_levels);
    if levels > 1 {
        state.level = state.level.min(levels - 1);
        ui.add(egui::Slider::new(&mut state.level, 0..=levels - 1).text("mip level"));
    }
    let mut saved = None;
    ui.horizontal(|ui| {
        ui.label("save shown");
        for (label, file) in [("EXR", crate::output::TextureFile::Exr), ("NPY", crate::output::TextureFile::Npy)] {
            if ui.button(label).clicked() {
                saved = Some(file);
            }
        }
    });
    saved
}

/// Whether a format stores floats (its values need not lie in 0..1).
pub fn is_float(format: Format) -> bool {
    use Format::*;
    matches!(
        format,
        R16Float | Rg16Float | Rgba16Float | R32Float | Rg32Float | Rgba32Float | Rg11b10Ufloat | Rgb9e5Ufloat
    )
}
