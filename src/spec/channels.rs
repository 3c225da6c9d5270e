//! The channels of a `Shadertoy` pass (`iChannel0` … `iChannel3`): the wrapper's global names, Shadertoy's filter
//! and wrap with their samplers, and what a pass's channels read and bind. Plain data, used by the pass kind in
//! `types` and by the project loader (`shadertoy`).

use std::collections::BTreeMap;

use serde::Deserialize;

/// How many channels Shadertoy gives a pass (`iChannel0` … `iChannel3`).
pub const CHANNELS: usize = 4;

/// The uniform-block member of the wrapper that says it runs a Buffer (1) or the Image (0).
pub const BUFFER_MEMBER: &str = "shadertoy_buffer";

/// The texture an empty channel binds: 1×1, zero (added to the pipeline by the loader when a pass names it).
pub const UNBOUND_TEXTURE: &str = "shadertoy_unbound";

/// The texture global of channel `n` in the wrapper.
pub fn channel_texture(n: usize) -> String {
    format!("iChannel{n}_texture")
}

/// The sampler global of channel `n` in the wrapper.
pub fn channel_sampler(n: usize) -> String {
    format!("iChannel{n}_sampler")
}

/// Shadertoy's channel filter.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum ChannelFilter {
    /// Linear within the nearest mip level of a texture with mips (Shadertoy's trilinear `mipmap`: not yet).
    #[default]
    Mipmap,
    /// Bilinear.
    Linear,
    /// The nearest texel.
    Nearest,
}

/// Shadertoy's channel wrap.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
pub enum ChannelWrap {
    /// Repeats the texture (Shadertoy's default for textures).
    #[default]
    Repeat,
    /// Clamps to the edge texels.
    Clamp,
}

/// The pipeline sampler (of the default set) a channel's filter and wrap name.
pub fn sampler_name(filter: ChannelFilter, wrap: ChannelWrap) -> &'static str {
    match (filter, wrap) {
        (ChannelFilter::Nearest, ChannelWrap::Clamp) => "nearest_clamp",
        (ChannelFilter::Nearest, ChannelWrap::Repeat) => "nearest_repeat",
        (_, ChannelWrap::Clamp) => "linear_clamp",
        (_, ChannelWrap::Repeat) => "linear_repeat",
    }
}

/// One channel of a `Shadertoy` pass in a pipeline file: a pipeline texture and how it is sampled.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// The pipeline texture.
    pub texture: String,
    /// The filter (default `Mipmap`).
    #[serde(default)]
    pub filter: ChannelFilter,
    /// The wrap (default `Repeat`).
    #[serde(default)]
    pub wrap: ChannelWrap,
}

/// The reads and binds of a `Shadertoy` pass with these channels (`None`: an empty channel, which reads
/// [`UNBOUND_TEXTURE`]): every channel's texture and sampler global bound, each texture read once.
pub fn bindings(channels: &[Option<ChannelSpec>]) -> (Vec<String>, BTreeMap<String, String>) {
    let mut reads: Vec<String> = Vec::new();
    let mut bind = BTreeMap::new();
    for n in 0..CHANNELS {
        let (texture, sampler) = match channels.get(n).and_then(Option::as_ref) {
            Some(channel) => (channel.texture.clone(), sampler_name(channel.filter, channel.wrap)),
            None => (UNBOUND_TEXTURE.to_owned(), "nearest_clamp"),
        };
        if !reads.contains(&texture) {
            reads.push(texture.clone());
        }
        bind.insert(channel_texture(n), texture);
        bind.insert(channel_sampler(n), sampler.to_owned());
    }
    (reads, bind)
}
