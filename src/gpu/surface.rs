//! The window's side of the GPU (live mode): the surface, the offscreen frame the texture view and the panel are
//! composed into, the two viewer draws (compose and present) and the egui renderer. egui-wgpu needs the device and
//! queue, so its glue lives here too; the window code itself only hands over what to show and what egui drew.

use std::sync::Arc;

use winit::window::Window;

use super::viewer_blit::{ViewMapping, ViewerBlit};
use super::{Executor, Gpu, GpuError, TextureData};
use crate::graph::PhysicalId;

/// The format of the composed frame (what egui and the viewer draw into; screenshots read it) when the surface's
/// own format cannot be used for it.
const FRAME_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The frame's format: the surface's when it is 8-bit RGBA or BGRA and the surface can be copied into (the present
/// is then a copy, not a full-window draw: on a CPU adapter that is most of what a hover over the panel costs).
fn frame_format(config: &wgpu::SurfaceConfiguration, caps: &wgpu::SurfaceCapabilities) -> Option<wgpu::TextureFormat> {
    let copyable = matches!(config.format, wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Bgra8Unorm);
    (copyable && caps.usages.contains(wgpu::TextureUsages::COPY_DST)).then_some(config.format)
}

/// What the panel drew this frame, tessellated by egui.
pub struct PanelDraw<'a> {
    /// The shapes.
    pub primitives: &'a [egui::ClippedPrimitive],
    /// Textures egui created, changed or freed (consumed by the draw).
    pub textures: &'a mut egui::TexturesDelta,
}

/// Which texture of the running executor to show on the left of the window, and how.
pub struct Shown<'a> {
    /// The executor that rendered it.
    pub executor: &'a Executor,
    /// Its GPU texture.
    pub physical: PhysicalId,
    /// The mip level shown.
    pub level: u32,
    /// Channel and range.
    pub mapping: ViewMapping,
    /// Width of the view (the panel takes the rest), pixels.
    pub width: f32,
    /// Whether the view must be drawn again: `false` keeps what the offscreen frame holds on the left (nothing
    /// there changed since the last draw: same texture content, level, mapping and width, no panel shape over it).
    pub recompose: bool,
}

/// The offscreen frame: a texture the compose and panel draws target and the present draw reads.
struct Frame {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
}

/// A window's surface with everything drawn into it.
pub struct WindowSurface {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    frame: Frame,
    /// The frame's format; the present copies the frame when it is the surface's, and draws it otherwise.
    frame_format: wgpu::TextureFormat,
    compose: ViewerBlit,
    present: ViewerBlit,
    egui: egui_wgpu::Renderer,
    /// Whether the frame's view part holds a composed view (false for a new frame, after a resize).
    composed: bool,
}

