#version 460
// The raw pass of the Blizzard-style peer: see peer_blizzard.glsl.
#include "common.glsl"
#include "peer_blizzard.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 1) uniform sampler2D engine_depth;
layout(set = 0, binding = 2) uniform sampler2D engine_normal;
layout(set = 0, binding = 3, r16f) uniform image2D raw_ao;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 extent = ivec2(peer.extent);
    if (any(greaterThanEqual(p, extent))) return;
    float d = eye_depth(texelFetch(engine_depth, p, 0).r);
    float ao = 0.0;
    if (d != 0.0) {
        vec3 pos = eye_position(p, 1u, d);
        vec3 n = safe_normal(texelFetch(engine_normal, p, 0).xyz, pos);
        vec3 r = rotation_vector(p);
        float dmax = frame.ao_params.x;
        float occluded = 0.0;
        for (uint k = 0u; k < peer.samples; ++k) {
            vec3 v = reflect(SPHERE[k], r);
            v = dot(v, n) < 0.0 ? -v : v;
            vec3 s = pos + v * dmax;
            // Project: ndc = (P00 x + P20 z, P11 y + P21 z) / -z.
            vec2 ndc = vec2(frame.proj.x * s.x + frame.proj.z * s.z, frame.proj.y * s.y + frame.proj.w * s.z) / -s.z;
            ivec2 t = ivec2(floor((ndc * 0.5 + 0.5) * vec2(extent)));
            if (s.z >= 0.0 || any(lessThan(t, ivec2(0))) || any(greaterThanEqual(t, extent))) continue;
            float zb = eye_depth(texelFetch(engine_depth, t, 0).r);
            float delta = -s.z - zb;
            occluded += (zb != 0.0 && delta > EPSILON * dmax && delta < dmax) ? 1.0 : 0.0;
        }
        ao = occluded / float(peer.samples);
    }
    imageStore(raw_ao, p, vec4(ao));
}
