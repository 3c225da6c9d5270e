//! OpenEXR output through the `exr` crate (pure Rust, no unsafe code; what the `image` crate's own EXR support is
//! built on, used directly because `image` writes only RGB(A) f32 and this needs f16, f32 and uint channels side by
//! side). One layer, one channel per texture channel at the precision the texture stores: f16 as HALF, f32 as FLOAT,
//! u32 as UINT; channel names `R`, `G`, `B`, `A` (`Z` for depth). Lossless ZIP-free RLE compression, so every bit
//! survives.

use exr::prelude::*;

use super::array::{Array, Samples, Unsavable};

/// How each channel type was stored, for the message `render` prints.
pub fn stored_as(array: &Array) -> &'static str {
    match array.samples {
        Samples::F16(_) => "f16 (HALF) channels, bit for bit",
        Samples::F32(_) => "f32 (FLOAT) channels, bit for bit",
        Samples::U32(_) => "32-bit unsigned integer (UINT) channels, exact",
        Samples::U8(_) => "f32 (FLOAT) channels holding byte / 255, the value `read` gives (EXR has no 8-bit type)",
        Samples::I32(_) => "f32 (FLOAT) channels, each value exact (|v| ≤ 2^24)",
    }
}

/// The largest integer magnitude every smaller one of which an f32 holds exactly.
const F32_EXACT_INTEGERS: i64 = 1 << 24;

/// The whole file for `array` (shape H × W × C with a name per channel).
pub fn to_bytes(array: &Array) -> std::result::Result<Vec<u8>, Unsavable> {
    let [height, width, count] = array.shape[..] else {
        return Err(Unsavable {
            what: format!("{} has shape {:?}; an EXR image is height × width × channels", array.source, array.shape),
            hint: "save it as .npy".into(),
        });
    };
    if width == 0 || height == 0 || count == 0 || array.channels.len() != count {
        return Err(Unsavable {
            what: format!("{} is {width}×{height} with {count} channel(s)", array.source),
            hint: "an EXR image needs at least one pixel and one named channel".into(),
        });
    }
    let plane = |c: usize| (0..width * height).map(move |i| i * count + c);
    let mut channels = SmallVec::<[AnyChannel<FlatSamples>; 4]>::new();
    for (c, name) in array.channels.iter().enumerate() {
        let samples = match &array.samples {
            Samples::F16(v) => FlatSamples::F16(plane(c).map(|i| v[i]).collect()),
            Samples::F32(v) => FlatSamples::F32(plane(c).map(|i| v[i]).collect()),
            Samples::U32(v) => FlatSamples::U32(plane(c).map(|i| v[i]).collect()),
            Samples::U8(v) => FlatSamples::F32(plane(c).map(|i| f32::from(v[i]) / 255.0).collect()),
            Samples::I32(v) => {
                if let Some(big) = v.iter().find(|x| i64::from(**x).abs() > F32_EXACT_INTEGERS) {
                    return Err(Unsavable {
                        what: format!(
                            "{} holds {big}, which an EXR float cannot hold exactly (EXR has no signed integer type)",
                            array.source
                        ),
                        hint: "save it as .npy (int32)".into(),
                    });
                }
                FlatSamples::F32(plane(c).map(|i| v[i] as f32).collect())
            }
        };
        channels.push(AnyChannel::new(*name, samples));
    }
    let layer =
        Layer::new((width, height), LayerAttributes::default(), Encoding::FAST_LOSSLESS, AnyChannels::sort(channels));
    let mut bytes = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut bytes).map_err(|e| Unsavable {
        what: format!("the EXR encoder refused {}: {e}", array.source),
        hint: "save it as .npy".into(),
    })?;
    Ok(bytes.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channels_keep_their_type_and_bits() {
        // 1×2 pixels, two f16 channels: 1.0 (0x3C00), a NaN with a payload (0x7E01), −0 (0x8000), 65504 (0x7BFF).
        let bits = [0x3C00u16, 0x7E01, 0x8000, 0x7BFF];
        let array = Array {
            shape: vec![1, 2, 2],
            channels: vec!["R", "G"],
            samples: Samples::F16(bits.iter().map(|b| f16::from_bits(*b)).collect()),
            source: "test".into(),
        };
        let bytes = to_bytes(&array).expect("writes");
        let image = read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_buffered(std::io::Cursor::new(bytes))
            .expect("reads back");
        let channels = &image.layer_data.channel_data.list;
        let named = |name: &str| channels.iter().find(|c| c.name == *name).expect("channel present");
        let FlatSamples::F16(red) = &named("R").sample_data else { panic!("R is not f16") };
        let FlatSamples::F16(green) = &named("G").sample_data else { panic!("G is not f16") };
        // Pixel-interleaved in, planar out: R = samples 0 and 2, G = 1 and 3.
        assert_eq!(red.iter().map(|h| h.to_bits()).collect::<Vec<_>>(), [0x3C00, 0x8000]);
        assert_eq!(green.iter().map(|h| h.to_bits()).collect::<Vec<_>>(), [0x7E01, 0x7BFF]);
    }

    #[test]
    fn signed_integers_beyond_f32_precision_are_refused() {
        let array = Array {
            shape: vec![1, 1, 1],
            channels: vec!["R"],
            samples: Samples::I32(vec![16_777_217]),
            source: "b".into(),
        };
        let error = to_bytes(&array).expect_err("2^24 + 1 is not an f32");
        assert!(error.to_string().contains(".npy"), "{error}");
        let fits = Array { samples: Samples::I32(vec![-16_777_216]), ..array };
        assert!(to_bytes(&fits).is_ok());
    }
}
