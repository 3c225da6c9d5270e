//! NumPy's `.npy` format, version 1.0: the magic `\x93NUMPY`, version bytes 1 0, a little-endian u16 header length,
//! an ASCII Python dict (`descr`, `fortran_order`, `shape`) padded with spaces to a multiple of 64 bytes with a
//! closing newline, then the samples, little-endian, C order. `numpy.load` reads it; nothing else is needed to
//! write it, so this is a few lines of our own rather than a dependency.

use super::array::{Array, Samples};

const MAGIC: &[u8; 6] = b"\x93NUMPY";

/// The type string NumPy's header names the samples with.
fn descr(samples: &Samples) -> &'static str {
    match samples {
        Samples::U8(_) => "|u1",
        Samples::F16(_) => "<f2",
        Samples::F32(_) => "<f4",
        Samples::U32(_) => "<u4",
        Samples::I32(_) => "<i4",
    }
}

/// The whole file for `array`.
pub fn to_bytes(array: &Array) -> Vec<u8> {
    let shape = match array.shape.as_slice() {
        [one] => format!("({one},)"),
        axes => format!("({})", axes.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    };
    let mut header =
        format!("{{'descr': '{}', 'fortran_order': False, 'shape': {shape}, }}", descr(&array.samples)).into_bytes();
    // Magic (6) + version (2) + length (2) + header + newline: a multiple of 64.
    let unpadded = MAGIC.len() + 4 + header.len() + 1;
    header.resize(header.len() + unpadded.next_multiple_of(64) - unpadded, b' ');
    header.push(b'\n');
    let mut bytes = Vec::with_capacity(10 + header.len() + array.samples.len() * 4);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&[1, 0]);
    // A 1.0 header holds at most 65535 bytes; ours is under 200.
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(&header);
    match &array.samples {
        Samples::U8(v) => bytes.extend_from_slice(v),
        Samples::F16(v) => v.iter().for_each(|h| bytes.extend_from_slice(&h.to_le_bytes())),
        Samples::F32(v) => v.iter().for_each(|f| bytes.extend_from_slice(&f.to_le_bytes())),
        Samples::U32(v) => v.iter().for_each(|u| bytes.extend_from_slice(&u.to_le_bytes())),
        Samples::I32(v) => v.iter().for_each(|i| bytes.extend_from_slice(&i.to_le_bytes())),
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_numpys_and_the_samples_follow_it() {
        let array = Array {
            shape: vec![1, 2, 1],
            channels: vec!["R"],
            samples: Samples::U32(vec![1, 0xdead_beef]),
            source: String::new(),
        };
        let bytes = to_bytes(&array);
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let length = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + length) % 64, 0, "the data starts on a 64-byte boundary");
        let header = std::str::from_utf8(&bytes[10..10 + length]).expect("ASCII");
        assert_eq!(header.trim_end(), "{'descr': '<u4', 'fortran_order': False, 'shape': (1, 2, 1), }");
        assert!(header.ends_with('\n'));
        assert_eq!(&bytes[10 + length..], [1, 0, 0, 0, 0xef, 0xbe, 0xad, 0xde]);
    }

    #[test]
    fn a_one_axis_shape_is_a_one_element_tuple() {
        let array =
            Array { shape: vec![3], channels: vec![], samples: Samples::I32(vec![-1, 0, 1]), source: String::new() };
        let bytes = to_bytes(&array);
        let text = String::from_utf8_lossy(&bytes[10..]);
        assert!(text.contains("'descr': '<i4'") && text.contains("'shape': (3,)"), "{text}");
        assert_eq!(&bytes[bytes.len() - 4..], (1i32).to_le_bytes());
    }
}
