// Shared by every MSSAO pass: the frame constants, the per-dispatch push constants, eye-space
// reconstruction, the G-buffer chain encoding and the bilateral weights. Each function here has
// a twin with the same name in src/reference/ (the CPU reference).

// Mirrors `FrameConstants` in src/frame.rs (std140): the two matrices, then one scalar per
// quantity in rows of four. tests/interface.rs checks the two agree in order, offset and type.
layout(set = 0, binding = 0, std140) uniform Frame {
    mat4 reproject;                // current eye space -> previous clip space
    mat4 normal_to_view;           // engine normal space -> eye space (upper 3x3)
    float proj_00;                 // projection P[0][0] (column, row): x scale
    float proj_11;                 // P[1][1]: y scale
    float proj_20;                 // P[2][0]: x offset
    float proj_21;                 // P[2][1]: y offset
    float proj_22;                 // P[2][2]: eye depth = proj_32 / (raw + proj_22)
    float proj_32;                 // P[3][2]
    float sky_depth;               // depth-buffer value of sky
    float height;                  // full-resolution height, pixels
    float inv_width;               // 1 / full-resolution width
    float inv_height;              // 1 / full-resolution height
    float radius;                  // radius of influence d_max, eye units
    float max_radius_pixels;       // cap r_max of the projected radius, pixels of the level
    float depth_threshold;         // children spread up to which a downsample averages, eye units
    float depth_exponent;          // t_z of the bilateral depth weight
    float normal_exponent;         // t_n of the bilateral normal weight
    float depth_difference_scale;  // bilateral depth difference scale, per eye unit
    float normal_offset;           // offset of the bilateral normal weight
    float history_weight;          // weight of the reprojected history, [0, 1)
    uint history_valid;            // 1 when last frame's history may be read
    float history_depth_tolerance; // relative eye-depth difference a history texel may have
    uint output_accessibility;     // 1: output 1 - occlusion, 0: occlusion
    uint history_taps;             // history texels read: 0 nearest, 1 depth-aware bilinear
    vec2 sample_rotation;          // cos, sin of this frame's rotation of the finest disk
    uint grid_phase;               // this frame's flip of the interleaved parities (x bit 0, y bit 1)
    uint padding0;                 // pads the last row to 16 bytes
    uint padding1;
    uint padding2;
} frame;

// Specialisation constants, fixed when the module builds its pipelines from the settings:
// llvmpipe runs both sides of a branch under a mask, even a uniform one, so options are
// compiled in rather than tested at run time. ShaderVariant in src/passes/mod.rs holds their
// values, for the pipelines and the CPU reference alike.
layout(constant_id = 0) const int FINEST_SAMPLES = 16;
layout(constant_id = 1) const int NORMAL_ENCODING = 0; // NormalEncoding in src/passes/mod.rs
const int NORMAL_ENCODING_SIGNED = 0;     // float or snorm: stored as they are
const int NORMAL_ENCODING_UNORM = 1;      // unorm: n * 2 - 1
const int NORMAL_ENCODING_FROM_DEPTH = 2; // no normal image: reconstructed from depth
layout(constant_id = 2) const bool BLUR = true;
layout(constant_id = 3) const bool TEMPORAL = true;
layout(constant_id = 4) const int ESTIMATOR = 0; // 0 published, 1 horizon (Settings::estimator)
const int ESTIMATOR_PUBLISHED = 0;
const int ESTIMATOR_HORIZON = 1;
layout(constant_id = 6) const bool INTERLEAVE = false; // 2x2 interleaved coarse grid (Settings::interleave)
// t_z and t_n when both are integers (0 to 64), else -1: the bilateral weights are then products
// instead of exp2 and log2, which llvmpipe evaluates as long polynomials.
layout(constant_id = 7) const int DEPTH_POWER = -1;
layout(constant_id = 8) const int NORMAL_POWER = -1;
// The horizon estimator's finest lines: 1, 2, 4, 8 or 16 of them, FINEST_SAMPLES /
// FINEST_DIRECTIONS steps each (ShaderVariant::finest_directions).
layout(constant_id = 9) const int FINEST_DIRECTIONS = 4;
const int FINEST_STEPS = FINEST_SAMPLES / FINEST_DIRECTIONS;
// The horizon estimator's azimuth sectors at the coarse levels (the octants of level_ao.glsl).
const int HORIZON_SECTORS = 8;
// With fewer finest lines than sectors (none included), level 1 also integrates the finest disc
// from the receiver, its inner band (in the second of its two values), and the finest pass takes
// one of the band's offsets' shares per line and the rest from the band (finest_line_share;
// docs/estimators.md, "The finest disc's share").
const bool INNER_BAND = ESTIMATOR == ESTIMATOR_HORIZON && FINEST_DIRECTIONS < HORIZON_SECTORS;
// r_max squared, rounded down (ShaderVariant::grid_radius2): the coarse grid's offsets o
// lie within the cap where o . o (horizon: the disc) or max(o.x^2, o.y^2) (published: the
// square) is at most this.
layout(constant_id = 10) const int GRID_RADIUS2 = 25;
// The coarse grid (ShaderVariant::grid): false, the offsets whose coordinates are
// both odd; true, also those whose coordinates are both even (the origin excluded), the
// checkerboard of offsets whose coordinates sum to an even number, twice as dense.
layout(constant_id = 12) const bool CHECKERBOARD = false;
// Set by the pass, not the variant (src/passes/coarse_ao.rs): the coarse grid walked unrolled
// over the cap's whole pattern rather than in loops bounded by each texel's radius (ao_grid).
layout(constant_id = 11) const bool WHOLE_GRID = false;

