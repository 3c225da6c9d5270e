//! The egui side panel: passes (enable, repeat, reorder), uniforms (sliders, colour pickers, vectors, reset), the
//! texture viewer's choice, timings, and the current error. It only reads state and returns [`Action`]s; the app
//! applies them through the reload transaction.

use crate::gpu::FrameTimings;
use crate::gpu::ViewMapping;
use crate::live::session::{LiveSession, PassEdit};
use crate::spec::UniformSpec;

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
}

impl PanelState {
    /// Folds a frame's timings into the smoothed figures (exponential moving average, 10 % per frame).
    pub fn smooth(&mut self, timings: Option<&FrameTimings>, frame_ms: f64) {
        let blend = |old: f64, new: f64| if old == 0.0 { new } else { old * 0.9 + new * 0.1 };
        self.frame_ms = blend(self.frame_ms, frame_ms);
        if let Some(t) = timings {
            let mut next = Vec::new();
            for pass in &t.passes {
                let old = self.pass_ms.iter().find(|(n, _)| n == &pass.name).map_or(0.0, |(_, v)| *v);
                next.push((pass.name.clone(), blend(old, pass.ms)));
            }
            self.pass_ms = next;
        }
    }
}

/// Draws the panel; returns what the user did.
pub fn ui(root: &mut egui::Ui, width: f32, session: &LiveSession, state: &mut PanelState) -> Vec<Action> {
    let mut actions = Vec::new();
    egui::Panel::right("pipewright panel").exact_size(width).resizable(false).show(root, |ui| {
        ui.spacing_mut().slider_width = 180.0;
        if let Some(error) = &session.error {
            error_box(ui, error, session.error_count);
        }
        if let Some(message) = &state.message {
            ui.colored_label(egui::Color32::from_rgb(255, 200, 90), message);
            ui.separator();
        }
        egui::ScrollArea::vertical().id_salt("panel body").show(ui, |ui| {
            passes(ui, session, state, &mut actions);
            ui.separator();
            uniforms(ui, session, &mut actions);
            ui.separator();
            if let Some(file) = viewer(ui, session, state) {
                actions.push(Action::SaveShown(file));
            }
            ui.separator();
            ui.heading("Timing");
            ui.label(format!("frame {:.1} ms", state.frame_ms));
            for (name, ms) in &state.pass_ms {
                ui.label(format!("{name:<14} {ms:8.2} ms"));
            }
            if let Some(reload) = &session.last_reload {
                let status = if reload.ok { "ok" } else { "failed" };
                ui.label(format!("last reload: {status}, {:.0} ms", reload.latency.as_secs_f64() * 1e3));
            }
            ui.separator();
            if ui.button("Save order and values beside the file").clicked() {
                actions.push(Action::SaveBeside);
            }
        });
    });
    actions
}

/// Most of the panel's height the error may take; the passes stay in view below it.
pub const ERROR_SHARE: f32 = 0.4;

/// The current error: monospace and never re-wrapped (codespan's `^` markers stay under their columns), in its own
/// scrolling box of bounded height.
fn error_box(ui: &mut egui::Ui, error: &str, count: usize) {
    let title = match count {
        0 | 1 => "Reload failed — showing the last good pipeline".to_owned(),
        n => format!("Reload failed ({n} errors) — showing the last good pipeline"),
    };
    ui.colored_label(egui::Color32::from_rgb(255, 110, 110), title);
    let height = ui.available_height() * ERROR_SHARE;
    egui::ScrollArea::both().id_salt("error").max_height(height).auto_shrink([false, true]).show(ui, |ui| {
        ui.add(egui::Label::new(egui::RichText::new(error).monospace().size(10.0)).extend());
    });
    ui.separator();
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
            let mut slider = egui::Slider::new(value, range);
            if let Some(step) = step {
                slider = slider.step_by(f64::from(*step));
            }
            ui.add(slider).changed()
        }
        UniformSpec::I32 { value, min, max } => {
            ui.add(egui::Slider::new(value, min.unwrap_or(-100)..=max.unwrap_or(100))).changed()
        }
        UniformSpec::U32 { value, min, max } => {
            ui.add(egui::Slider::new(value, min.unwrap_or(0)..=max.unwrap_or(100))).changed()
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
        for texture in &plan.textures {
            // The viewer reads float data; depth and integer textures are read back with `render --texture`.
            let viewable = texture.last.is_some() && !texture.format.is_depth() && !texture.format.is_uint();
            if viewable && ui.selectable_label(state.shown.as_deref() == Some(&texture.name), &texture.name).clicked() {
                state.shown = Some(texture.name.clone());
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
