//! The panel's edits as a layer over the pipeline file: pass order, enabled flags, repeat counts and uniform
//! values, by name. A reload re-reads the file and lays the edits over it again; an edit is dropped only when the
//! reload changed that same thing in the file (the file then wins), so a shader save does not undo a reorder.

use std::collections::BTreeMap;

use crate::spec::{PassSpec, PipelineSpec, UniformSpec};

/// Edits made in the panel, relative to the file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    /// Pass names in the panel's order, when it differs from the file's.
    pub order: Option<Vec<String>>,
    /// Enabled flags the panel set, by pass name.
    pub enabled: BTreeMap<String, bool>,
    /// Repeat counts the panel set, by pass name.
    pub repeat: BTreeMap<String, u32>,
    /// Uniform values the panel set, by name.
    pub uniforms: BTreeMap<String, UniformSpec>,
}

pub use crate::spec::edit::components;

/// Whether two uniforms have the same type and value (ranges may differ).
pub fn same_value(a: &UniformSpec, b: &UniformSpec) -> bool {
    std::mem::discriminant(a) == std::mem::discriminant(b) && components(a) == components(b)
}

fn names(passes: &[PassSpec]) -> Vec<String> {
    passes.iter().map(|p| p.common.name.clone()).collect()
}

fn pass<'a>(spec: &'a PipelineSpec, name: &str) -> Option<&'a PassSpec> {
    spec.passes.iter().find(|p| p.common.name == name)
}

impl Overlay {
    /// Whether there is no edit.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// After the file changed from `old` to `new`: drops every edit of something the file itself changed.
    /// Returns the uniforms whose edits were dropped.
    pub fn reconcile(&mut self, old: &PipelineSpec, new: &PipelineSpec) -> Vec<String> {
        if names(&old.passes) != names(&new.passes) {
            self.order = None;
        }
        self.enabled.retain(|name, _| match (pass(old, name), pass(new, name)) {
            (Some(a), Some(b)) => a.common.enabled == b.common.enabled,
            _ => false,
        });
        self.repeat.retain(|name, _| match (pass(old, name), pass(new, name)) {
            (Some(a), Some(b)) => a.common.repeat == b.common.repeat,
            _ => false,
        });
        let mut dropped = Vec::new();
        self.uniforms.retain(|name, value| {
            let keep = match (old.uniforms.get(name), new.uniforms.get(name)) {
                (Some(a), Some(b)) => same_value(a, b) && std::mem::discriminant(b) == std::mem::discriminant(value),
                _ => false,
            };
            if !keep {
                dropped.push(name.clone());
            }
            keep
        });
        dropped
    }

    /// `file` with the edits laid over it.
    pub fn apply(&self, file: &PipelineSpec) -> PipelineSpec {
        let mut spec = file.clone();
        if let Some(order) = &self.order {
            let mut passes = Vec::with_capacity(spec.passes.len());
            for name in order {
                if let Some(at) = spec.passes.iter().position(|p| &p.common.name == name) {
                    passes.push(spec.passes.remove(at));
                }
            }
            passes.append(&mut spec.passes);
            spec.passes = passes;
        }
        for pass in &mut spec.passes {
            if let Some(enabled) = self.enabled.get(&pass.common.name) {
                pass.common.enabled = *enabled;
            }
            if let Some(repeat) = self.repeat.get(&pass.common.name) {
                pass.common.repeat = *repeat;
            }
        }
        for (name, value) in &self.uniforms {
            if let Some(spec) = spec.uniforms.get_mut(name)
                && std::mem::discriminant(spec) == std::mem::discriminant(value)
            {
                *spec = value.clone();
            }
        }
        spec
    }

    /// Records the pass chain the panel now shows (`passes`, after an edit) against the file's.
    pub fn record_passes(&mut self, file: &PipelineSpec, passes: &[PassSpec]) {
        let order = names(passes);
        self.order = (order != names(&file.passes)).then_some(order);
        for pass in passes {
            let name = &pass.common.name;
            let Some(original) = self::pass(file, name) else { continue };
            if pass.common.enabled == original.common.enabled {
                self.enabled.remove(name);
            } else {
                self.enabled.insert(name.clone(), pass.common.enabled);
            }
            if pass.common.repeat == original.common.repeat {
                self.repeat.remove(name);
            } else {
                self.repeat.insert(name.clone(), pass.common.repeat);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> PipelineSpec {
        crate::spec::parse_document::<PipelineSpec>(0, std::path::Path::new("p.ron"), text).expect("parses").value
    }

    const FILE: &str = r#"(
        uniforms: { "k": F32(value: 0.5), "j": F32(value: 1.0) },
        passes: [
            Fullscreen(name: "a", shader: "a.wgsl", writes: ["x"]),
            Fullscreen(name: "b", shader: "b.wgsl", writes: ["y"]),
        ],
        output: "y",
    )"#;

    #[test]
    fn edits_survive_a_file_change_elsewhere_and_yield_to_a_change_of_the_same_thing() {
        let old = spec(FILE);
        let mut overlay = Overlay::default();
        let mut passes = old.passes.clone();
        passes.swap(0, 1);
        passes[0].common.repeat = 3;
        overlay.record_passes(&old, &passes);
        overlay.uniforms.insert("k".into(), UniformSpec::F32 { value: 0.25, min: None, max: None, step: None });
        overlay.uniforms.insert("j".into(), UniformSpec::F32 { value: 2.0, min: None, max: None, step: None });

        // The file changes `j` and `a`'s shader: the order, the repeat and `k` stay; `j` goes to the file's.
        let new = spec(&FILE.replace("\"j\": F32(value: 1.0)", "\"j\": F32(value: 3.0)").replace("a.wgsl", "c.wgsl"));
        assert_eq!(overlay.reconcile(&old, &new), ["j"]);
        let applied = overlay.apply(&new);
        assert_eq!(names(&applied.passes), ["b", "a"]);
        assert_eq!(applied.passes[0].common.repeat, 3);
        assert!(matches!(applied.uniforms["k"], UniformSpec::F32 { value: 0.25, .. }));
        assert!(matches!(applied.uniforms["j"], UniformSpec::F32 { value: 3.0, .. }));

        // The file reorders its passes itself: the panel's order yields.
        let swapped = spec(
            &FILE.replace(
                "Fullscreen(name: \"a\", shader: \"a.wgsl\", writes: [\"x\"]),\n            Fullscreen(name: \"b\", shader: \"b.wgsl\", writes: [\"y\"]),",
                "Fullscreen(name: \"b\", shader: \"b.wgsl\", writes: [\"y\"]),\n            Fullscreen(name: \"a\", shader: \"a.wgsl\", writes: [\"x\"]),",
            ),
        );
        assert_eq!(names(&swapped.passes), ["b", "a"], "the test's own edit worked");
        overlay.reconcile(&new, &swapped);
        assert_eq!(overlay.order, None);
        assert_eq!(overlay.repeat.get("b"), Some(&3), "a reorder in the file keeps the repeat edit");
    }
}
