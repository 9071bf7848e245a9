//! The two-pass GPU splat renderer (paper §3–4, SPEC §5) and its targets.
//!
//! Splats are packed once ([`asplat_render::PackedScene`], the CPU's own
//! packing) into a storage buffer and drawn as instanced screen quads;
//! `shaders/` holds the passes, [`crate::pipelines`] builds them. Per frame
//! only the uniforms change.
use crate::context::GpuContext;
use crate::pipelines::{
    final_pipeline, flags, storage_data, upload_chunks, Chunk, Layouts, Pipelines, COLOR, DEPTH,
    HEADER, NORMAL,
};
use crate::GpuError;
use asplat_core::SplatSet;
use asplat_render::scene::SceneBounds;
use asplat_render::{Camera, Image, PackedScene, RenderConfig};
use glam::Vec3;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Uniforms {
    eye: [f32; 3],
    delta: f32,
    forward: [f32; 3],
    inv_s2: f32,
    right: [f32; 3],
    tan_half: f32,
    up: [f32; 3],
    aspect: f32,
    size: [f32; 2],
    znear: f32,
    zfar: f32,
    base_color: [f32; 3],
    flags: u32,
    degree: u32,
    normal_len: f32,
    stride: u32,
    ncoef: u32,
}

/// Viewer extras on top of [`RenderConfig`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Overlays {
    /// Draw each disc's rim dark.
    pub outlines: bool,
    /// Draw each splat's normal as a line of this many radii (0 = off).
    pub normal_len: f32,
}

/// What one headless frame cost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GpuFrame {
    /// Wall-clock milliseconds from encoding to the GPU's completion.
    pub wall_ms: f64,
    /// GPU milliseconds between the first pass's start and the last's end
    /// (timestamp queries), where the adapter has them.
    pub gpu_ms: Option<f64>,
}

struct Targets {
    size: (u32, u32),
    depth: wgpu::Texture,
    depth_view: wgpu::TextureView,
    accum_color_view: wgpu::TextureView,
    accum_normal_view: wgpu::TextureView,
    accum_group: wgpu::BindGroup,
    /// headless outputs
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    normal: wgpu::Texture,
    normal_view: wgpu::TextureView,
}

struct Timer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    period_ns: f32,
}

impl Timer {
    /// Timestamp queries around the frame, where the adapter has them.
    fn new(ctx: &GpuContext) -> Option<Self> {
        let device = &ctx.device;
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
            .then(|| Timer {
                set: device.create_query_set(&wgpu::QuerySetDescriptor {
                    label: Some("frame timestamps"),
                    ty: wgpu::QueryType::Timestamp,
                    count: 2,
                }),
                resolve: buffer(
                    "timestamps",
                    wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                ),
                read: buffer(
                    "timestamps readback",
                    wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                ),
                period_ns: ctx.queue.get_timestamp_period(),
            })
    }
}

/// The GPU splat renderer: one model on one device.
pub struct GpuRenderer {
    ctx: Arc<GpuContext>,
    degree: usize,
    has_color: bool,
    count: u32,
    bounds: SceneBounds,
    /// bounding-sphere radius of the splats (their discs included)
    radius: f32,
    stride: u32,
    ncoef: u32,
    uniforms: wgpu::Buffer,
    chunks: Vec<Chunk>,
    layouts: Layouts,
    pipes: Pipelines,
    final_window: HashMap<wgpu::TextureFormat, (wgpu::RenderPipeline, wgpu::RenderPipeline)>,
    targets: Option<Targets>,
    timer: Option<Timer>,
}

