//! What the GPU renderer builds once per model: the shader module (the
//! WGSL files of `shaders/`, concatenated), the bind group layouts, the
//! splat storage (split across bindings where a model exceeds the
//! adapter's limit) and the render pipelines of the passes.
use asplat_render::PackedScene;
use glam::Vec3;

/// The shader module's source: `shaders/*.wgsl` in the order
/// `common.wgsl`'s header gives.
pub(crate) const SHADER: &str = concat!(
    include_str!("shaders/common.wgsl"),
    include_str!("shaders/quad.wgsl"),
    include_str!("shaders/roots.wgsl"),
    include_str!("shaders/intersect.wgsl"),
    include_str!("shaders/depth_pass.wgsl"),
    include_str!("shaders/accum_pass.wgsl"),
    include_str!("shaders/final_pass.wgsl"),
    include_str!("shaders/lines.wgsl"),
);

pub(crate) const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Headless colour target: unorm, no sRGB curve, like the CPU's bytes.
pub(crate) const COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
pub(crate) const NORMAL: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;

/// Floats per splat before its coefficients in the storage layout of
/// `shaders/common.wgsl`: o, R, u, H, n, the packed colour and the clip
/// line (a, b, d).
pub(crate) const HEADER: usize = 15;

/// The bits of `Uniforms.flags`; `shaders/common.wgsl` declares the same
/// constants by the same names (checked by a test).
pub mod flags {
    /// Blend overlapping splats (pass 2 keeps every hit within δ).
    pub const BLEND: u32 = 1;
    /// Skip back-facing splats.
    pub const CULL: u32 = 2;
    /// Splats carry their own colours.
    pub const COLORS: u32 = 4;
    /// Draw disc rims dark (viewer).
    pub const OUTLINES: u32 = 8;
    /// Every flag with its WGSL name.
    pub const ALL: [(&str, u32); 4] = [
        ("BLEND", BLEND),
        ("CULL", CULL),
        ("COLORS", COLORS),
        ("OUTLINES", OUTLINES),
    ];
}

/// The splats as the shader stores them: a flat f32 array, HEADER + K
/// floats each (K coefficients of the scene's degree); never empty (one
/// zero splat stands in for none, as a binding cannot be empty).
pub(crate) fn storage_data(scene: &PackedScene, ncoef: usize) -> Vec<f32> {
    let stride = HEADER + ncoef;
    let mut data: Vec<f32> = Vec::with_capacity(scene.len().max(1) * stride);
    for p in &scene.splats {
        let rgb = (p.color * 255.0)
            .round()
            .clamp(Vec3::ZERO, Vec3::splat(255.0));
        let bits = rgb.x as u32 | (rgb.y as u32) << 8 | (rgb.z as u32) << 16 | 255 << 24;
        data.extend_from_slice(&[p.origin.x, p.origin.y, p.origin.z, p.r]);
        data.extend_from_slice(&[p.u.x, p.u.y, p.u.z, p.hb]);
        data.extend_from_slice(&[p.n.x, p.n.y, p.n.z, f32::from_bits(bits)]);
        data.extend_from_slice(&p.clip);
        data.extend_from_slice(&p.c[..ncoef]);
    }
    if data.is_empty() {
        data.resize(stride, 0.0);
    }
    data
}

/// The bind group layouts: group 0 (uniforms and one storage chunk of
/// splats) and group 1 of the final pass (the two accumulators).
pub(crate) struct Layouts {
    pub splat_data: wgpu::BindGroupLayout,
    pub accum: wgpu::BindGroupLayout,
}

impl Layouts {
    pub fn new(device: &wgpu::Device) -> Self {
        let vf = wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT;
        let buffer_entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: vf,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let splat_data = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("splat data"),
            entries: &[
                buffer_entry(0, wgpu::BufferBindingType::Uniform),
                buffer_entry(1, wgpu::BufferBindingType::Storage { read_only: true }),
            ],
        });
        let tex_entry = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: false },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let accum = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("accumulators"),
            entries: &[tex_entry(0), tex_entry(1)],
        });
        Self { splat_data, accum }
    }
}

/// One storage buffer of splats and its bind group.
pub(crate) struct Chunk {
    pub group: wgpu::BindGroup,
    pub count: u32,
}

/// Uploads `data` (`count` splats of `stride` floats) in chunks no bigger
/// than the adapter's largest storage binding.
pub(crate) fn upload_chunks(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniforms: &wgpu::Buffer,
    data: &[f32],
    stride: usize,
    count: u32,
) -> Vec<Chunk> {
    let limit = device.limits().max_storage_buffer_binding_size;
    let per_chunk = ((limit / (4 * stride as u64)) as usize).max(1);
    data.chunks(per_chunk * stride)
        .map(|part| {
            let buf = wgpu::util::DeviceExt::create_buffer_init(
                device,
                &wgpu::util::BufferInitDescriptor {
                    label: Some("splats"),
                    contents: bytemuck::cast_slice(part),
                    usage: wgpu::BufferUsages::STORAGE,
                },
            );
            let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("splat data"),
                layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: uniforms.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: buf.as_entire_binding(),
                    },
                ],
            });
            Chunk {
                group,
                count: if count == 0 {
                    0
                } else {
                    (part.len() / stride) as u32
                },
            }
        })
        .collect()
}

