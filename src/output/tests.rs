//! Unit tests of the output module: the RGBA8 mapping of read-back data and the `PWF32` float file. Expected bytes
//! are worked out by hand (v · 255 rounded; IEEE-754 bit patterns written out).

use super::*;
use crate::spec::Format;
use crate::texture_data::TextureData;

fn data(format: Format, width: u32, height: u32, texels: Vec<[f32; 4]>) -> TextureData {
    assert_eq!(texels.len(), (width * height) as usize);
    TextureData { width, height, format, texels }
}

#[test]
fn unit_mapping_rounds_to_the_nearest_byte_and_keeps_alpha_of_colour() {
    // 0.5 · 255 = 127.5 → 128; 0.25 · 255 = 63.75 → 64; 1.2 clamps to 255, −0.1 to 0.
    let rgba = data(Format::Rgba8Unorm, 2, 1, vec![[0.5, 1.0, 0.0, 0.25], [1.2, -0.1, 0.2, 1.0]]);
    assert_eq!(to_rgba8(&rgba, Mapping::Unit), [128, 255, 0, 64, 255, 0, 51, 255]);
}

#[test]
fn one_and_two_channel_data_are_grey_and_red_green_and_nan_is_magenta() {
    // Range 2..4: 3 is half way (128); 5 clamps to white; NaN cannot hide.
    let grey =
        data(Format::R32Float, 3, 1, vec![[3.0, 9.0, 9.0, 9.0], [5.0, 0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0, 0.0]]);
    let mapping = Mapping::Range { lo: 2.0, hi: 4.0 };
    assert_eq!(to_rgba8(&grey, mapping), [128, 128, 128, 255, 255, 255, 255, 255, 255, 0, 255, 255]);
    // Two channels: red and green, blue 0, opaque; the unused channels (9.0) are ignored.
    let rg = data(Format::Rg16Float, 1, 1, vec![[0.2, 0.6, 9.0, 9.0]]);
    assert_eq!(to_rgba8(&rg, Mapping::Unit), [51, 153, 0, 255]);
    // Four-channel data under a range mapping is shown opaque (alpha carries no picture).
    let wide = data(Format::Rgba16Float, 1, 1, vec![[-1.0, 1.0, 3.0, 0.0]]);
    assert_eq!(to_rgba8(&wide, Mapping::Range { lo: -1.0, hi: 3.0 }), [0, 128, 255, 255]);
}

#[test]
fn auto_mapping_states_the_range_it_used() {
    let unit = data(Format::Rgba16Float, 2, 1, vec![[0.0, 0.5, 1.0, 7.0], [0.25, 0.25, 0.25, -3.0]]);
    assert_eq!(auto_mapping(&unit), Mapping::Unit, "alpha is not part of the range");
    let wide = data(Format::R32Float, 2, 1, vec![[-1.0, 50.0, 50.0, 50.0], [3.0, -50.0, 0.0, 0.0]]);
    assert_eq!(auto_mapping(&wide), Mapping::Range { lo: -1.0, hi: 3.0 }, "only the format's one channel counts");
    let depth = data(Format::Depth32Float, 2, 1, vec![[0.25, 0.0, 0.0, 0.0], [0.75, 0.0, 0.0, 0.0]]);
    assert_eq!(auto_mapping(&depth), Mapping::Range { lo: 0.25, hi: 0.75 }, "depth is always stretched");
    let flat = data(Format::R32Float, 1, 1, vec![[2.0, 0.0, 0.0, 0.0]]);
    assert_eq!(auto_mapping(&flat), Mapping::Range { lo: 2.0, hi: 3.0 }, "a constant gets a unit-wide range");
    let infinite = data(Format::R32Float, 2, 1, vec![[f32::INFINITY, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0]]);
    assert_eq!(auto_mapping(&infinite), Mapping::Unit, "non-finite values do not stretch the range");
}

#[test]
fn float_buffer_bytes_are_the_documented_layout() {
    let buffer = FloatBuffer { width: 2, height: 1, channels: 1, values: vec![1.0, -2.5] };
    let mut expected = b"PWF32\0\0\0".to_vec();
    expected.extend_from_slice(&[2, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]);
    // 1.0 = 0x3F80_0000, −2.5 = 0xC020_0000, little-endian.
    expected.extend_from_slice(&[0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x20, 0xC0]);
    assert_eq!(buffer.to_bytes(), expected);
}

#[test]
fn float_buffer_round_trips_every_bit_and_refuses_bad_files() {
    let texels = vec![[0.1, -0.0, f32::NAN, 1.0], [f32::INFINITY, 1e-40, 65504.0, 0.5]];
    let buffer = FloatBuffer::from_texture(&data(Format::Rgba32Float, 1, 2, texels.clone()));
    assert_eq!((buffer.width, buffer.height, buffer.channels), (1, 2, 4));
    let back = FloatBuffer::from_bytes(&buffer.to_bytes()).unwrap_or_else(|e| panic!("{e}"));
    let bits = |b: &FloatBuffer| b.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    let expected: Vec<u32> = texels.iter().flatten().map(|v| v.to_bits()).collect();
    assert_eq!(bits(&back), expected, "NaN, −0, subnormals and infinities survive");

    // Only the format's channels are stored: R16Float keeps one value per texel.
    let one =
        FloatBuffer::from_texture(&data(Format::R16Float, 2, 1, vec![[0.5, 7.0, 7.0, 7.0], [0.25, 7.0, 7.0, 7.0]]));
    assert_eq!((one.channels, one.values.clone()), (1, vec![0.5, 0.25]));

    let bytes = buffer.to_bytes();
    assert!(FloatBuffer::from_bytes(&bytes[..bytes.len() - 1]).is_err(), "a truncated file");
    let mut bad = bytes.clone();
    bad[0] = b'Q';
    assert!(FloatBuffer::from_bytes(&bad).is_err(), "a wrong magic");
    assert!(FloatBuffer::from_bytes(&bytes[..12]).is_err(), "a file shorter than its header");
}

#[test]
fn float_buffer_rmse_is_over_all_values() {
    let a = FloatBuffer { width: 2, height: 1, channels: 1, values: vec![0.0, 0.0] };
    let b = FloatBuffer { width: 2, height: 1, channels: 1, values: vec![3.0, 4.0] };
    // √((9 + 16) / 2) = √12.5; largest difference 4.
    let (rmse, max) = a.rmse(&b).unwrap_or_else(|e| panic!("{e}"));
    assert!((rmse - 12.5f64.sqrt()).abs() < 1e-12, "{rmse}");
    assert_eq!(max, 4.0);
    let nan = FloatBuffer { values: vec![f32::NAN, 0.0], ..a.clone() };
    assert_eq!(a.rmse(&nan).map(|(r, _)| r.is_infinite()), Ok(true), "a NaN on one side is an infinite error");
    let other_shape = FloatBuffer { width: 1, height: 2, ..a.clone() };
    assert!(a.rmse(&other_shape).is_err());
}