impl GpuRenderer {
    /// Uploads `set` and builds the pipelines.
    pub fn new(ctx: Arc<GpuContext>, set: &SplatSet) -> Result<Self, GpuError> {
        let device = &ctx.device;
        let scene = PackedScene::new(set);
        let ncoef = asplat_core::poly::num_coeffs(set.degree);
        let stride = HEADER + ncoef;
        let data = storage_data(&scene, ncoef);
        let count = scene.len() as u32;
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("uniforms"),
            size: std::mem::size_of::<Uniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layouts = Layouts::new(device);
        let chunks = upload_chunks(device, &layouts.splat_data, &uniforms, &data, stride, count);
        drop(data);
        let pipes = Pipelines::new(device, &layouts);
        let timer = Timer::new(&ctx);
        let (lo, hi) = set.bbox();
        let max_r = scene.splats.iter().map(|p| p.r).fold(0.0f32, f32::max);
        Ok(Self {
            degree: set.degree,
            has_color: set.has_color,
            count,
            bounds: scene.bounds,
            radius: (hi - lo).length() * 0.5 + 2.0 * max_r,
            stride: stride as u32,
            ncoef: ncoef as u32,
            uniforms,
            chunks,
            layouts,
            pipes,
            final_window: HashMap::new(),
            targets: None,
            timer,
            ctx,
        })
    }

