//! The report's tests, and the points they and the summary's and pool's tests are made of.

use std::path::Path;

use super::table::{ratio, sig, signed, tick};
use super::*;
use crate::bench::metrics::AoError;
use crate::bench::point::TIMESTAMPS;
use crate::gpu::conditions::TimingConditions;

/// An error whose figures are all derived from `rmse` in fixed ratios, so each column is recognisable.
pub(crate) fn error(rmse: f64) -> AoError {
    AoError {
        pixels: 1000,
        non_finite: 0,
        rmse,
        bias: -0.01,
        occluded_pixels: 140,
        rmse_occluded: rmse * 3.0,
        rmse_no_ao: 0.25,
        rmse_occluded_no_ao: 0.5,
        skill: 1.0 - (rmse * rmse) / (0.25 * 0.25),
        rmse_fitted: rmse / 2.0,
        remap: (1.02, -0.003),
        fit_sums: crate::bench::metrics::FitSums::default(),
    }
}

pub(crate) fn point(label: &str, gpu_ms: f64, ao_rmse: f64) -> BenchPoint {
    BenchPoint {
        label: label.to_string(),
        pipeline: "ssao_toon".to_string(),
        settings: vec![("ssao_samples".to_string(), "4".to_string())],
        is_paper: false,
        is_no_ao: false,
        gpu_ms,
        gpu_ms_spread: (gpu_ms * 0.95, gpu_ms * 1.05),
        // Half the frame, apart from the `ssao` entry of `passes`, so a column that reads the wrong field shows.
        ao_passes: vec!["ssao".to_string()],
        ao_ms: gpu_ms * 0.5,
        ao_ms_spread: (gpu_ms * 0.45, gpu_ms * 0.55),
        rounds: 5,
        cpu_ms: Some(gpu_ms * 4.0),
        passes: vec![("gbuffer".to_string(), gpu_ms * 0.3), ("ssao".to_string(), gpu_ms * 0.7)],
        timing_source: TIMESTAMPS.to_string(),
        conditions: Some(test_conditions(crate::gpu::conditions::UniformBinding::Uniform)),
        ao: error(ao_rmse),
        train: None,
        per_scene: Vec::new(),
        raw_ao: None,
        flip_mean: Some(0.03),
        flip_p99: Some(0.21),
    }
}

pub(crate) fn test_conditions(uniforms: crate::gpu::conditions::UniformBinding) -> TimingConditions {
    TimingConditions {
        adapter: "llvmpipe (Cpu, Vulkan)".to_string(),
        driver: "llvmpipe Mesa 25.0.7".to_string(),
        uniforms,
        profile: "release",
    }
}

pub(crate) fn paper(label: &str, gpu_ms: f64, ao_rmse: f64) -> BenchPoint {
    BenchPoint { is_paper: true, ..point(label, gpu_ms, ao_rmse) }
}

pub(crate) fn sweep() -> Vec<BenchPoint> {
    vec![
        paper("paper", 2.0, 0.10),
        point("cheap", 0.5, 0.20),
        point("cheaper_same", 1.0, 0.09),
        point("dominated", 3.0, 0.12),
        point("accurate", 6.0, 0.04),
    ]
}

#[test]
fn pareto_front_over_points() {
    assert!(pareto_front(&[]).is_empty());
    assert_eq!(pareto_front(&[point("only", 1.0, 0.1)]), vec![0]);
    assert_eq!(pareto_front(&sweep()), vec![1, 2, 4]);
    // Ties: same time keeps the lower error; exact duplicates both stay.
    let tied = [point("a", 1.0, 0.2), point("b", 1.0, 0.1), point("c", 1.0, 0.1)];
    assert_eq!(pareto_front(&tied), vec![1, 2]);
    // NaN never wins, even with "zero" error.
    let nan = [point("nan", f64::NAN, 0.0), point("ok", 1.0, 0.1)];
    assert_eq!(pareto_front(&nan), vec![1]);
}

