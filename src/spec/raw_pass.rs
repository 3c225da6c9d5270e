//! The RON shape of a pass. serde cannot combine `flatten` with `deny_unknown_fields`, so each variant spells out
//! the shared fields and `From` folds them into [`PassSpec`].

use std::collections::BTreeMap;

use serde::Deserialize;

use super::channels::ChannelSpec;
use super::types::{Blend, Cull, Dispatch, Layer, Load, Mip, PassCommon, PassKind, PassSpec, PassValue, TargetState};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) enum RawPass {
    Scene {
        name: String,
        shader: String,
        #[serde(default)]
        reads: Vec<String>,
        #[serde(default)]
        writes: Vec<String>,
        #[serde(default)]
        bind: BTreeMap<String, String>,
        #[serde(default = "one")]
        repeat: u32,
        #[serde(default = "yes")]
        enabled: bool,
        #[serde(default)]
        set: BTreeMap<String, PassValue>,
        #[serde(default)]
        mip: Mip,
        #[serde(default)]
        layer: Option<Layer>,
        #[serde(default)]
        blend: Blend,
        #[serde(default)]
        load: Option<Load>,
        #[serde(default)]
        targets: BTreeMap<String, TargetState>,
        #[serde(default)]
        depth: Option<String>,
        #[serde(default)]
        clear: [f64; 4],
        #[serde(default)]
        cull: Cull,
        #[serde(default)]
        objects: Option<Vec<String>>,
        #[serde(default)]
        camera: Option<String>,
    },
    Fullscreen {
        name: String,
        shader: String,
        #[serde(default)]
        reads: Vec<String>,
        #[serde(default)]
        writes: Vec<String>,
        #[serde(default)]
        bind: BTreeMap<String, String>,
        #[serde(default = "one")]
        repeat: u32,
        #[serde(default = "yes")]
        enabled: bool,
        #[serde(default)]
        set: BTreeMap<String, PassValue>,
        #[serde(default)]
        mip: Mip,
        #[serde(default)]
        layer: Option<Layer>,
        #[serde(default)]
        blend: Blend,
        #[serde(default)]
        load: Option<Load>,
        #[serde(default)]
        targets: BTreeMap<String, TargetState>,
        #[serde(default)]
        camera: Option<String>,
    },
    Compute {
        name: String,
        shader: String,
        #[serde(default)]
        reads: Vec<String>,
        #[serde(default)]
        writes: Vec<String>,
        #[serde(default)]
        bind: BTreeMap<String, String>,
        #[serde(default = "one")]
        repeat: u32,
        #[serde(default = "yes")]
        enabled: bool,
        #[serde(default)]
        set: BTreeMap<String, PassValue>,
        #[serde(default)]
        mip: Mip,
        dispatch: Dispatch,
        #[serde(default)]
        camera: Option<String>,
    },
    /// A Shadertoy shader as pasted (`mainImage`): a Fullscreen pass whose channels bind `iChannel0` … `iChannel3`.
    Shadertoy {
        name: String,
        shader: String,
        writes: Vec<String>,
        #[serde(default)]
        channels: Vec<Option<ChannelSpec>>,
        #[serde(default)]
        buffer: bool,
        #[serde(default = "yes")]
        enabled: bool,
    },
}

impl<'de> Deserialize<'de> for PassSpec {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        RawPass::deserialize(deserializer).map(PassSpec::from)
    }
}

impl From<RawPass> for PassSpec {
    fn from(raw: RawPass) -> Self {
        match raw {
            RawPass::Shadertoy { name, shader, writes, channels, buffer, enabled } => {
                shadertoy(name, shader, writes, &channels, buffer, enabled)
            }
            RawPass::Scene {
                name,
                shader,
                reads,
                writes,
                bind,
                repeat,
                enabled,
                set,
                mip,
                layer,
                blend,
                load,
                targets,
                depth,
                clear,
                cull,
                objects,
                camera,
            } => PassSpec {
                common: PassCommon {
                    name,
                    shader,
                    reads,
                    writes,
                    bind,
                    repeat,
                    enabled,
                    set,
                    blend,
                    load,
                    targets,
                    mip,
                    camera,
                    layer,
                },
                kind: PassKind::Scene { depth, clear, cull, objects },
            },
            RawPass::Fullscreen {
                name,
                shader,
                reads,
                writes,
                bind,
                repeat,
                enabled,
                set,
                mip,
                layer,
                blend,
                load,
                targets,
                camera,
            } => PassSpec {
                common: PassCommon {
                    name,
                    shader,
                    reads,
                    writes,
                    bind,
                    repeat,
                    enabled,
                    set,
                    blend,
                    load,
                    targets,
                    mip,
                    camera,
                    layer,
                },
                kind: PassKind::Fullscreen,
            },
            RawPass::Compute { name, shader, reads, writes, bind, repeat, enabled, set, mip, dispatch, camera } => {
                PassSpec {
                    common: PassCommon {
                        name,
                        shader,
                        reads,
                        writes,
                        bind,
                        repeat,
                        enabled,
                        set,
                        blend: Blend::Replace,
                        load: None,
                        targets: BTreeMap::new(),
                        mip,
                        camera,
                        layer: None,
                    },
                    kind: PassKind::Compute { dispatch },
                }
            }
        }
    }
}

/// A `Shadertoy(..)` pass: a Fullscreen pass whose reads and binds are the wrapper's channel globals; `buffer` is
/// its Buffer/Image switch.
fn shadertoy(
    name: String,
    shader: String,
    writes: Vec<String>,
    channels: &[Option<ChannelSpec>],
    buffer: bool,
    enabled: bool,
) -> PassSpec {
    // The wrapper's channel globals bound; `buffer` is its Buffer/Image switch.
    let (reads, bind) = super::channels::bindings(channels);
    let set = BTreeMap::from([(super::channels::BUFFER_MEMBER.to_owned(), PassValue::Bool(buffer))]);
    let (blend, load, targets, mip) = (Blend::Replace, None, BTreeMap::new(), Mip::Base);
    let common = PassCommon {
        name,
        shader,
        reads,
        writes,
        bind,
        repeat: 1,
        enabled,
        set,
        blend,
        load,
        targets,
        mip,
        camera: None,
        layer: None,
    };
    PassSpec { common, kind: PassKind::Fullscreen }
}

fn one() -> u32 {
    1
}

fn yes() -> bool {
    true
}
