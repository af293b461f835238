//! The shaders against the Rust side that feeds them, without a GPU. The WGSL parses and
//! validates with naga (the compiler wgpu uses); its uniform struct has the fields, offsets and
//! size of `render::Uniforms`, and its vertex inputs the components of `render::Vertex`'s fields
//! at the offsets both backends' attribute tables give them. The GLSL ES twin of the WebGL2
//! backend is read by naga's GLSL frontend too (which reads Vulkan GLSL 450, not ES 3.00: the
//! version line is mapped and each loose uniform given a binding, nothing else changes) and
//! validated; its attributes, uniforms, varyings and output are the WGSL's, and its uniforms are
//! the ones the WebGL2 backend sets. What is particular to ES 3.00 (precision rules, what WebGL2
//! drivers accept) is checked only where it runs: the WebGL2 browser tests.

use naga::{AddressSpace, Binding, Module, ScalarKind, ShaderStage, TypeInner};
use std::mem::{offset_of, size_of};

fn source(rel: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn validate(module: &Module, what: &str) {
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(module)
    .unwrap_or_else(|e| panic!("{what}: {e:?}"));
}

fn wgsl() -> Module {
    let src = biped::render::SHADER;
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("scene.wgsl: {}", e.emit_to_string(src)));
    validate(&module, "scene.wgsl");
    module
}

