//! A sweep from outside the crate: render one pipeline at several values of a uniform and print the mean of its
//! AO texture at each. `cargo run --example sweep` (from the repository root).

use pipewright::{CompileOptions, Error, Gpu, Renderer};

fn main() -> Result<(), Error> {
    let gpu = Gpu::new()?;
    for radius in ["0.1", "0.5", "2.0"] {
        let mut pipeline = pipewright::load("pipelines/ssao_toon.ron".as_ref())?;
        pipeline.set_uniform("ssao_radius", radius)?;
        let plan = pipeline.compile(&CompileOptions::new(160, 90).retaining(["ao"]))?.plan;
        let mut renderer = Renderer::new(&gpu, &pipeline, plan)?;
        renderer.render(&gpu, 1, false)?;
        let ao = renderer.read_texture(&gpu, "ao")?;
        let mean = ao.texels.iter().map(|t| t[0]).sum::<f32>() / ao.texels.len().max(1) as f32;
        println!("ssao_radius {radius}: mean AO {mean:.4}");
    }
    Ok(())
}
