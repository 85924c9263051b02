// The module's passes, per dispatch. Mirrors `LevelPush` in src/frame.rs.
// The size of the level written, the size of the level read and the level's scale.
layout(push_constant) uniform Level {
    uvec2 dst_extent;
    uvec2 src_extent;
    uint scale;       // 2^level
    uint coarser;     // 1 when a coarser level exists to upsample from
    // Eye depth up to which a texel of this level can take a sample that adds to its AO (0:
    // none): the downsample lists the tiles holding such a texel, the samples pass runs on
    // those alone, and the blur reads the raw AO of such texels alone (the others' is 0).
    float reach_depth;
} pc;
