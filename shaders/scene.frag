#version 300 es
// The WebGL2 twin of scene.wgsl's fragment stage: flat premultiplied colour.
precision mediump float;
in vec4 v_color;
out vec4 f_color;

void main() {
    f_color = v_color;
}