// Cap of the scaled depth difference in the bilateral weight (twin: src/reference/upsample.rs).
const float MAX_DEPTH_DIFFERENCE = 1e30;

// Eye depth (positive distance along -z) from a depth-buffer value; 0 for sky or anything that
// does not give a finite positive depth (infinite far plane, depth exactly at far).
float eye_depth(float raw) {
    if (raw == frame.sky_depth) return 0.0;
    float d = frame.proj_32 / (raw + frame.proj_22);
    return (d > 0.0 && d < 3.0e38) ? d : 0.0;
}

// The eye-space ray through texel centres of a level of scale `scale` is affine in the texel
// coordinate: ray(p) = (kx * p.x + bx, ky * p.y + by, -1), returned as (kx, bx, ky, by).
vec4 ray_coefficients(uint scale) {
    vec2 inv_extent = vec2(frame.inv_width, frame.inv_height);
    vec2 proj_scale = vec2(frame.proj_00, frame.proj_11);
    vec2 k = 2.0 * float(scale) * inv_extent / proj_scale;
    vec2 b = (float(scale) * inv_extent - 1.0 + vec2(frame.proj_20, frame.proj_21)) / proj_scale;
    return vec4(k.x, b.x, k.y, b.y);
}

// Eye-space position of the centre of texel `p` at eye depth `d`, for a level's ray coefficients.
vec3 eye_position_at(ivec2 p, vec4 ray, float d) {
    return d * vec3(ray.x * float(p.x) + ray.y, ray.z * float(p.y) + ray.w, -1.0);
}

// Eye-space position of the centre of pixel `p` at a level of scale `scale`, at eye depth `d`.
vec3 eye_position(ivec2 p, uint scale, float d) {
    return eye_position_at(p, ray_coefficients(scale), d);
}

// A normal that is zero (or not finite) is taken to face the camera.
vec3 safe_normal(vec3 n, vec3 pos) {
    float len2 = dot(n, n);
    if (!(len2 > 1e-12) || isinf(len2)) return normalize(-pos);
    return n * inversesqrt(len2);
}

// A full-resolution normal from the eye depths of a texel and its four neighbours (0 = sky or
// outside the image), for engines without a normal image. On each axis it takes the neighbour
// with the smaller depth difference, so that a silhouette does not bend the normal.
vec3 normal_from_depths(ivec2 p, float d, float left, float right, float up, float down) {
    vec4 ray = ray_coefficients(1u);
    vec3 c = eye_position_at(p, ray, d);
    bool use_right = right != 0.0 && (left == 0.0 || abs(right - d) < abs(d - left));
    bool use_down = down != 0.0 && (up == 0.0 || abs(down - d) < abs(d - up));
    vec3 dx = use_right ? eye_position_at(p + ivec2(1, 0), ray, right) - c
            : (left != 0.0 ? c - eye_position_at(p - ivec2(1, 0), ray, left) : vec3(0.0));
    vec3 dy = use_down ? eye_position_at(p + ivec2(0, 1), ray, down) - c
            : (up != 0.0 ? c - eye_position_at(p - ivec2(0, 1), ray, up) : vec3(0.0));
    vec3 n = cross(dx, dy);
    return safe_normal(dot(n, c) > 0.0 ? -n : n, c);
}

