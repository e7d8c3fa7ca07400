#version 450 core
// Min/max distance hierarchy, level l from level l - 1: min of the four children's minima,
// max of their maxima (+inf stays +inf, so sky never lowers a minimum), negated when any
// child's is (a solid interval somewhere in the cell: probe_hierarchy_base.comp.glsl).
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, rg32f) uniform readonly image2DArray uFiner;
layout(binding = 1, rg32f) uniform writeonly image2DArray uCoarser;
uniform int uFirstLayer = 0;  // the dispatch covers layers uFirstLayer.. (a partial rebuild)

void main() {
    ivec3 id = ivec3(gl_GlobalInvocationID) + ivec3(0, 0, uFirstLayer);
    if (any(greaterThanEqual(id.xy, imageSize(uCoarser).xy))) return;
    ivec3 b = ivec3(id.xy * 2, id.z);
    vec2 a = imageLoad(uFiner, b).rg, c = imageLoad(uFiner, b + ivec3(1, 0, 0)).rg;
    vec2 d = imageLoad(uFiner, b + ivec3(0, 1, 0)).rg, e = imageLoad(uFiner, b + ivec3(1, 1, 0)).rg;
    float mx = max(max(abs(a.y), abs(c.y)), max(abs(d.y), abs(e.y)));
    bool solid = a.y < 0.0 || c.y < 0.0 || d.y < 0.0 || e.y < 0.0;
    imageStore(uCoarser, id, vec4(min(min(a.x, c.x), min(d.x, e.x)), solid ? -mx : mx, 0.0, 0.0));
}
