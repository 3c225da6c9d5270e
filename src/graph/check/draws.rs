//! What a pass draws and from where: a pass's `camera` names one of the scene's `cameras`, a scene pass's `objects`
//! names scene objects (by their `name`), each a located error with the closest name when unknown; and instancing
//! against the shader: `@builtin(instance_index)` in a pass that draws one copy of every object it draws is a
//! warning (it is always 0), and so is an instanced object drawn by a shader that reads neither `instance` nor
//! `instance_index` (every copy lands in the same place).

use super::pass::PassAt;
use crate::graph::builtins::Attribute;
use crate::graph::compiler::Compiler;
use crate::graph::error::Warning;
use crate::shader::Shader;
use crate::spec::{PassKind, SceneSource, SpecPath};

/// What a pass draws with: the index of its camera among the scene's named cameras (name order) and, for a scene
/// pass that names some, the scene-file indices of the objects it draws.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(in crate::graph) struct PassView {
    /// Index into the scene's `cameras` in name order; `None`: the scene's `camera`.
    pub(in crate::graph) camera: Option<usize>,
    /// Scene-file object indices; `None`: every object.
    pub(in crate::graph) objects: Option<Vec<usize>>,
}

impl Compiler<'_> {
    /// The pass's camera and object subset, resolved against the scene.
    pub(super) fn check_view(&mut self, at: &PassAt) -> PassView {
        let scene = self.pipeline.scene.as_ref();
        let mut view = PassView::default();
        if let Some(name) = &at.spec.common.camera {
            let span = self.span(&at.base.field("camera"));
            let names: Vec<&str> = scene.map_or(Vec::new(), |s| s.spec.cameras.keys().map(String::as_str).collect());
            match names.iter().position(|n| n == name) {
                Some(index) => view.camera = Some(index),
                None if scene.is_none() => self.invalid(span, "a pass with a `camera` needs a scene", "here", None),
                None => {
                    let declared = scene.filter(|s| !s.spec.cameras.is_empty());
                    let context =
                        declared.map(|s| (s.span(&SpecPath::root().field("cameras")), "the scene's cameras".into()));
                    self.unknown("camera", name, span, names.iter().copied(), context);
                }
            }
        }
        if let (PassKind::Scene { objects: Some(names), .. }, Some(scene)) = (&at.spec.kind, scene) {
            let named: Vec<&str> = scene.spec.objects.iter().map(|o| o.name.as_deref().unwrap_or("")).collect();
            let mut indices = Vec::with_capacity(names.len());
            for (i, name) in names.iter().enumerate() {
                match named.iter().position(|n| n == name) {
                    Some(index) => indices.push(index),
                    None => {
                        let span = self.span(&at.base.field("objects").index(i));
                        let candidates = named.iter().copied().filter(|n| !n.is_empty());
                        self.unknown("scene object", name, span, candidates, None);
                    }
                }
            }
            view.objects = Some(indices);
        }
        view
    }

    /// The instancing warnings of a scene pass that draws the objects of `view`.
    pub(super) fn check_instancing(
        &mut self,
        at: &PassAt,
        shader: &Shader,
        attributes: &[(u32, Attribute)],
        view: &PassView,
    ) {
        let Some(scene) = self.pipeline.scene.as_ref() else { return };
        let drawn = drawn_objects(scene, view);
        let instanced = drawn.iter().copied().find(|&o| scene.spec.objects[o].instances.is_some());
        let reads_index = shader.interface.instance_index.clone();
        let reads_instance = attributes.iter().any(|(_, a)| *a == Attribute::Instance);
        match (instanced, reads_index) {
            (None, Some(span)) => self.warnings.push(Warning {
                message: format!(
                    "pass `{}` draws one copy of each object (none has `instances`): `instance_index` is always 0",
                    at.name()
                ),
                at: Some(shader.span(span)),
            }),
            (Some(o), None) if !reads_instance => {
                let name = scene.spec.objects[o].name.clone().unwrap_or_else(|| format!("object{o}"));
                self.warnings.push(Warning {
                    message: format!(
                        "object `{name}` has `instances`, but the shader of pass `{}` reads neither the vertex input \
                         `instance` nor `instance_index`: every copy is drawn in the same place",
                        at.name()
                    ),
                    at: Some(scene.span(&SpecPath::root().field("objects").index(o).field("instances"))),
                });
            }
            _ => {}
        }
    }
}

/// The scene-file indices of the objects a pass with `view` draws.
fn drawn_objects(scene: &SceneSource, view: &PassView) -> Vec<usize> {
    match &view.objects {
        Some(indices) => indices.clone(),
        None => (0..scene.spec.objects.len()).collect(),
    }
}