    /// The window pipelines (final pass, normal lines) for `format`.
    fn window_pipelines(
        &mut self,
        format: wgpu::TextureFormat,
    ) -> &(wgpu::RenderPipeline, wgpu::RenderPipeline) {
        let device = &self.ctx.device;
        let (module, layout) = (&self.pipes.module, &self.pipes.final_layout);
        self.final_window.entry(format).or_insert_with(|| {
            let target = [Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })];
            let fin = final_pipeline(device, module, layout, "fs_final_color", &target, true);
            let lines = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("normal lines"),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module,
                    entry_point: Some("vs_normal"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::LineList,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH,
                    depth_write_enabled: Some(false),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module,
                    entry_point: Some("fs_line"),
                    compilation_options: Default::default(),
                    targets: &target,
                }),
                multiview_mask: None,
                cache: None,
            });
            (fin, lines)
        })
    }

    /// The device context.
    pub fn context(&self) -> &Arc<GpuContext> {
        &self.ctx
    }

    /// Number of splats.
    pub fn len(&self) -> usize {
        self.count as usize
    }

    /// True when there are no splats.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Polynomial degree of the splats.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// The δ used for `cam` under `cfg` (as the CPU renderer's).
    pub fn delta(&self, cam: &Camera, cfg: &RenderConfig) -> f32 {
        self.bounds.delta(cam, cfg)
    }

    fn ensure_targets(&mut self, w: u32, h: u32) {
        if self.targets.as_ref().is_some_and(|t| t.size == (w, h)) {
            return;
        }
        let device = &self.ctx.device;
        let tex = |label, format, usage| texture_2d(device, label, (w, h), format, usage);
        use wgpu::TextureUsages as Tu;
        let depth = tex("depth", DEPTH, Tu::RENDER_ATTACHMENT | Tu::COPY_SRC);
        let ac = tex(
            "accum colour",
            self.pipes.accum_format,
            Tu::RENDER_ATTACHMENT | Tu::TEXTURE_BINDING,
        );
        let an = tex(
            "accum normal",
            self.pipes.accum_format,
            Tu::RENDER_ATTACHMENT | Tu::TEXTURE_BINDING,
        );
        let color = tex("colour", COLOR, Tu::RENDER_ATTACHMENT | Tu::COPY_SRC);
        let normal = tex("normal", NORMAL, Tu::RENDER_ATTACHMENT | Tu::COPY_SRC);
        let view = |t: &wgpu::Texture| t.create_view(&Default::default());
        let (acv, anv) = (view(&ac), view(&an));
        let accum_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("accumulators"),
            layout: &self.layouts.accum,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&acv),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&anv),
                },
            ],
        });
        self.targets = Some(Targets {
            size: (w, h),
            depth_view: view(&depth),
            depth,
            accum_color_view: acv,
            accum_normal_view: anv,
            accum_group,
            color_view: view(&color),
            color,
            normal_view: view(&normal),
            normal,
        });
    }

    /// The depth range of the frame: the model's bounding sphere (with
    /// room for δ), clipped in front of the eye.
    fn depth_range(&self, cam: &Camera, delta: f32) -> (f32, f32) {
        let dc = (self.bounds.center - cam.eye).dot(cam.forward);
        let far = (dc + self.radius) * (1.0 + delta) * 1.01 + 1e-6;
        let near = (dc - self.radius).max(far * 1e-5);
        (near, far)
    }

    fn write_uniforms(&self, cam: &Camera, cfg: &RenderConfig, over: &Overlays) -> f32 {
        let delta = self.delta(cam, cfg);
        let (znear, zfar) = self.depth_range(cam, delta);
        let bits = [
            (cfg.blend, flags::BLEND),
            (cfg.cull_back, flags::CULL),
            (self.has_color, flags::COLORS),
            (over.outlines, flags::OUTLINES),
        ]
        .iter()
        .filter(|f| f.0)
        .fold(0u32, |a, f| a | f.1);
        let u = Uniforms {
            eye: cam.eye.to_array(),
            delta,
            forward: cam.forward.to_array(),
            inv_s2: 1.0 / (cfg.blend_width * cfg.blend_width),
            right: cam.right.to_array(),
            tan_half: cam.tan_half,
            up: cam.up.to_array(),
            aspect: cam.width as f32 / cam.height as f32,
            size: [cam.width as f32, cam.height as f32],
            znear,
            zfar,
            base_color: cfg.base_color.to_array(),
            flags: bits,
            degree: self.degree as u32,
            normal_len: over.normal_len,
            stride: self.stride,
            ncoef: self.ncoef,
        };
        self.ctx
            .queue
            .write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&u));
        delta
    }

    /// Records passes 1 and 2 into `enc` (targets sized for `cam`).
    fn encode_splats(&self, enc: &mut wgpu::CommandEncoder, cfg: &RenderConfig, timed: bool) {
        let t = self
            .targets
            .as_ref()
            .expect("targets are made before encoding");
        let ts = |begin: bool| {
            self.timer
                .as_ref()
                .filter(|_| timed)
                .map(|tm| wgpu::RenderPassTimestampWrites {
                    query_set: &tm.set,
                    beginning_of_pass_write_index: begin.then_some(0),
                    end_of_pass_write_index: (!begin).then_some(1),
                })
        };
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("pass 1"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: ts(true),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipes.depth_pass);
            self.draw_chunks(&mut pass, 4);
        }
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("pass 2"),
            color_attachments: &[cleared(&t.accum_color_view), cleared(&t.accum_normal_view)],
            depth_stencil_attachment: read_only(&t.depth_view),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(if cfg.blend {
            &self.pipes.accum_pass
        } else {
            &self.pipes.nearest_pass
        });
        self.draw_chunks(&mut pass, 4);
    }

    /// Draws every chunk's splats, `verts` vertices per instance.
    fn draw_chunks(&self, pass: &mut wgpu::RenderPass<'_>, verts: u32) {
        for c in &self.chunks {
            if c.count > 0 {
                pass.set_bind_group(0, &c.group, &[]);
                pass.draw(0..verts, 0..c.count);
            }
        }
    }

    /// Renders one frame offscreen and waits for it; read it with
    /// [`Self::read_image`].
    pub fn render(&mut self, cam: &Camera, cfg: &RenderConfig) -> Result<GpuFrame, GpuError> {
        let start = Instant::now();
        self.ensure_targets(cam.width, cam.height);
        self.write_uniforms(cam, cfg, &Overlays::default());
        let device = &self.ctx.device;
        let mut enc = device.create_command_encoder(&Default::default());
        self.encode_splats(&mut enc, cfg, true);
        let t = self.targets.as_ref().expect("made above");
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("final"),
                color_attachments: &[cleared(&t.color_view), cleared(&t.normal_view)],
                depth_stencil_attachment: None,
                timestamp_writes: self
                    .timer
                    .as_ref()
                    .map(|tm| wgpu::RenderPassTimestampWrites {
                        query_set: &tm.set,
                        beginning_of_pass_write_index: None,
                        end_of_pass_write_index: Some(1),
                    }),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipes.final_headless);
            pass.set_bind_group(0, &self.chunks[0].group, &[]);
            pass.set_bind_group(1, &t.accum_group, &[]);
            pass.draw(0..3, 0..1);
        }
        if let Some(tm) = &self.timer {
            enc.resolve_query_set(&tm.set, 0..2, &tm.resolve, 0);
            enc.copy_buffer_to_buffer(&tm.resolve, 0, &tm.read, 0, 16);
        }
        self.ctx.queue.submit([enc.finish()]);
        let gpu_ms = match &self.timer {
            Some(tm) => {
                let raw = read_buffer(device, &tm.read, 16)?;
                let a = u64::from_le_bytes(raw[0..8].try_into().expect("8 bytes"));
                let b = u64::from_le_bytes(raw[8..16].try_into().expect("8 bytes"));
                Some(b.wrapping_sub(a) as f64 * tm.period_ns as f64 * 1e-6)
            }
            None => {
                wait(device)?;
                None
            }
        };
        Ok(GpuFrame {
            wall_ms: start.elapsed().as_secs_f64() * 1e3,
            gpu_ms,
        })
    }

    /// Reads the last [`Self::render`] into `img`: colour always, depth
    /// and normals when asked (they cost a copy each).
    pub fn read_image(
        &self,
        cam: &Camera,
        cfg: &RenderConfig,
        img: &mut Image,
        depth: bool,
        normals: bool,
    ) -> Result<(), GpuError> {
        let t = self
            .targets
            .as_ref()
            .ok_or_else(|| GpuError::Device("nothing rendered yet".into()))?;
        let (w, h) = t.size;
        let n = w as usize * h as usize;
        *img = Image::new(w, h);
        let rgba = read_texture(&self.ctx, &t.color, 4, wgpu::TextureAspect::All)?;
        for i in 0..n {
            img.rgb[3 * i..3 * i + 3].copy_from_slice(&rgba[4 * i..4 * i + 3]);
        }
        let covered = |i: usize| img.rgb[3 * i..3 * i + 3] != [0, 0, 0];
        let cov: Vec<bool> = (0..n).map(covered).collect();
        if depth {
            let delta = self.delta(cam, cfg);
            let (znear, zfar) = self.depth_range(cam, delta);
            let raw = read_texture(&self.ctx, &t.depth, 4, wgpu::TextureAspect::DepthOnly)?;
            let push = if cfg.blend { 1.0 + delta } else { 1.0 };
            for i in 0..n {
                if cov[i] {
                    let d = f32::from_le_bytes(raw[4 * i..4 * i + 4].try_into().expect("4 bytes"));
                    img.depth[i] = (znear + d * (zfar - znear)) / push;
                }
            }
        } else {
            for i in 0..n {
                if cov[i] {
                    img.depth[i] = 1.0;
                }
            }
        }
        if normals {
            let raw = read_texture(&self.ctx, &t.normal, 8, wgpu::TextureAspect::All)?;
            let half: &[u16] = bytemuck::cast_slice(&raw);
            for i in 0..n {
                if cov[i] {
                    let f = |k: usize| f16_to_f32(half[4 * i + k]);
                    img.normal[i] = Vec3::new(f(0), f(1), f(2)).normalize_or_zero();
                }
            }
        }
        Ok(())
    }

    /// Records a whole frame for a window: passes 1–2 into the renderer's
    /// own targets, then the final pass (and the overlays) into `view`, a
    /// texture of `format` the size of `cam`.
    pub fn encode_to_view(
        &mut self,
        enc: &mut wgpu::CommandEncoder,
        cam: &Camera,
        cfg: &RenderConfig,
        over: &Overlays,
        view: &wgpu::TextureView,
        format: wgpu::TextureFormat,
    ) {
        self.ensure_targets(cam.width, cam.height);
        self.write_uniforms(cam, cfg, over);
        self.encode_splats(enc, cfg, false);
        self.window_pipelines(format);
        let (fin, lines) = &self.final_window[&format];
        let t = self.targets.as_ref().expect("made above");
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("final (window)"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: read_only(&t.depth_view),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(fin);
        pass.set_bind_group(0, &self.chunks[0].group, &[]);
        pass.set_bind_group(1, &t.accum_group, &[]);
        pass.draw(0..3, 0..1);
        if over.normal_len > 0.0 {
            pass.set_pipeline(lines);
            self.draw_chunks(&mut pass, 2);
        }
    }
}

