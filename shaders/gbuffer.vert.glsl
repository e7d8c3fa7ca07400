#version 450 core
#include "common/scene.glsl"

layout(location = 0) in vec3 inPosition;  // world space (meshes are uploaded pre-transformed)
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;

out vec3 vPosition;
out vec3 vNormal;
out vec2 vUv;

void main() {
    vPosition = inPosition;
    vNormal = inNormal;
    vUv = inUv;
    gl_Position = camera.clipFromWorld * vec4(inPosition, 1.0);
}
