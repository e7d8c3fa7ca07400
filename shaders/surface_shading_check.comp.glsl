#version 450 core
// Compiled first when the host gives surface shading of its own (RenderOptions::surfaceShading,
// common/surface_shading.glsl): a mistake in it is the host's, reported as such, before any
// pass needs it.
#include "common/shading.glsl"

layout(local_size_x = 1) in;
layout(std430, binding = 0) writeonly buffer Check {
    vec4 checkValue;
};

void main() { checkValue = vec4(surfaceShading(vec3(1.0), vec3(0.0, 1.0, 0.0), vec3(0.0), 0u), 1.0); }