impl GpuRenderer {
    /// What a window shows (window background and overlays included), as
    /// RGB8 rows: the viewer's screenshot.
    pub fn snapshot(
        &mut self,
        cam: &Camera,
        cfg: &RenderConfig,
        over: &Overlays,
    ) -> Result<Vec<u8>, GpuError> {
        let tex = texture_2d(
            &self.ctx.device,
            "snapshot",
            (cam.width, cam.height),
            COLOR,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let view = tex.create_view(&Default::default());
        let mut enc = self.ctx.device.create_command_encoder(&Default::default());
        self.encode_to_view(&mut enc, cam, cfg, over, &view, COLOR);
        self.ctx.queue.submit([enc.finish()]);
        let rgba = read_texture(&self.ctx, &tex, 4, wgpu::TextureAspect::All)?;
        Ok(rgba
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect())
    }
}

/// A plain 2D texture (one mip level, one sample).
pub fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// A colour attachment cleared to transparent black and stored.
fn cleared(view: &wgpu::TextureView) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            store: wgpu::StoreOp::Store,
        },
    })
}

/// The depth buffer attached read-only (tested against, never written).
fn read_only(view: &wgpu::TextureView) -> Option<wgpu::RenderPassDepthStencilAttachment<'_>> {
    Some(wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: None,
        stencil_ops: None,
    })
}

