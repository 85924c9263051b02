// The module's passes, per dispatch. Mirrors `LevelPush` in src/frame.rs.
// Which level, its size and the size of the level it reads.
layout(push_constant) uniform Level {
    uvec2 dst_extent;
    uvec2 src_extent;
    uint level;
    uint scale;       // 2^level
    uint coarser;     // 1 when a coarser level exists to upsample from
    uint pad;
} pc;
