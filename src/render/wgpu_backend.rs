//! The wgpu backend of [`super`]: one pipeline and, per layer, a uniform buffer, its bind group
//! and a vertex buffer, created once and kept in the renderer's `callback_resources`; each frame
//! a callback carries only its snapshot (uniform and triangles), `prepare` uploads it and `paint`
//! draws it.

use super::{Callback, Layer, Uniforms, Vertex, SHADER};
use eframe::egui;
use eframe::egui_wgpu::{self, wgpu};

struct LayerBuffers {
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    vertices: wgpu::Buffer,
    capacity: u64,
    count: u32,
}

/// GPU resources shared by every frame.
pub struct Resources {
    pipeline: wgpu::RenderPipeline,
    bind_group_layout: wgpu::BindGroupLayout,
    /// Indexed by [`Layer`]; created the first time a layer is drawn.
    layers: Vec<LayerBuffers>,
}

impl Resources {
    /// Creates the pipeline for `target_format` (the layers' buffers come with their first use).
    pub fn new(device: &wgpu::Device, target_format: wgpu::TextureFormat) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("biped scene"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("biped uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: std::num::NonZeroU64::new(
                        std::mem::size_of::<Uniforms>() as u64
                    ),
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("biped scene"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("biped scene"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Unorm8x4],
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target_format,
                    blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self {
            pipeline,
            bind_group_layout: bgl,
            layers: Vec::new(),
        }
    }

    fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        layer: Layer,
        uniforms: &Uniforms,
        vertices: &[Vertex],
    ) {
        while self.layers.len() <= layer.0 {
            let l = LayerBuffers::new(device, &self.bind_group_layout);
            self.layers.push(l);
        }
        let l = &mut self.layers[layer.0];
        queue.write_buffer(&l.uniform, 0, bytemuck::bytes_of(uniforms));
        let n = vertices.len() as u64;
        if n > l.capacity {
            l.capacity = n.next_power_of_two();
            l.vertices = vertex_buffer(device, l.capacity);
        }
        if n > 0 {
            queue.write_buffer(&l.vertices, 0, bytemuck::cast_slice(vertices));
        }
        l.count = n as u32;
    }

    fn paint(&self, layer: Layer, pass: &mut wgpu::RenderPass<'static>) {
        let Some(l) = self.layers.get(layer.0) else {
            return;
        };
        if l.count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &l.bind_group, &[]);
        pass.set_vertex_buffer(0, l.vertices.slice(..));
        pass.draw(0..l.count, 0..1);
    }
}

impl LayerBuffers {
    fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> Self {
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("biped layer uniforms"),
            size: std::mem::size_of::<Uniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("biped uniforms"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let capacity = 4096;
        Self {
            uniform,
            bind_group,
            vertices: vertex_buffer(device, capacity),
            capacity,
            count: 0,
        }
    }
}

fn vertex_buffer(device: &wgpu::Device, capacity: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("biped vertices"),
        size: capacity * std::mem::size_of::<Vertex>() as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// Installs the resources in eframe's wgpu renderer (call once at start-up).
pub fn install(render_state: &egui_wgpu::RenderState) {
    let res = Resources::new(&render_state.device, render_state.target_format);
    render_state.renderer.write().callback_resources.insert(res);
}

impl egui_wgpu::CallbackTrait for Callback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(r) = resources.get_mut::<Resources>() {
            r.prepare(device, queue, self.layer, &self.uniforms, &self.vertices);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(r) = resources.get::<Resources>() {
            r.paint(self.layer, pass);
        }
    }
}