fn wait(device: &wgpu::Device) -> Result<(), GpuError> {
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| GpuError::Device(e.to_string()))
}

fn read_buffer(device: &wgpu::Device, buf: &wgpu::Buffer, len: u64) -> Result<Vec<u8>, GpuError> {
    let slice = buf.slice(0..len);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    wait(device)?;
    rx.recv()
        .map_err(|e| GpuError::Device(e.to_string()))?
        .map_err(|e| GpuError::Device(e.to_string()))?;
    let out = slice
        .get_mapped_range()
        .map_err(|e| GpuError::Device(e.to_string()))?
        .to_vec();
    buf.unmap();
    Ok(out)
}

/// Copies a whole 2D texture of `bpp` bytes per pixel to the host, rows
/// unpadded.
pub(crate) fn read_texture(
    ctx: &GpuContext,
    tex: &wgpu::Texture,
    bpp: u32,
    aspect: wgpu::TextureAspect,
) -> Result<Vec<u8>, GpuError> {
    let (w, h) = (tex.width(), tex.height());
    let row = w * bpp;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buf = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: padded as u64 * h as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture: tex,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(h),
            },
        },
        tex.size(),
    );
    ctx.queue.submit([enc.finish()]);
    let raw = read_buffer(&ctx.device, &buf, padded as u64 * h as u64)?;
    let mut out = Vec::with_capacity((row * h) as usize);
    for y in 0..h as usize {
        out.extend_from_slice(&raw[y * padded as usize..y * padded as usize + row as usize]);
    }
    Ok(out)
}

/// IEEE half to f32 (normals come back as f16).
fn f16_to_f32(h: u16) -> f32 {
    let s = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let e = ((h >> 10) & 0x1f) as i32;
    let m = (h & 0x3ff) as f32;
    s * match e {
        0 => m * (2.0f32).powi(-24),
        31 => f32::INFINITY,
        _ => (1.0 + m / 1024.0) * (2.0f32).powi(e - 15),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn halves_decode() {
        assert_eq!(super::f16_to_f32(0x3c00), 1.0);
        assert_eq!(super::f16_to_f32(0xc000), -2.0);
        assert_eq!(super::f16_to_f32(0x3800), 0.5);
        assert_eq!(super::f16_to_f32(0), 0.0);
        assert!((super::f16_to_f32(0x3555) - 1.0 / 3.0).abs() < 1e-3);
    }
}