#[test]
fn best_at_error_over_points() {
    let points = sweep();
    assert_eq!(best_at_error(&points, 0.10, Cost::Frame), Some(2));
    assert_eq!(best_at_error(&points, 0.05, Cost::Frame), Some(4));
    assert_eq!(best_at_error(&points, 1.0, Cost::Frame), Some(1));
    assert_eq!(best_at_error(&points, 0.01, Cost::Frame), None);
    assert_eq!(best_at_error(&[], 1.0, Cost::Frame), None);
}

/// The fixed columns of `bench.csv` as the hand-written writer had them (issue 26 keeps them): the serde field
/// order of the row must give exactly these names.
const FIXED_COLUMNS: &str = "label,pipeline,settings,is_paper,is_no_ao,pareto,gpu_ms,gpu_ms_min,gpu_ms_max,ao_ms,\
    ao_ms_min,ao_ms_max,ao_passes,rounds,cpu_ms,timing_source,uniforms,driver,profile,ao_rmse,ao_rmse_occluded,\
    ao_skill,ao_bias,ao_rmse_no_ao,ao_rmse_occluded_no_ao,raw_ao_rmse,ao_rmse_fitted,remap_a,remap_b,pixels,\
    occluded_pixels,flip_mean,flip_p99,train_ao_rmse,train_ao_skill";

#[test]
fn csv_header_keeps_the_columns_and_quotes_what_needs_it() {
    let labels = ["plain", "a,b", "say \"hi\"", "two\nlines"];
    let points: Vec<BenchPoint> = labels.iter().map(|l| point(l, 1.0, 0.1)).collect();
    let csv = csv_string(&points).expect("csv");
    let header = csv.split("\r\n").next().expect("a header");
    assert_eq!(header, format!("{FIXED_COLUMNS},set.ssao_samples,pass_ms.gbuffer,pass_ms.ssao"));
    // Quoted as RFC 4180 says (doubled quotes, a line break inside quotes), and read back as written.
    assert!(
        csv.contains("\r\n\"a,b\",") && csv.contains("\r\n\"say \"\"hi\"\"\",") && csv.contains("\"two\nlines\""),
        "{csv}"
    );
    let mut reader = ::csv::Reader::from_reader(csv.as_bytes());
    let read: Vec<String> = reader.records().map(|r| r.expect("a record")[0].to_owned()).collect();
    assert_eq!(read, labels);
}

#[test]
fn csv_rows_and_pass_columns() {
    let mut a = point("ssao_toon ssao_samples=4, \"fast\"", 1.0, 0.1);
    a.settings.push(("scale".to_string(), "0.5".to_string()));
    let mut b = point("other", 2.0, 0.05);
    b.passes = vec![("toon".to_string(), 0.25)];
    b.flip_mean = None;
    b.flip_p99 = None;
    let csv = csv_string(&[a, b]).expect("csv");
    let lines: Vec<&str> = csv.split("\r\n").collect();
    assert_eq!(lines.len(), 4, "header, two rows, trailing empty: {csv:?}");
    assert_eq!(lines[3], "");
    assert!(lines[0].ends_with("set.ssao_samples,set.scale,pass_ms.gbuffer,pass_ms.ssao,pass_ms.toon"), "{}", lines[0]);
    assert!(lines[1].starts_with("\"ssao_toon ssao_samples=4, \"\"fast\"\"\",ssao_toon,ssao_samples=4; scale=0.5,"));
    // Row a has no toon pass; row b has only toon and no scale setting nor FLIP.
    assert!(lines[1].ends_with(",4,0.5,0.3,0.7,"), "{}", lines[1]);
    assert!(lines[2].ends_with(",4,,,,0.25"), "{}", lines[2]);
    // gpu 2 (1.9–2.1), AO passes 1 (0.9–1.1) in `ssao`, over 5 rounds, cpu 8, the timing conditions (binding,
    // driver, profile); rmse 0.05, occluded 0.15, skill 1 − 0.0025/0.0625 = 0.96, bias, the no-AO pair, no raw
    // AO, fitted 0.025 with its map, the pixel counts, no FLIP.
    assert!(
        lines[2]
            .contains(",false,true,2,1.9,2.1,1,0.9,1.1,ssao,5,8,timestamps,uniform,llvmpipe Mesa 25.0.7,release,0.05,"),
        "{}",
        lines[2]
    );
    assert!(lines[2].contains(",0.96,-0.01,0.25,0.5,,0.025,1.02,-0.003,1000,140,,,"), "{}", lines[2]);

    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("bench.csv");
    write_csv(&sweep(), &path).expect("write csv");
    let written = std::fs::read_to_string(&path).expect("read csv");
    assert_eq!(written, csv_string(&sweep()).expect("csv"));
}