// v rounded to the nearest f16 value, ties to even (twin: f16_round in src/reference/). Every
// store to a 16-bit float image goes through it, so that the store itself is exact: Vulkan
// leaves the rounding of that conversion to the driver (llvmpipe rounds towards zero, which
// drifted the level counts and sums by an f16 step per level and the output by up to 1.5e-3
// at 4096x4096), and the CPU reference rounds to nearest.
float f16_round(float v) {
    float a = abs(v);
    if (a < 6.103515625e-05) return roundEven(v * 16777216.0) / 16777216.0; // subnormal: steps of 2^-24
    if (!(a < 65504.0)) return v; // beyond the largest f16, infinities and NaN: left to the store
    uint bits = floatBitsToUint(v);
    return uintBitsToFloat((bits + 0x0FFFu + ((bits >> 13) & 1u)) & 0xFFFFE000u);
}
vec4 f16_round(vec4 v) { return vec4(f16_round(v.x), f16_round(v.y), f16_round(v.z), f16_round(v.w)); }

// Octahedral encoding of a unit normal into two snorm16 values.
vec2 oct_wrap(vec2 v) {
    return (1.0 - abs(v.yx)) * vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0);
}
uint encode_normal(vec3 n) {
    n /= (abs(n.x) + abs(n.y) + abs(n.z));
    vec2 e = n.z >= 0.0 ? n.xy : oct_wrap(n.xy);
    return packSnorm2x16(e);
}
vec3 decode_normal(uint bits) {
    vec2 e = unpackSnorm2x16(bits);
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    float t = max(-n.z, 0.0);
    n.x += n.x >= 0.0 ? -t : t;
    n.y += n.y >= 0.0 ? -t : t;
    return normalize(n);
}

// One texel of the downsampled G-buffer chain: eye depth bits (0 = sky) and the packed normal.
uvec2 encode_gbuffer(float d, vec3 n) { return uvec2(floatBitsToUint(d), encode_normal(n)); }

// x^e for an exponent 0 <= e <= 127 fixed at pipeline creation, by square and multiply: the
// tests on e fold away when the pipeline is specialised (twin: integer_power in src/reference/).
float integer_power(float x, int e) {
    float result = 1.0;
    for (int bit = 0; bit < 7; ++bit) {
        if (((e >> bit) & 1) != 0) result *= x;
        x *= x;
    }
    return result;
}

// The bilateral weight between a pixel (depth d, normal n) and a neighbour (dk, nk):
// (1 / (1 + s |dk - d|))^t_z * ((n.nk + 1 + o) / (2 + o))^t_n: products for integer exponents,
// otherwise one exp2 of two log2s. The scaled difference is capped so that its log2 stays
// finite: t_z = 0 then gives 0 * finite, a weight of 1, as the power does, instead of
// 0 * Inf = NaN.
float bilateral_weight(float d, vec3 n, float dk, vec3 nk) {
    float depth_term = 1.0 + min(frame.depth_difference_scale * abs(dk - d), MAX_DEPTH_DIFFERENCE);
    float normal_term = (dot(n, nk) + 1.0 + frame.normal_offset) / (2.0 + frame.normal_offset);
    if (DEPTH_POWER >= 0 && NORMAL_POWER >= 0) {
        return integer_power(1.0 / depth_term, DEPTH_POWER) * integer_power(normal_term, NORMAL_POWER);
    }
    return exp2(-frame.depth_exponent * log2(depth_term) + frame.normal_exponent * log2(normal_term));
}

// The falloff rho(d) = max(0, 1 - d^2 / d_max^2) of an occluder at squared distance dist2,
// given 1 / d_max^2 (a product per sample). Its one definition (twin: reference::ao::falloff).
float falloff(float dist2, float inv_radius2) {
    return max(0.0, 1.0 - dist2 * inv_radius2);
}

// The contribution of an occluder at offset v from a surface point with normal n:
// rho(|v|) * max(0, n . v / |v|). A zero offset contributes 0 (the clamp keeps inversesqrt
// finite).
float occlusion_term(vec3 n, vec3 v) {
    float dist2 = max(dot(v, v), 1e-30);
    return max(0.0, dot(n, v)) * inversesqrt(dist2) * falloff(dist2, 1.0 / (frame.radius * frame.radius));
}

// Projected radius of influence in pixels of a level of scale `scale`, at eye depth d, capped.
float projected_radius(float d, uint scale) {
    float pixels_per_unit = 0.5 * frame.height / float(scale) * abs(frame.proj_11) / d;
    return min(frame.max_radius_pixels, frame.radius * pixels_per_unit);
}
