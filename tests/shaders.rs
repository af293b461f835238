//! Every WGSL shader parses and validates with naga (the compiler wgpu uses), so a broken shader
//! fails CI without a GPU.

#[test]
fn shaders_validate() {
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
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
        n += 1;
    }
    assert!(n >= 1, "no shaders found");
    // The renderer embeds the same file.
    assert!(biped::render::SHADER.contains("fn vs_main"));
}

/// The uniform struct's layout matches the shader's (16 bytes: two vec2<f32>).
#[test]
fn uniform_layout_matches_the_shader() {
    assert_eq!(std::mem::size_of::<biped::render::Uniforms>(), 16);
    assert_eq!(std::mem::size_of::<biped::render::Vertex>(), 12);
}
