//! `render --probe X,Y` (issue 28): the pixel history of a pixel of the paper's pipeline equals, pass by pass and
//! texture by texture, what `render --texture NAME@PASS` reads back from the same frame.

mod support;

use std::path::Path;
use std::process::Command;

use exr::prelude::FlatSamples;

const SIZE: (u32, u32) = (96, 54);

fn pipewright(args: &[&str]) -> String {
    let result = Command::new(env!("CARGO_BIN_EXE_pipewright")).args(args).output().expect("run pipewright");
    let stdout = String::from_utf8_lossy(&result.stdout).into_owned();
    assert!(result.status.success(), "{args:?}:\n{stdout}\n{}", String::from_utf8_lossy(&result.stderr));
    stdout
}

/// One row of the probe's table: pass, texture, format, texel, the channel words.
struct Row {
    pass: String,
    texture: String,
    format: String,
    texel: (usize, usize),
    channels: Vec<String>,
}

fn rows(table: &str) -> Vec<Row> {
    table
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let words: Vec<&str> = line.split_whitespace().collect();
            let (x, y) = words[3].split_once(',').expect("texel X,Y");
            let values = line.split_once(words[3]).expect("values").1;
            let values = values.split("  (view distance").next().expect("values");
            Row {
                pass: words[0].into(),
                texture: words[1].into(),
                format: words[2].into(),
                texel: (x.parse().expect("x"), y.parse().expect("y")),
                channels: values.split("  ").map(|v| v.trim().to_owned()).filter(|v| !v.is_empty()).collect(),
            }
        })
        .collect()
}

/// The channel's stored value as the probe must print it (the format's own precision).
fn stored(format: &str, samples: &FlatSamples, at: usize) -> String {
    match samples {
        FlatSamples::F16(v) => format!("{}", v[at]),
        FlatSamples::F32(v) if format.contains("8Unorm") => {
            format!("{:.4} ({})", v[at], (v[at] * 255.0).round() as u32)
        }
        FlatSamples::F32(v) => format!("{}", v[at]),
        FlatSamples::U32(v) => format!("{}", v[at]),
    }
}

#[test]
fn the_pixel_history_of_the_papers_pipeline_equals_per_pass_read_backs() {
    let pipeline = support::root().join("pipelines/ssao_toon.ron");
    let size = format!("{}x{}", SIZE.0, SIZE.1);
    let p = pipeline.display().to_string();
    // A pixel on the floor near the tree, where AO, blur and outline all do something.
    let table = pipewright(&["render", &p, "--size", &size, "--probe", "40,34"]);
    println!("{table}");
    let rows = rows(&table);
    let pairs: Vec<(String, String)> = rows.iter().map(|r| (r.pass.clone(), r.texture.clone())).collect();
    for must in [("gbuffer", "view_depth"), ("gbuffer", "depth"), ("ssao", "ao"), ("outline", "final")] {
        assert!(pairs.iter().any(|(p, t)| p == must.0 && t == must.1), "{must:?} is in the history: {pairs:?}");
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().display().to_string();
    let mut args = vec!["render".to_owned(), p.clone(), "--size".into(), size.clone(), "--out-dir".into(), out];
    for row in &rows {
        args.push("--texture".into());
        args.push(format!("{}@{}", row.texture, row.pass));
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    pipewright(&args);
    let mut compared = 0;
    for row in &rows {
        let file = dir.path().join(format!("{}-after-{}.exr", row.texture, row.pass));
        let channels = support::read_exr(Path::new(&file));
        assert_eq!(channels.len(), row.channels.len(), "{}@{}: channels {:?}", row.texture, row.pass, row.channels);
        let width = row_width(&channels, SIZE);
        let at = row.texel.1 * width + row.texel.0;
        // EXR orders channels by name (A, B, G, R); the probe prints r, g, b, a.
        for (index, name) in ["R", "G", "B", "A"].iter().take(row.channels.len()).enumerate() {
            let name = if row.format.starts_with("Depth") { "Z" } else { name };
            let (_, samples) = channels.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("{name} in {file:?}"));
            assert_eq!(
                row.channels[index],
                stored(&row.format, samples, at),
                "{}@{} channel {name}",
                row.texture,
                row.pass
            );
            compared += 1;
        }
    }
    assert!(compared >= 12, "{compared} channels compared");
}

/// The width of a read-back texture: its sample count over the output's aspect (every texture of this pipeline
/// is the output's size or a whole fraction of it).
fn row_width(channels: &[(String, FlatSamples)], size: (u32, u32)) -> usize {
    let samples = match &channels[0].1 {
        FlatSamples::F16(v) => v.len(),
        FlatSamples::F32(v) => v.len(),
        FlatSamples::U32(v) => v.len(),
    };
    let scale = ((samples as f64) / (size.0 as f64 * size.1 as f64)).sqrt();
    (size.0 as f64 * scale).round() as usize
}
