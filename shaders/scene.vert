#version 300 es
// The WebGL2 twin of scene.wgsl's vertex stage: world units relative to the camera centre, mapped
// to clip space of the paint-callback viewport by `u_scale` and `u_offset`.
layout(location = 0) in vec2 a_pos;
layout(location = 1) in vec4 a_color;
uniform vec2 u_scale;
uniform vec2 u_offset;
out vec4 v_color;

void main() {
    gl_Position = vec4(a_pos * u_scale + u_offset, 0.0, 1.0);
    v_color = a_color;
}
