// The finest level's Poisson disk (unit disk), in progressive order (Mitchell's best
// candidate): every prefix is itself well spread, so the first 8, 16 or 32 points serve as the
// disk for `Settings::finest_samples`. Minimum spacing: 0.70 (8), 0.44 (16), 0.29 (32).
// The CPU reference parses this table (src/reference/ao.rs): it is the single source.
const int POISSON_MAX = 32;
const vec2 POISSON[POISSON_MAX] = vec2[](
    vec2(-0.0952, 0.1195),
    vec2(0.2834, -0.9243),
    vec2(0.9492, 0.2111),
    vec2(-0.6713, -0.6901),
    vec2(0.3299, 0.9185),
    vec2(-0.9702, 0.1496),
    vec2(-0.4937, 0.8126),
    vec2(0.8386, -0.4924),
    vec2(-0.0980, -0.4672),
    vec2(0.4584, -0.0472),
    vec2(-0.5164, -0.1656),
    vec2(0.4196, 0.4392),
    vec2(-0.2380, -0.9513),
    vec2(-0.0687, 0.6109),
    vec2(-0.5275, 0.3198),
    vec2(0.3477, -0.4749),
    vec2(-0.9270, -0.3067),
    vec2(0.7911, 0.5820),
    vec2(-0.0461, 0.9746),
    vec2(-0.7859, 0.5819),
    vec2(0.8293, -0.1323),
    vec2(0.6053, -0.7661),
    vec2(0.1144, -0.1663),
    vec2(-0.4199, -0.4970),
    vec2(0.2053, 0.2157),
    vec2(-0.2039, -0.1679),
    vec2(0.0077, -0.7637),
    vec2(0.6467, 0.2186),
    vec2(-0.3555, 0.5557),
    vec2(0.5948, -0.3257),
    vec2(-0.6899, 0.0608),
    vec2(0.2216, 0.6476)
);
