//! Our own drawing, as egui paint callbacks: the walker scene, the phase plot and the lines and
//! grids of the live plots. [`geometry`] builds flat-coloured triangles on the CPU; a backend
//! uploads them and draws them with one trivial shader (a position transform and a colour).
//!
//! Two backends, one per eframe renderer, with the same vertex format and uniform:
//! - [`wgpu_backend`]: WebGPU in the browser and every native backend (`shaders/scene.wgsl`),
//!   following egui's `custom3d_wgpu` demo;
//! - [`gl_backend`] (browser only): WebGL2 through eframe's glow renderer (`shaders/scene.vert`,
//!   `shaders/scene.frag`). In software rendering (SwiftShader) wgpu's WebGL2 path costs about
//!   twice a plain WebGL2 page before drawing anything (it renders into its own texture and
//!   copies it into the canvas at present) and shades egui's triangles several times slower than
//!   glow does, so WebGL2 browsers get glow (see README, "Performance").
//!
//! Large areas are cheap here and expensive in egui's textured, dithered shader: fills and dense
//! lines are drawn through this module, egui draws text, widgets and thin outlines.

pub mod geometry;
#[cfg(target_arch = "wasm32")]
pub mod gl_backend;
pub mod traces;
pub mod wgpu_backend;

use eframe::egui;
use std::sync::Arc;

/// The WGSL shader, compiled into the binary.
pub const SHADER: &str = include_str!("../../shaders/scene.wgsl");
/// The GLSL ES 3.00 vertex shader of the WebGL2 backend (the same transform as [`SHADER`]).
pub const GL_VERTEX_SHADER: &str = include_str!("../../shaders/scene.vert");
/// The GLSL ES 3.00 fragment shader of the WebGL2 backend.
pub const GL_FRAGMENT_SHADER: &str = include_str!("../../shaders/scene.frag");

/// One vertex: position in world units relative to the camera, premultiplied RGBA (8 bits a
/// channel, read as normalised floats: 12 bytes a vertex, half of what f32 colours take; the
/// vertices cross into the GPU process every frame).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position, world units relative to the view centre.
    pub pos: [f32; 2],
    /// Premultiplied colour, gamma-encoded (as egui's `Color32`).
    pub color: [u8; 4],
}

/// Mirrors `Uniforms` in scene.wgsl: `scale` at offset 0, `offset` at offset 8; 16 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Uniforms {
    /// World units → normalised device coordinates.
    pub scale: [f32; 2],
    /// Translation in normalised device coordinates.
    pub offset: [f32; 2],
}

/// Which drawing a callback holds. Each layer has buffers of its own, so every callback of one
/// frame keeps its triangles until it is painted (wgpu uploads all callbacks before painting).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Layer(pub usize);

impl Layer {
    /// The walker, terrain, forces and swing path.
    pub const SCENE: Layer = Layer(0);
    /// The phase plot of the hip's horizontal motion.
    pub const PHASE: Layer = Layer(1);
    /// The `i`-th live plot (its grid and lines).
    pub const fn plot(i: usize) -> Layer {
        Layer(2 + i)
    }
}

/// A frame's drawing for one layer.
pub struct Callback {
    /// Which buffers.
    pub layer: Layer,
    /// View transform.
    pub uniforms: Uniforms,
    /// Triangles.
    pub vertices: Arc<Vec<Vertex>>,
}

/// The renderer the app draws its layers with, chosen by the renderer eframe started with.
#[derive(Clone)]
pub enum Renderer {
    /// wgpu (WebGPU, or a native backend).
    Wgpu,
    /// WebGL2 through glow.
    #[cfg(target_arch = "wasm32")]
    Gl(Arc<egui::mutex::Mutex<gl_backend::Resources>>),
}

impl Renderer {
    /// Installs the GPU resources in the renderer eframe runs; returns it and the backend's name
    /// ("webgpu", "webgl2", "vulkan" …), or None when there is no renderer to draw with.
    pub fn install(cc: &eframe::CreationContext<'_>) -> Option<(Self, String)> {
        if let Some(rs) = cc.wgpu_render_state.as_ref() {
            wgpu_backend::install(rs);
            return Some((Self::Wgpu, backend_name(rs.adapter.get_info().backend)));
        }
        #[cfg(target_arch = "wasm32")]
        if let Some(gl) = cc.gl.as_ref() {
            return match gl_backend::Resources::new(gl) {
                Ok(r) => Some((
                    Self::Gl(Arc::new(egui::mutex::Mutex::new(r))),
                    "webgl2".to_string(),
                )),
                Err(e) => {
                    log::error!("WebGL2 scene renderer: {e}");
                    None
                }
            };
        }
        None
    }

    /// Queues a layer's drawing into `rect` of `ui` (clipped to the ui's clip rect).
    pub fn paint(&self, ui: &egui::Ui, rect: egui::Rect, cb: Callback) {
        match self {
            Self::Wgpu => {
                ui.painter()
                    .add(eframe::egui_wgpu::Callback::new_paint_callback(rect, cb));
            }
            #[cfg(target_arch = "wasm32")]
            Self::Gl(res) => {
                let res = res.clone();
                ui.painter().add(egui::PaintCallback {
                    rect,
                    callback: Arc::new(eframe::egui_glow::CallbackFn::new(
                        move |_info, painter| {
                            res.lock().paint(painter.gl(), &cb);
                        },
                    )),
                });
            }
        }
    }
}

fn backend_name(b: eframe::wgpu::Backend) -> String {
    match b {
        eframe::wgpu::Backend::BrowserWebGpu => "webgpu".into(),
        eframe::wgpu::Backend::Gl => {
            if cfg!(target_arch = "wasm32") {
                "webgl2".into()
            } else {
                "gl".into()
            }
        }
        other => format!("{other:?}").to_lowercase(),
    }
}
