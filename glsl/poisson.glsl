// The 16-point Poisson disk of the finest level (unit disk, minimum spacing 0.41).
// The CPU reference parses this table (src/reference/ao.rs): it is the single source.
const int POISSON_COUNT = 16;
const vec2 POISSON[POISSON_COUNT] = vec2[](
    vec2(0.6517, 0.2215),
    vec2(0.5076, -0.2243),
    vec2(0.2595, -0.9186),
    vec2(-0.8827, -0.2796),
    vec2(-0.0831, -0.5073),
    vec2(0.9685, -0.1422),
    vec2(-0.4652, -0.2383),
    vec2(-0.0570, 0.5046),
    vec2(0.2154, 0.1561),
    vec2(-0.7063, 0.1214),
    vec2(0.7866, -0.5850),
    vec2(-0.7461, -0.6648),
    vec2(0.4583, 0.6907),
    vec2(0.0251, 0.9058),
    vec2(-0.5950, 0.6943),
    vec2(-0.3104, -0.9213)
);
