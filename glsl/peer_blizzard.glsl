// Blizzard-style SSAO (Filion & McNaughton 2008, StarCraft II), a peer in the evaluation, not
// part of the module. Per pixel: a kernel of points in the sphere of radius d_max, each
// reflected about a per-pixel random vector (4x4 tile) and flipped into the normal's
// hemisphere; a point is occluded when the depth buffer at its projection lies in front of it
// by more than EPSILON * d_max and less than d_max (the range check). A 4x4 depth-aware box
// blur then removes the tile's pattern. CPU twin: src/harness/peers.rs.
layout(push_constant) uniform Peer { uvec2 extent; uint samples; uint pad; } peer;

const float EPSILON = 0.02;
const vec3 SPHERE[16] = vec3[](
    vec3(0.0317, 0.0624, 0.0762), vec3(-0.0136, -0.1116, 0.0193), vec3(0.1225, 0.0104, 0.0472),
    vec3(-0.1389, -0.0635, 0.0329), vec3(-0.0961, 0.1611, -0.0097), vec3(-0.1512, -0.0154, 0.1680),
    vec3(0.2396, -0.1115, 0.0654), vec3(-0.1510, 0.0257, 0.2866), vec3(-0.3476, -0.1354, 0.0942),
    vec3(0.0766, -0.3183, -0.3110), vec3(-0.1679, -0.4687, 0.1677), vec3(0.5845, -0.0794, -0.1401),
    vec3(0.4064, -0.5551, -0.0924), vec3(0.7851, -0.0766, -0.0195), vec3(0.6573, -0.0600, -0.5985),
    vec3(-0.2490, -0.9147, -0.3183));

// The per-pixel reflection vector: a fixed unit vector per texel of a 4x4 tile.
vec3 rotation_vector(ivec2 p) {
    int i = (p.y & 3) * 4 + (p.x & 3);
    float a = float(i) * 2.3999632; // golden angle
    float z = 1.0 - (float(i) + 0.5) / 8.0;
    float r = sqrt(max(0.0, 1.0 - z * z));
    return vec3(r * cos(a), r * sin(a), z);
}
