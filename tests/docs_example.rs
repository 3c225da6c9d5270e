//! The complete example of `docs/pipeline-format.md` passes `check` as written: extracted from the document, saved
//! as if it were a file in `pipelines/` (its `../` paths resolve there), compiled against reflection with no error and
//! no warning, and its scene loads.

mod support;

use pipewright::graph::CompileOptions;

/// The first ```ron block after the "## A complete example" heading.
fn example() -> String {
    let doc = std::fs::read_to_string(support::root().join("docs/pipeline-format.md")).expect("the format document");
    let section = &doc[doc.find("## A complete example").expect("the example's heading")..];
    let body = &section[section.find("```ron\n").expect("a ```ron block") + "```ron\n".len()..];
    body[..body.find("```").expect("the block's end")].to_owned()
}

#[test]
fn the_documented_example_passes_check() {
    let text = example();
    assert!(text.contains("Compute("), "the example shows a compute pass");
    let beside = support::pipelines_dir().join("example.ron");
    let copy = support::TempPipeline::new(&beside, "docs", &text);
    let pipeline = pipewright::load(&copy.path).unwrap_or_else(|e| panic!("the documented example: {e}"));
    let compiled = pipeline.compile(&CompileOptions::new(320, 180)).unwrap_or_else(|e| panic!("{e}"));
    let warnings: Vec<String> = compiled.warnings.iter().map(|w| w.message.clone()).collect();
    assert!(warnings.is_empty(), "the documented example has warnings: {warnings:?}");
    pipeline.load_scene(&compiled.plan).unwrap_or_else(|e| panic!("its scene: {e}"));
}
