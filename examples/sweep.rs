//! A sweep from outside the crate: render one pipeline at several values of a uniform and print what each
//! output's mean brightness is. `cargo run --example sweep` (from the repository root).

use pipewright::{CompileOptions, Error, Gpu, Renderer};

fn main() -> Result<(), Error> {
    let gpu = Gpu::new()?;
    for radius in ["0.1", "0.5", "2.0"] {
        let mut pipeline = pipewright::load("pipelines/ssao_toon.ron".as_ref())?;
        pipeline.set_uniform("ssao_radius", radius)?;
        let plan = pipeline.compile(&CompileOptions::new(160, 90))?.plan;
        let mut renderer = Renderer::new(&gpu, &pipeline, plan)?;
        renderer.render(&gpu, 1, false)?;
        let image = renderer.read_output(&gpu)?;
        let sum: f32 = image.texels.iter().map(|t| (t[0] + t[1] + t[2]) / 3.0).sum();
        println!("ssao_radius {radius}: mean {:.4}", sum / image.texels.len().max(1) as f32);
    }
    Ok(())
}
