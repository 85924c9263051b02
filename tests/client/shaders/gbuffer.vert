#version 450
// A floor and a box standing on it, made from gl_VertexIndex: 6 quads of 6 vertices.
// Quad 0 is the floor (y = 0, 16 x 16 units), quads 1-5 the box's sides and top (a 2-unit cube
// centred at (0, 1, 0)).
layout(push_constant) uniform Push { mat4 view_projection; } pc;
layout(location = 0) out vec3 world_normal;

const vec2 CORNERS[6] = vec2[](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));
const vec3 BOX_NORMALS[5] = vec3[](vec3(1, 0, 0), vec3(-1, 0, 0), vec3(0, 0, 1), vec3(0, 0, -1), vec3(0, 1, 0));

void main() {
    int quad = gl_VertexIndex / 6;
    vec2 c = CORNERS[gl_VertexIndex % 6];
    vec3 n;
    vec3 p;
    if (quad == 0) {
        n = vec3(0, 1, 0);
        p = vec3(8.0 * c.x, 0.0, 8.0 * c.y);
    } else {
        n = BOX_NORMALS[quad - 1];
        vec3 t = abs(n.y) > 0.5 ? vec3(1, 0, 0) : vec3(0, 1, 0);
        vec3 b = cross(n, t);
        p = vec3(0, 1, 0) + n + c.x * t + c.y * b;
    }
    world_normal = n;
    gl_Position = pc.view_projection * vec4(p, 1.0);
}
