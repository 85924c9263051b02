#version 450
// World-space normals into a unorm target: the module decodes unorm normals as n * 2 - 1.
layout(location = 0) in vec3 world_normal;
layout(location = 0) out vec4 normal;

void main() {
    normal = vec4(normalize(world_normal) * 0.5 + 0.5, 0.0);
}
