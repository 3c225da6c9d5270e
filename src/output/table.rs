//! A storage buffer as text: CSV (`index` then one column per component, `value` or `x,y,z,w`) and JSON (`name`,
//! `element`, `length`, `values`: numbers, or arrays of numbers for vector elements). Floats are written in the
//! shortest form that reads back to the same bits; NaN and the infinities, which JSON cannot spell, as the strings
//! `"NaN"`, `"inf"`, `"-inf"` (CSV: `NaN`, `inf`, `-inf`, as Rust and NumPy spell them).

use crate::spec::Element;
use crate::texture_data::BufferData;

/// One value of `buffer` as text.
fn value(buffer: &BufferData, word: u32) -> String {
    match buffer.element {
        Element::U32 => word.to_string(),
        Element::I32 => (word as i32).to_string(),
        Element::F32 | Element::Vec2 | Element::Vec4 => f32::from_bits(word).to_string(),
    }
}

fn column_names(buffer: &BufferData) -> &'static [&'static str] {
    match buffer.components() {
        1 => &["value"],
        2 => &["x", "y"],
        _ => &["x", "y", "z", "w"],
    }
}

/// The CSV file.
pub fn csv(buffer: &BufferData) -> String {
    let mut text = format!("index,{}\n", column_names(buffer).join(","));
    for (index, element) in buffer.words.chunks_exact(buffer.components().max(1)).enumerate() {
        let values: Vec<String> = element.iter().map(|w| value(buffer, *w)).collect();
        text.push_str(&format!("{index},{}\n", values.join(",")));
    }
    text
}

fn json_value(buffer: &BufferData, word: u32) -> serde_json::Value {
    match buffer.element {
        Element::U32 => word.into(),
        Element::I32 => (word as i32).into(),
        Element::F32 | Element::Vec2 | Element::Vec4 => {
            let v = f32::from_bits(word);
            // serde_json writes an f32 in its shortest round-trip form; it has no spelling for NaN or infinity.
            serde_json::Number::from_f64(f64::from(v))
                .filter(|_| v.is_finite())
                .map(|_| serde_json::Value::from(v))
                .unwrap_or_else(|| v.to_string().into())
        }
    }
}

/// The JSON file.
pub fn json(buffer: &BufferData) -> String {
    let components = buffer.components().max(1);
    let values: Vec<serde_json::Value> = buffer
        .words
        .chunks_exact(components)
        .map(|element| match element {
            [one] => json_value(buffer, *one),
            many => many.iter().map(|w| json_value(buffer, *w)).collect(),
        })
        .collect();
    let document = serde_json::json!({
        "name": buffer.name,
        "element": format!("{:?}", buffer.element),
        "length": buffer.len(),
        "values": values,
    });
    let mut text = serde_json::to_string_pretty(&document).unwrap_or_default();
    text.push('\n');
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    fn buffer(element: Element, words: Vec<u32>) -> BufferData {
        BufferData { name: "b".into(), element, words }
    }

    #[test]
    fn csv_has_a_row_per_element() {
        let ints = buffer(Element::I32, vec![5, (-3i32) as u32]);
        assert_eq!(csv(&ints), "index,value\n0,5\n1,-3\n");
        // 0.1f32 prints as 0.1 (shortest round trip), not 0.10000000149011612.
        let vectors =
            buffer(Element::Vec2, vec![0.1f32.to_bits(), f32::NAN.to_bits(), 1.0f32.to_bits(), 2.5f32.to_bits()]);
        assert_eq!(csv(&vectors), "index,x,y\n0,0.1,NaN\n1,1,2.5\n");
    }

    #[test]
    fn json_keeps_float_bits_and_spells_what_json_cannot() {
        let floats = buffer(Element::F32, vec![0.1f32.to_bits(), f32::INFINITY.to_bits(), 3.0e-39f32.to_bits()]);
        let parsed: serde_json::Value = serde_json::from_str(&json(&floats)).expect("valid JSON");
        assert_eq!(parsed["length"], 3);
        assert_eq!(parsed["element"], "F32");
        let first = parsed["values"][0].as_f64().expect("a number") as f32;
        assert_eq!(first.to_bits(), 0.1f32.to_bits());
        assert_eq!(parsed["values"][1], "inf");
        let subnormal = parsed["values"][2].as_f64().expect("a number") as f32;
        assert_eq!(subnormal.to_bits(), 3.0e-39f32.to_bits(), "a subnormal survives");
        let vectors = buffer(Element::Vec4, (0..8).collect());
        let parsed: serde_json::Value = serde_json::from_str(&json(&vectors)).expect("valid JSON");
        assert_eq!(parsed["values"].as_array().map(Vec::len), Some(2), "two vec4 elements");
        assert_eq!(parsed["values"][1].as_array().map(Vec::len), Some(4));
    }
}
