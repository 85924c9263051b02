#version 450
// The lighting pass's stand-in: samples the module's accessibility and writes it as grey.
layout(set = 0, binding = 0) uniform sampler2D accessibility;
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 colour;

void main() {
    float a = texture(accessibility, uv).r;
    colour = vec4(a, a, a, 1.0);
}