/// Additive blending of the accumulators.
fn accum_blend() -> wgpu::BlendState {
    let add = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    };
    wgpu::BlendState {
        color: add,
        alpha: add,
    }
}

/// The render pipelines of the headless frame (a window adds its own
/// final pass through [`final_pipeline`]).
pub(crate) struct Pipelines {
    pub module: wgpu::ShaderModule,
    pub final_layout: wgpu::PipelineLayout,
    pub accum_format: wgpu::TextureFormat,
    pub depth_pass: wgpu::RenderPipeline,
    pub accum_pass: wgpu::RenderPipeline,
    pub nearest_pass: wgpu::RenderPipeline,
    pub final_headless: wgpu::RenderPipeline,
}

impl Pipelines {
    pub fn new(device: &wgpu::Device, layouts: &Layouts) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("splats.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let splat_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("splat passes"),
            bind_group_layouts: &[Some(&layouts.splat_data)],
            immediate_size: 0,
        });
        let final_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("final pass"),
            bind_group_layouts: &[Some(&layouts.splat_data), Some(&layouts.accum)],
            immediate_size: 0,
        });
        // f16 accumulators where the adapter cannot blend f32 targets
        let accum_format = if device
            .features()
            .contains(wgpu::Features::FLOAT32_BLENDABLE)
        {
            wgpu::TextureFormat::Rgba32Float
        } else {
            wgpu::TextureFormat::Rgba16Float
        };
        let splat = SplatPipeline {
            device,
            module: &module,
            layout: &splat_layout,
        };
        let depth_pass = splat.build(
            "pass 1: offset depth",
            "fs_depth",
            true,
            wgpu::CompareFunction::Less,
            &[],
        );
        let accum_target = Some(wgpu::ColorTargetState {
            format: accum_format,
            blend: Some(accum_blend()),
            write_mask: wgpu::ColorWrites::ALL,
        });
        let accum_targets = [accum_target.clone(), accum_target];
        // blending keeps every hit no farther than the offset depth; without
        // it only the nearest hit, which pass 1 wrote exactly
        let accum_pass = splat.build(
            "pass 2: accumulate",
            "fs_accum",
            false,
            wgpu::CompareFunction::LessEqual,
            &accum_targets,
        );
        let nearest_pass = splat.build(
            "pass 2: nearest",
            "fs_accum",
            false,
            wgpu::CompareFunction::Equal,
            &accum_targets,
        );
        let plain = |format| {
            Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        };
        let final_headless = final_pipeline(
            device,
            &module,
            &final_layout,
            "fs_final",
            &[plain(COLOR), plain(NORMAL)],
            false,
        );
        Self {
            module,
            final_layout,
            accum_format,
            depth_pass,
            accum_pass,
            nearest_pass,
            final_headless,
        }
    }
}

/// Builds the pipelines of the splat passes: instanced quads (`vs_splat`)
/// with one fragment entry each.
struct SplatPipeline<'a> {
    device: &'a wgpu::Device,
    module: &'a wgpu::ShaderModule,
    layout: &'a wgpu::PipelineLayout,
}

impl SplatPipeline<'_> {
    fn build(
        &self,
        label: &str,
        fs: &str,
        write: bool,
        compare: wgpu::CompareFunction,
        targets: &[Option<wgpu::ColorTargetState>],
    ) -> wgpu::RenderPipeline {
        self.device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(self.layout),
                vertex: wgpu::VertexState {
                    module: self.module,
                    entry_point: Some("vs_splat"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleStrip,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH,
                    depth_write_enabled: Some(write),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: self.module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets,
                }),
                multiview_mask: None,
                cache: None,
            })
    }
}

/// A full-screen final-pass pipeline of fragment entry `entry`.
pub(crate) fn final_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    entry: &str,
    targets: &[Option<wgpu::ColorTargetState>],
    depth_attached: bool,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(entry),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_full"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        // a window's final pass keeps the depth attached (read-only)
        // for the overlays drawn after it
        depth_stencil: depth_attached.then(|| wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(false),
            depth_compare: Some(wgpu::CompareFunction::Always),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            targets,
        }),
        multiview_mask: None,
        cache: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wgsl_declares_the_flags_rust_writes() {
        for (name, bit) in flags::ALL {
            let decl = format!("const {name}: u32 = {bit}u;");
            assert!(SHADER.contains(&decl), "shaders/common.wgsl lacks `{decl}`");
        }
        let bits: u32 = flags::ALL.iter().map(|f| f.1).sum();
        assert_eq!(bits.count_ones(), flags::ALL.len() as u32, "flags overlap");
    }
}
