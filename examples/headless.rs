//! The headless embed: load a pipeline file, render one frame, read a texture back and save it as a PNG.
//! `cargo run --example headless` (from the repository root; writes target/headless-ao.png).

use pipewright::{CompileOptions, Error, Gpu, Renderer, output};

fn main() -> Result<(), Error> {
    let gpu = Gpu::new()?;
    let pipeline = pipewright::load("pipelines/ssao_toon.ron".as_ref())?;
    let plan = pipeline.compile(&CompileOptions::new(320, 180).retaining(["ao"]))?.plan;
    let mut renderer = Renderer::new(&gpu, &pipeline, plan)?;
    renderer.render(&gpu, 1, false)?;
    let ao = renderer.read_texture(&gpu, "ao")?;
    output::save_png(&ao, output::auto_mapping(&ao), "target/headless-ao.png".as_ref())?;
    Ok(())
}
