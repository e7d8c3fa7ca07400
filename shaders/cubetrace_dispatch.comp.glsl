#version 450 core
// Cubemap tracing, compute path, between the steps: indirect dispatch size from the ray count.
layout(local_size_x = 1) in;
layout(std430, binding = 6) buffer RayList {
    uint rayCount;
    uint dispatch[3];
    uint rayPixels[];
};
void main() {
    dispatch[0] = (rayCount + 63u) / 64u;
    dispatch[1] = 1u;
    dispatch[2] = 1u;
}