/// A GLSL ES 3.00 shader as the Vulkan GLSL naga's frontend reads.
fn as_vulkan_glsl(src: &str) -> String {
    assert!(src.starts_with("#version 300 es\n"), "{src}");
    let mut binding = 0;
    let mut out = String::from("#version 450\n");
    for line in src.lines().skip(1) {
        if line.starts_with("uniform ") {
            out.push_str(&format!("layout(binding = {binding}) "));
            binding += 1;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

fn glsl(src: &str, stage: ShaderStage, what: &str) -> Module {
    let module = naga::front::glsl::Frontend::default()
        .parse(
            &naga::front::glsl::Options::from(stage),
            &as_vulkan_glsl(src),
        )
        .unwrap_or_else(|e| panic!("{what}: {e:?}"));
    validate(&module, what);
    module
}

/// A vector or scalar type as (components, scalar kind, scalar bytes).
type Shape = (u32, ScalarKind, u8);

/// The [`Shape`] of `ty`.
fn shape(m: &Module, ty: naga::Handle<naga::Type>) -> Shape {
    match m.types[ty].inner {
        TypeInner::Vector { size, scalar } => (size as u32, scalar.kind, scalar.width),
        TypeInner::Scalar(scalar) => (1, scalar.kind, scalar.width),
        ref t => panic!("not a vector: {t:?}"),
    }
}

/// An entry point's user inputs or outputs as (location, name, shape), by location; builtins
/// (the position) are left out.
type Io = Vec<(u32, String, Shape)>;

fn io(m: &Module, stage: ShaderStage, outputs: bool) -> Io {
    let ep = m.entry_points.iter().find(|e| e.stage == stage).unwrap();
    let mut out = Io::new();
    let mut add = |name: Option<&String>, ty, binding: &Option<Binding>| {
        if let Some(Binding::Location { location, .. }) = binding {
            out.push((*location, name.cloned().unwrap_or_default(), shape(m, ty)));
        }
    };
    let mut flatten =
        |ty, name: Option<&String>, binding: &Option<Binding>| match &m.types[ty].inner {
            TypeInner::Struct { members, .. } => {
                for s in members {
                    add(s.name.as_ref(), s.ty, &s.binding);
                }
            }
            _ => add(name, ty, binding),
        };
    if outputs {
        if let Some(r) = &ep.function.result {
            flatten(r.ty, None, &r.binding);
        }
    } else {
        for a in &ep.function.arguments {
            flatten(a.ty, a.name.as_ref(), &a.binding);
        }
    }
    out.sort();
    out
}

/// The uniform struct of the WGSL: (name, offset, shape) of each member and its size.
fn wgsl_uniforms(m: &Module) -> (Vec<(String, u32, Shape)>, u32) {
    let u = m
        .global_variables
        .iter()
        .map(|(_, g)| g)
        .find(|g| g.space == AddressSpace::Uniform)
        .expect("a uniform buffer");
    let TypeInner::Struct { members, span } = &m.types[u.ty].inner else {
        panic!("the uniform is not a struct");
    };
    let fields = members
        .iter()
        .map(|s| (s.name.clone().unwrap(), s.offset, shape(m, s.ty)))
        .collect();
    (fields, *span)
}

const F32: (ScalarKind, u8) = (ScalarKind::Float, 4);

/// `render::Uniforms`: each field's name, offset and float count, and the struct's size.
fn rust_uniforms() -> (Vec<(&'static str, usize, usize)>, usize) {
    use biped::render::Uniforms;
    let fields = vec![
        (
            "scale",
            offset_of!(Uniforms, scale),
            size_of::<[f32; 2]>() / 4,
        ),
        (
            "offset",
            offset_of!(Uniforms, offset),
            size_of::<[f32; 2]>() / 4,
        ),
    ];
    (fields, size_of::<Uniforms>())
}

/// One attribute of `render::Vertex`: the field at a shader location, its offset, its element
/// count and whether its elements are bytes read as normalised floats (else f32).
#[derive(Debug, PartialEq)]
struct Attribute {
    location: u32,
    offset: usize,
    components: usize,
    normalised_bytes: bool,
}

fn rust_vertex() -> Vec<Attribute> {
    use biped::render::Vertex;
    let v = Vertex {
        pos: [0.0; 2],
        color: [0; 4],
    };
    vec![
        Attribute {
            location: 0,
            offset: offset_of!(Vertex, pos),
            components: v.pos.len(),
            normalised_bytes: false,
        },
        Attribute {
            location: 1,
            offset: offset_of!(Vertex, color),
            components: v.color.len(),
            normalised_bytes: true,
        },
    ]
}

/// The text between the parentheses of each `call(…)` in `src`, split at commas.
fn calls(src: &str, call: &str) -> Vec<Vec<String>> {
    src.match_indices(call)
        .map(|(i, _)| {
            let rest = &src[i + call.len()..];
            let args = &rest[..rest.find(')').unwrap()];
            args.split(',').map(|a| a.trim().to_string()).collect()
        })
        .collect()
}

/// The wgpu pipeline's vertex attributes (`wgpu::vertex_attr_array!` in wgpu_backend.rs), with
/// the offsets that macro gives them (each format after the one before).
fn wgpu_attributes() -> Vec<Attribute> {
    let src = source("src/render/wgpu_backend.rs");
    let lists: Vec<&str> = src
        .split("vertex_attr_array![")
        .skip(1)
        .map(|rest| &rest[..rest.find(']').unwrap()])
        .collect();
    assert_eq!(lists.len(), 1, "one vertex layout: {lists:?}");
    let mut offset = 0;
    lists[0]
        .split(',')
        .map(|entry| {
            let (loc, format) = entry.split_once("=>").unwrap();
            let format = format.trim();
            let (components, bytes, normalised_bytes) = match format {
                "Float32x2" => (2, 8, false),
                "Float32x4" => (4, 16, false),
                "Unorm8x4" => (4, 4, true),
                f => panic!("format {f} is not known to this test"),
            };
            let a = Attribute {
                location: loc.trim().parse().unwrap(),
                offset,
                components,
                normalised_bytes,
            };
            offset += bytes;
            a
        })
        .collect()
}

/// The WebGL2 backend's `vertex_attrib_pointer_f32(location, size, type, normalised, stride,
/// offset)` calls in gl_backend.rs.
fn gl_attributes() -> Vec<Attribute> {
    let src = source("src/render/gl_backend.rs");
    calls(&src, "vertex_attrib_pointer_f32(")
        .into_iter()
        .map(|a| {
            let normalised_bytes = match (a[2].as_str(), a[3].as_str()) {
                ("glow::FLOAT", "false") => false,
                ("glow::UNSIGNED_BYTE", "true") => true,
                t => panic!("attribute type {t:?} is not known to this test"),
            };
            Attribute {
                location: a[0].parse().unwrap(),
                offset: a[5].parse().unwrap(),
                components: a[1].parse().unwrap(),
                normalised_bytes,
            }
        })
        .collect()
}

#[test]
fn every_wgsl_shader_validates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let src = std::fs::read_to_string(&path).unwrap();
        let module = naga::front::wgsl::parse_str(&src)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&src)));
        validate(&module, &path.display().to_string());
        n += 1;
    }
    assert!(n >= 1, "no shaders found");
    // The renderer embeds the file read here.
    assert_eq!(biped::render::SHADER, source("shaders/scene.wgsl"));
    assert_eq!(
        biped::render::GL_VERTEX_SHADER,
        source("shaders/scene.vert")
    );
    assert_eq!(
        biped::render::GL_FRAGMENT_SHADER,
        source("shaders/scene.frag")
    );
}