#[test]
fn markdown_table_sorted_and_marked() {
    let mut points = sweep();
    points[3].timing_source = "cpu (fallback)".to_string();
    points[3].label = "pipe|name".to_string();
    let table = markdown_table(&points);
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| Configuration")).collect();
    assert_eq!(rows.len(), 5);
    assert!(rows[0].starts_with("| cheap |"));
    assert!(rows[4].starts_with("| accurate |"));
    let paper_row = rows.iter().find(|r| r.contains("**paper**")).expect("paper row");
    assert!(paper_row.ends_with("|  | paper |"), "{paper_row}");
    assert!(rows[0].contains("| ★ |"));
    assert!(table.contains("pipe\\|name"));
    assert!(table.contains("3.00 (2.85–3.15)†"), "{table}");
    assert!(table.contains("`cpu (fallback)`"));
    assert!(table.contains("gbuffer 0.60 · ssao 1.4"), "{table}");
}

#[test]
fn the_no_ao_row_is_listed_but_never_ranked() {
    let mut points = sweep();
    // Doing nothing "beats" every configuration's error here; it must still not be on the front or picked.
    points.push(BenchPoint::no_ao(error(0.01)));
    let no_ao = points.len() - 1;
    assert!(!pareto_front(&points).contains(&no_ao));
    assert_ne!(best_at_error(&points, 1.0, Cost::Frame), Some(no_ao));
    assert!(unplottable(&points).is_empty(), "the no-AO row is not a failed measurement");
    let table = markdown_table(&points);
    let last_row = table.lines().rfind(|l| l.starts_with("| ")).expect("rows");
    assert!(last_row.starts_with(&format!("| {NO_AO} | — | — | — | — | — | 0.0100 |")), "{last_row}");
    let text = crate::bench::summary::summary(&points);
    assert!(text.contains("Doing nothing (AO ≡ 1) scores RMSE 0.0100 (0.0300 over occluded pixels, 140 of 1000"));
    assert!(text.contains("is not on the Pareto front (3 of 5 configurations are)"), "{text}");
    assert!(csv_string(&points).expect("csv").lines().nth(6).expect("no-AO row").contains(",true,false,NaN,"));
}

#[test]
fn the_scene_table_lists_every_scene_and_the_worst() {
    let mut a = paper("paper", 2.0, 0.10);
    a.per_scene = vec![SceneError::train("default", error(0.10)), SceneError::train("bunny", error(0.20))];
    let mut b = point("other", 1.0, 0.05);
    b.per_scene = vec![SceneError::train("default", error(0.05))];
    let mut none = BenchPoint::no_ao(error(0.25));
    none.per_scene = vec![SceneError::train("default", error(0.25)), SceneError::train("bunny", error(0.25))];
    let table = scene_table(&[a.clone(), b, none]);
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ")).collect();
    assert_eq!(rows[0], "| Configuration | default | bunny | worst scene (skill) |");
    // skill of 0.2 against a no-AO RMSE of 0.25: 1 − 0.04 / 0.0625 = 0.36.
    assert_eq!(rows[2], "| **paper** | 0.100 / 0.300 / 0.840 | 0.200 / 0.600 / 0.360 | bunny (0.360) |");
    assert_eq!(rows[1], "| other | 0.0500 / 0.150 / 0.960 | — | — |", "judged on one scene: no worst");
    assert!(rows[3].starts_with(&format!("| {NO_AO} | 0.250 / 0.750 / 0 |")), "{}", rows[3]);
    assert!(
        crate::bench::summary::summary(&[a.clone()])
            .contains("Over the 2 scenes of the set its worst is **bunny** (RMSE 0.200, skill 0.360)")
    );
    a.per_scene.truncate(1);
    assert_eq!(scene_table(&[a]), "", "one scene: no scene table");
}