impl WindowSurface {
    /// Creates a surface for `window` and a device that can present to it (adapter choice as [`Gpu::new`]).
    pub fn open(window: Arc<Window>) -> Result<(Gpu, Self), GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| GpuError::Surface { what: "cannot create a surface for the window", reason: e.to_string() })?;
        let gpu = Gpu::with_instance(instance, Some(&surface))?;
        let size = window.inner_size();
        let mut config = surface.get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1)).ok_or(
            GpuError::Surface { what: "the adapter cannot present to this window", reason: gpu.info.name.clone() },
        )?;
        // egui and the pipeline's 8-bit outputs hold display values: present them without another sRGB encode.
        let caps = surface.get_capabilities(&gpu.adapter);
        if let Some(linear) = caps.formats.iter().find(|f| !f.is_srgb()) {
            config.format = *linear;
        }
        config.present_mode = wgpu::PresentMode::AutoVsync;
        let copied = frame_format(&config, &caps);
        if copied.is_some() {
            config.usage |= wgpu::TextureUsages::COPY_DST;
        }
        let frame_format = copied.unwrap_or(FRAME_FORMAT);
        gpu.scoped("window surface", |d| surface.configure(d, &config))?;
        let frame = Frame::new(&gpu, config.width, config.height, frame_format)?;
        let compose = ViewerBlit::new(&gpu, frame_format)?;
        let present = ViewerBlit::new(&gpu, config.format)?;
        let egui = gpu.scoped("egui renderer", |d| {
            egui_wgpu::Renderer::new(d, frame_format, egui_wgpu::RendererOptions::default())
        })?;
        Ok((gpu, Self { surface, config, frame, frame_format, compose, present, egui, composed: false }))
    }

    /// The surface's size, pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Reconfigures the surface and the frame for a new window size (a zero side is ignored).
    pub fn resize(&mut self, gpu: &Gpu, width: u32, height: u32) -> Result<(), GpuError> {
        if width == 0 || height == 0 {
            return Ok(());
        }
        self.config.width = width;
        self.config.height = height;
        gpu.scoped("window surface", |d| self.surface.configure(d, &self.config))?;
        self.frame = Frame::new(gpu, width, height, self.frame_format)?;
        self.composed = false;
        Ok(())
    }

    /// Draws one window frame: `shown` on the left, the panel over the whole frame, then presents it to `window`
    /// (a lost or outdated surface is reconfigured and the frame skipped).
    pub fn draw(&mut self, gpu: &Gpu, window: &Window, shown: Shown<'_>, panel: PanelDraw<'_>) -> Result<(), GpuError> {
        let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("window") });
        let (width, height) = self.size();
        let view = (0.0, 0.0, shown.width.max(1.0), height as f32);
        // A hover over the panel changes the panel only: the view part of the frame is drawn again only when
        // something over it changed (the panel's draw covers the panel part whole).
        if shown.recompose || !self.composed {
            let source = shown.executor.view(shown.physical, shown.level);
            self.compose.draw(gpu, &mut encoder, source, &self.frame.view, view, shown.mapping)?;
            self.composed = true;
        }
        self.draw_panel(gpu, &mut encoder, panel);
        let surface_texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                gpu.scoped("window surface", |d| self.surface.configure(d, &self.config))?;
                None
            }
            _ => None,
        };
        if let Some(texture) = &surface_texture {
            if self.frame_format == self.config.format {
                let extent = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
                encoder.copy_texture_to_texture(
                    self.frame.texture.as_image_copy(),
                    texture.texture.as_image_copy(),
                    extent,
                );
            } else {
                let target = texture
                    .texture
                    .create_view(&wgpu::TextureViewDescriptor { label: Some("window surface"), ..Default::default() });
                let full = (0.0, 0.0, width as f32, height as f32);
                self.present.draw(gpu, &mut encoder, &self.frame.view, &target, full, ViewMapping::default())?;
            }
        }
        gpu.queue.submit([encoder.finish()]);
        if let Some(texture) = surface_texture {
            window.pre_present_notify();
            gpu.queue.present(texture);
        }
        Ok(())
    }

    /// The panel: egui's texture updates and buffers, its pass over the frame, the textures it freed.
    fn draw_panel(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, panel: PanelDraw<'_>) {
        let (width, height) = self.size();
        let screen = egui_wgpu::ScreenDescriptor { size_in_pixels: [width, height], pixels_per_point: 1.0 };
        for (id, deltas) in &panel.textures.set {
            for delta in deltas {
                self.egui.update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
        self.egui.update_buffers(&gpu.device, &gpu.queue, encoder, panel.primitives, &screen);
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("panel"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.frame.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let mut pass = pass.forget_lifetime();
            self.egui.render(&mut pass, panel.primitives, &screen);
        }
        for id in &panel.textures.free {
            self.egui.free_texture(id);
        }
        // egui insists the deltas were consumed.
        panel.textures.clear();
    }

    /// Reads the composed frame (view + panel) back, as the last [`WindowSurface::draw`] left it.
    pub fn screenshot(&self, gpu: &Gpu) -> Result<TextureData, GpuError> {
        let mut data = super::readback::read_texture(
            gpu,
            &self.frame.texture,
            crate::spec::Format::Rgba8Unorm,
            (0, self.size()),
            "window",
        )?;
        if self.frame_format == wgpu::TextureFormat::Bgra8Unorm {
            data.texels.iter_mut().for_each(|t| t.swap(0, 2));
        }
        Ok(data)
    }
}

impl Frame {
    fn new(gpu: &Gpu, width: u32, height: u32, format: wgpu::TextureFormat) -> Result<Self, GpuError> {
        gpu.scoped("window frame", |d| {
            let texture = d.create_texture(&wgpu::TextureDescriptor {
                label: Some("window frame"),
                size: wgpu::Extent3d { width: width.max(1), height: height.max(1), depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let view =
                texture.create_view(&wgpu::TextureViewDescriptor { label: Some("window frame"), ..Default::default() });
            Self { texture, view }
        })
    }
}