#[test]
fn the_uniforms_have_the_layout_of_the_rust_struct() {
    let (fields, span) = wgsl_uniforms(&wgsl());
    let (rust, size) = rust_uniforms();
    assert_eq!(span as usize, size, "size of Uniforms");
    assert_eq!(fields.len(), rust.len(), "{fields:?}");
    for ((name, offset, (n, kind, width)), (rname, roffset, rn)) in fields.iter().zip(&rust) {
        assert_eq!(name, rname, "field order");
        assert_eq!(*offset as usize, *roffset, "offset of {name}");
        assert_eq!(
            ((*n as usize), (*kind, *width)),
            (*rn, F32),
            "type of {name}"
        );
    }
}

#[test]
fn the_vertex_inputs_have_the_layout_of_the_rust_struct_in_both_backends() {
    let rust = rust_vertex();
    assert_eq!(
        wgpu_attributes(),
        rust,
        "wgpu's attributes against render::Vertex"
    );
    assert_eq!(
        gl_attributes(),
        rust,
        "WebGL2's attributes against render::Vertex"
    );
    let stride: usize = rust
        .iter()
        .map(|a| a.components * if a.normalised_bytes { 1 } else { 4 })
        .sum();
    assert_eq!(
        stride,
        size_of::<biped::render::Vertex>(),
        "no padding in Vertex"
    );
    // The shader reads each as floats of the field's element count.
    let inputs = io(&wgsl(), ShaderStage::Vertex, false);
    assert_eq!(inputs.len(), rust.len(), "{inputs:?}");
    for ((loc, name, (n, kind, width)), a) in inputs.iter().zip(&rust) {
        assert_eq!(
            (*loc, *n as usize),
            (a.location, a.components),
            "input {name}"
        );
        assert_eq!((*kind, *width), F32, "input {name}");
    }
}

#[test]
fn the_glsl_twin_has_the_wgsl_interface_and_the_uniforms_webgl2_sets() {
    let w = wgsl();
    let vert = glsl(
        biped::render::GL_VERTEX_SHADER,
        ShaderStage::Vertex,
        "scene.vert",
    );
    let frag = glsl(
        biped::render::GL_FRAGMENT_SHADER,
        ShaderStage::Fragment,
        "scene.frag",
    );
    // The attributes: the same locations and types (names are the twin's own).
    let strip = |io: Io| -> Vec<(u32, Shape)> { io.into_iter().map(|(l, _, s)| (l, s)).collect() };
    let inputs = io(&vert, ShaderStage::Vertex, false);
    assert_eq!(strip(inputs), strip(io(&w, ShaderStage::Vertex, false)));
    // The varyings: what the vertex stage writes the fragment stage reads, by name (ES links
    // varyings by name), with the WGSL's types.
    let (out, inp) = (
        io(&vert, ShaderStage::Vertex, true),
        io(&frag, ShaderStage::Fragment, false),
    );
    let names =
        |io: &Io| -> Vec<(String, Shape)> { io.iter().map(|(_, n, s)| (n.clone(), *s)).collect() };
    assert_eq!(names(&out), names(&inp), "varyings");
    let shapes = |io: &Io| -> Vec<Shape> { io.iter().map(|x| x.2).collect() };
    assert_eq!(
        shapes(&out),
        shapes(&io(&w, ShaderStage::Vertex, true)),
        "varyings' types"
    );
    assert_eq!(
        shapes(&io(&frag, ShaderStage::Fragment, true)),
        shapes(&io(&w, ShaderStage::Fragment, true)),
        "the fragment output"
    );
    // The uniforms: one per member of the WGSL struct, `u_` + its name, of its type; and
    // exactly the ones the WebGL2 backend looks up.
    let mut uniforms: Vec<(String, Shape)> = vert
        .global_variables
        .iter()
        .map(|(_, g)| g)
        .filter(|g| g.space == AddressSpace::Uniform)
        .map(|g| (g.name.clone().unwrap(), shape(&vert, g.ty)))
        .collect();
    uniforms.sort();
    let (fields, _) = wgsl_uniforms(&w);
    let mut expected: Vec<(String, Shape)> = fields
        .into_iter()
        .map(|(n, _, s)| (format!("u_{n}"), s))
        .collect();
    expected.sort();
    assert_eq!(uniforms, expected, "uniforms of scene.vert");
    let mut set: Vec<String> = calls(&source("src/render/gl_backend.rs"), "get_uniform_location(")
        .into_iter()
        .map(|a| a[1].trim_matches('"').to_string())
        .collect();
    set.sort();
    let names: Vec<String> = uniforms.into_iter().map(|u| u.0).collect();
    assert_eq!(set, names, "uniforms the WebGL2 backend sets");
}