#[test]
fn number_formatting() {
    assert_eq!(sig(1.23456, 3), "1.23");
    assert_eq!(sig(123.456, 3), "123");
    assert_eq!(sig(0.000412, 3), "0.000412");
    assert_eq!(sig(0.0, 3), "0");
    assert_eq!(sig(f64::NAN, 3), "NaN");
    assert_eq!(signed(0.012, 2), "+0.012");
    assert_eq!(signed(-0.012, 2), "-0.012");
    assert_eq!(ratio(1.02), "1.02");
    assert_eq!(ratio(2.345), "2.3");
    assert_eq!(tick(2.0), "2");
    assert_eq!(tick(0.080), "0.08");
    assert_eq!(tick(10.0), "10");
    assert_eq!(tick(0.0), "0");
}

fn assert_svg(path: &Path) -> String {
    let svg = std::fs::read_to_string(path).expect("read svg");
    let trimmed = svg.trim_start();
    assert!(trimmed.starts_with("<svg") || trimmed.starts_with("<?xml"), "{}", &svg[..svg.len().min(200)]);
    assert!(svg.contains("<svg"));
    assert!(svg.trim_end().ends_with("</svg>"));
    svg
}

#[test]
fn plot_smoke() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut points = sweep();
    points.push(point("broken <&>", f64::INFINITY, 0.1));
    points.push(point("also broken", 1.0, f64::NAN));
    let path = dir.path().join("bench.svg");
    plot_svg(&points, &path, "AO error vs GPU time").expect("plot");
    let svg = assert_svg(&path);
    for label in ["paper", "cheap", "cheaper_same", "dominated", "accurate", "Pareto front", "AO error vs GPU time"] {
        assert!(svg.contains(label), "missing {label}");
    }
    assert!(svg.contains("paper: paper"));
    assert!(svg.contains("2 of 7 configurations not drawn"));
    assert!(svg.contains("broken &lt;&amp;&gt;"), "labels are escaped");
    // The sweep spans 12× in time: log axis. A 5× span stays linear.
    assert!(svg.contains("GPU time per frame (ms, log scale)"));
    let narrow = [point("fast", 1.0, 0.3), paper("slow", 5.0, 0.05)];
    plot_svg(&narrow, &path, "narrow").expect("plot narrow");
    let svg = assert_svg(&path);
    assert!(svg.contains("GPU time per frame (ms)") && !svg.contains("log scale"));
}

#[test]
fn plot_degenerate_inputs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cases: Vec<(&str, Vec<BenchPoint>)> = vec![
        ("empty", vec![]),
        ("one", vec![point("one", 1.0, 0.1)]),
        ("zero", vec![point("zero", 0.0, 0.0)]),
        ("same", vec![point("a", 1.0, 0.1), point("b", 1.0, 0.1)]),
        ("all_nan", vec![paper("nan", f64::NAN, f64::NAN)]),
    ];
    for (name, points) in cases {
        let path = dir.path().join(format!("{name}.svg"));
        plot_svg(&points, &path, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        let svg = assert_svg(&path);
        for p in &points {
            if p.gpu_ms.is_finite() && p.ao.rmse.is_finite() {
                assert!(svg.contains(&p.label), "{name}: missing {}", p.label);
            }
        }
    }
}
