#version 450 core
// Cubemap tracing, compute path, step 1: compact the mirror pixels into a ray list (atomic
// append), so that the trace dispatch runs full workgroups of real rays.
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 2) uniform sampler2D uNormal;
layout(std430, binding = 6) buffer RayList {
    uint rayCount;
    uint dispatch[3];  // indirect dispatch arguments of step 2, written by the last step
    uint rayPixels[];  // x | y << 16
};

void main() {
    ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(px, textureSize(uNormal, 0)))) return;
    if (texelFetch(uNormal, px, 0).w < 0.5) return;
    uint slot = atomicAdd(rayCount, 1u);
    rayPixels[slot] = uint(px.x) | (uint(px.y) << 16);
}
