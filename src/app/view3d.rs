//! The 3D view: the geometry of [`super::scene`] drawn with wgpu through an
//! egui paint callback (opaque triangles, lines, then translucent triangles
//! without depth writes), into egui's own render pass and depth buffer.

use super::scene::{Mesh, Vertex};
use eframe::egui;
use eframe::egui_wgpu::{self, wgpu};
use glam::Mat4;
use std::sync::Arc;

/// The depth buffer eframe is asked for (bits); the pipelines match it.
pub const DEPTH_BITS: u8 = 24;

const SHADER: &str = r#"
struct U { view_proj: mat4x4<f32> };
@group(0) @binding(0) var<uniform> u: U;
struct VOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) color: vec4<f32>,
};
@vertex
fn vs(@location(0) p: vec3<f32>, @location(1) c: vec4<f32>) -> VOut {
    var o: VOut;
    o.pos = u.view_proj * vec4<f32>(p, 1.0);
    o.color = c;
    return o;
}
@fragment
fn fs(v: VOut) -> @location(0) vec4<f32> {
    return v.color;
}
"#;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuVertex {
    pos: [f32; 3],
    color: [f32; 4],
}

/// The GPU side, kept in egui-wgpu's callback resources.
struct Resources {
    tri_pipe: wgpu::RenderPipeline,
    line_pipe: wgpu::RenderPipeline,
    glass_pipe: wgpu::RenderPipeline,
    bind: wgpu::BindGroup,
    uniform: wgpu::Buffer,
    vbuf: wgpu::Buffer,
    vcap: u64,
    counts: [u32; 3],
}

/// Create the pipelines once (from the app's creation context).
pub fn init(rs: &egui_wgpu::RenderState) {
    let device = &rs.device;
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("quadlab scene"),
        source: wgpu::ShaderSource::Wgsl(SHADER.into()),
    });
    let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("quadlab scene"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("quadlab scene"),
        bind_group_layouts: &[Some(&bgl)],
        immediate_size: 0,
    });
    let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
    let depth_format = egui_wgpu::depth_format_from_bits(DEPTH_BITS, 0);
    let make = |topology: wgpu::PrimitiveTopology, glass: bool| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("quadlab scene"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<GpuVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attrs,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: depth_format.map(|format| wgpu::DepthStencilState {
                format,
                depth_write_enabled: Some(!glass),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: rs.target_format,
                    blend: Some(if glass {
                        wgpu::BlendState::ALPHA_BLENDING
                    } else {
                        wgpu::BlendState::REPLACE
                    }),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    };
    let tri_pipe = make(wgpu::PrimitiveTopology::TriangleList, false);
    let line_pipe = make(wgpu::PrimitiveTopology::LineList, false);
    let glass_pipe = make(wgpu::PrimitiveTopology::TriangleList, true);
    let uniform = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("quadlab scene uniform"),
        size: 64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("quadlab scene"),
        layout: &bgl,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
    });
    let vcap = 64 * 1024;
    let vbuf = new_vbuf(device, vcap);
    rs.renderer.write().callback_resources.insert(Resources {
        tri_pipe,
        line_pipe,
        glass_pipe,
        bind,
        uniform,
        vbuf,
        vcap,
        counts: [0; 3],
    });
}

fn new_vbuf(device: &wgpu::Device, size: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("quadlab scene vertices"),
        size,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// One frame of the scene.
struct SceneCallback {
    mesh: Arc<Mesh>,
    view_proj: Mat4,
}

fn to_gpu(v: &Vertex) -> GpuVertex {
    GpuVertex {
        pos: v.pos,
        color: v.color,
    }
}

impl egui_wgpu::CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let Some(r) = resources.get_mut::<Resources>() else {
            return Vec::new();
        };
        let m = &self.mesh;
        let data: Vec<GpuVertex> = m
            .tris
            .iter()
            .chain(&m.lines)
            .chain(&m.glass)
            .map(to_gpu)
            .collect();
        let bytes: &[u8] = bytemuck::cast_slice(&data);
        let need = (bytes.len() as u64).max(16);
        if need > r.vcap {
            let cap = need.next_power_of_two();
            r.vbuf = new_vbuf(device, cap);
            r.vcap = cap;
        }
        if !bytes.is_empty() {
            queue.write_buffer(&r.vbuf, 0, bytes);
        }
        queue.write_buffer(
            &r.uniform,
            0,
            bytemuck::cast_slice(&self.view_proj.to_cols_array()),
        );
        r.counts = [
            m.tris.len() as u32,
            m.lines.len() as u32,
            m.glass.len() as u32,
        ];
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        let Some(r) = resources.get::<Resources>() else {
            return;
        };
        let [nt, nl, ng] = r.counts;
        pass.set_bind_group(0, &r.bind, &[]);
        pass.set_vertex_buffer(0, r.vbuf.slice(..));
        if nt > 0 {
            pass.set_pipeline(&r.tri_pipe);
            pass.draw(0..nt, 0..1);
        }
        if nl > 0 {
            pass.set_pipeline(&r.line_pipe);
            pass.draw(nt..nt + nl, 0..1);
        }
        if ng > 0 {
            pass.set_pipeline(&r.glass_pipe);
            pass.draw(nt + nl..nt + nl + ng, 0..1);
        }
    }
}

/// Paint `mesh` into `rect` seen through `view_proj`.
pub fn paint(ui: &mut egui::Ui, rect: egui::Rect, mesh: Arc<Mesh>, view_proj: Mat4) {
    ui.painter().add(egui_wgpu::Callback::new_paint_callback(
        rect,
        SceneCallback { mesh, view_proj },
    ));
}
