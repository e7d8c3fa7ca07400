// Scene data as every pass sees it: materials, lighting and the camera.
#include "common/bindings.glsl"

struct Material {
    vec4 baseColor;    // linear RGB + alpha
    vec4 reflectance;  // linear RGB; w = 1 for a mirror
    ivec4 info;        // x = 1 when the material has a base colour texture
};

layout(std430, binding = BINDING_SSBO_MATERIALS) readonly buffer Materials {
    Material materials[];
};

layout(std140, binding = BINDING_UBO_LIGHTING) uniform Lighting {
    vec4 lightDirection;  // xyz: direction the light travels, unit length
    vec4 lightColor;      // linear RGB radiance
    vec4 ambientColor;    // linear RGB ambient
    vec4 skyZenith;       // linear RGB sky straight up
    vec4 skyHorizon;      // linear RGB sky at the horizon
    vec4 skyGround;       // linear RGB below the horizon
} lighting;

layout(std140, binding = BINDING_UBO_CAMERA) uniform CameraBlock {
    mat4 clipFromWorld;
    mat4 worldFromClip;
    vec4 eye;       // xyz world-space camera position
    vec4 viewport;  // xy size in pixels
} camera;

bool isMirrorMaterial(uint id) { return materials[id].reflectance.w > 0.5; }
