//! The WebGL2 backend of [`super`], for eframe's glow renderer: one program
//! (`shaders/scene.vert`, `shaders/scene.frag`), and per layer a vertex array and a vertex buffer
//! that grows as needed. egui_glow sets the viewport (the callback's rect) and the scissor (its
//! clip rect) before a callback and restores its own state after it; premultiplied-alpha blending
//! is on, as for egui's own triangles.
//!
//! glow marks every GL call `unsafe` (natively they are raw driver calls). In the browser each
//! one goes through WebGL2, which validates its arguments, so the calls here cannot corrupt
//! memory; the `unsafe` blocks are glow's API, not raw pointers of ours.
#![allow(unsafe_code)]

use super::{Callback, Vertex, GL_FRAGMENT_SHADER, GL_VERTEX_SHADER};
use eframe::glow::{self, HasContext};

/// Why the WebGL2 scene renderer cannot draw (the browser's own message inside).
#[derive(Debug, thiserror::Error)]
pub enum GlError {
    /// WebGL2 refused to make an object (a lost context, or out of memory).
    #[error("WebGL2 did not create a {what}: {message}")]
    Create {
        /// What: program, shader, vertex array, buffer.
        what: &'static str,
        /// The browser's message.
        message: String,
    },
    /// A shader did not compile (its info log).
    #[error("scene shader did not compile: {0}")]
    Compile(String),
    /// The program did not link (its info log).
    #[error("scene program did not link: {0}")]
    Link(String),
}

/// The error of a refused `create_*` call.
fn create(what: &'static str) -> impl FnOnce(String) -> GlError {
    move |message| GlError::Create { what, message }
}

struct LayerBuffers {
    vao: glow::VertexArray,
    vbo: glow::Buffer,
    capacity: usize,
}

/// The program and the layers' buffers (glow's handles are plain keys: `Send`, unlike the
/// uniform locations, which are looked up at each draw).
pub struct Resources {
    program: glow::Program,
    layers: Vec<LayerBuffers>,
}

impl Resources {
    /// Compiles and links the program.
    pub fn new(gl: &glow::Context) -> Result<Self, GlError> {
        // SAFETY: WebGL2 calls with handles created here (see the module doc).
        unsafe {
            let program = gl.create_program().map_err(create("program"))?;
            let mut shaders = Vec::new();
            for (kind, src) in [
                (glow::VERTEX_SHADER, GL_VERTEX_SHADER),
                (glow::FRAGMENT_SHADER, GL_FRAGMENT_SHADER),
            ] {
                let s = gl.create_shader(kind).map_err(create("shader"))?;
                gl.shader_source(s, src);
                gl.compile_shader(s);
                if !gl.get_shader_compile_status(s) {
                    return Err(GlError::Compile(gl.get_shader_info_log(s)));
                }
                gl.attach_shader(program, s);
                shaders.push(s);
            }
            gl.link_program(program);
            if !gl.get_program_link_status(program) {
                return Err(GlError::Link(gl.get_program_info_log(program)));
            }
            for s in shaders {
                gl.detach_shader(program, s);
                gl.delete_shader(s);
            }
            Ok(Self {
                program,
                layers: Vec::new(),
            })
        }
    }

    fn layer(&mut self, gl: &glow::Context, i: usize) -> Result<&mut LayerBuffers, GlError> {
        while self.layers.len() <= i {
            // SAFETY: WebGL2 calls with handles created here (see the module doc).
            let l = unsafe {
                let vao = gl.create_vertex_array().map_err(create("vertex array"))?;
                let vbo = gl.create_buffer().map_err(create("buffer"))?;
                gl.bind_vertex_array(Some(vao));
                gl.bind_buffer(glow::ARRAY_BUFFER, Some(vbo));
                let stride = std::mem::size_of::<Vertex>() as i32;
                gl.enable_vertex_attrib_array(0);
                gl.vertex_attrib_pointer_f32(0, 2, glow::FLOAT, false, stride, 0);
                gl.enable_vertex_attrib_array(1);
                gl.vertex_attrib_pointer_f32(1, 4, glow::UNSIGNED_BYTE, true, stride, 8);
                gl.bind_vertex_array(None);
                LayerBuffers {
                    vao,
                    vbo,
                    capacity: 0,
                }
            };
            self.layers.push(l);
        }
        Ok(&mut self.layers[i])
    }

    /// Uploads and draws one callback's triangles into the current viewport.
    pub fn paint(&mut self, gl: &glow::Context, cb: &Callback) {
        if cb.vertices.is_empty() {
            return;
        }
        let program = self.program;
        let l = match self.layer(gl, cb.layer.0) {
            Ok(l) => l,
            Err(e) => {
                log::error!("scene layer buffers: {e}");
                return;
            }
        };
        let bytes: &[u8] = bytemuck::cast_slice(cb.vertices.as_slice());
        // SAFETY: WebGL2 calls with handles created in `new`/`layer` (see the module doc).
        unsafe {
            gl.use_program(Some(program));
            let scale = gl.get_uniform_location(program, "u_scale");
            let offset = gl.get_uniform_location(program, "u_offset");
            gl.uniform_2_f32(scale.as_ref(), cb.uniforms.scale[0], cb.uniforms.scale[1]);
            gl.uniform_2_f32(
                offset.as_ref(),
                cb.uniforms.offset[0],
                cb.uniforms.offset[1],
            );
            gl.bind_vertex_array(Some(l.vao));
            gl.bind_buffer(glow::ARRAY_BUFFER, Some(l.vbo));
            if bytes.len() > l.capacity {
                l.capacity = bytes.len().next_power_of_two();
                gl.buffer_data_size(glow::ARRAY_BUFFER, l.capacity as i32, glow::STREAM_DRAW);
            }
            gl.buffer_sub_data_u8_slice(glow::ARRAY_BUFFER, 0, bytes);
            gl.draw_arrays(glow::TRIANGLES, 0, cb.vertices.len() as i32);
            gl.bind_vertex_array(None);
            gl.bind_buffer(glow::ARRAY_BUFFER, None);
        }
    }
}
