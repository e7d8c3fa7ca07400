// Base colour textures for passes that shade arbitrary hit points (ray tracing): every scene
// texture in one SRGB8_ALPHA8 GL_TEXTURE_2D_ARRAY, so that a shader picks a texture by a
// dynamic index. The C++ side is SurfaceTextures in src/methods/exact.h.
//
// Layer i holds scene texture i in its top-left corner; the array is as large as the largest
// texture and the rest of each layer is padding that is never read. Per material, a storage
// buffer holds (layer, width, height, 0), layer -1 for a material without a texture.
//
// Sampling is what the CPU reference does (src/reference/shading.h): mip level 0, bilinear,
// REPEAT wrap on the texture's real size, texel centres at (i + 0.5) / width, sRGB decoded to
// linear before filtering. The filter is done by hand because hardware filtering would wrap
// and blend at the padded array size, and keeps only 8 bits of sub-texel position.
#define BINDING_SSBO_SURFACE_TEXTURES 4
#define BINDING_TEX_SURFACE_TEXTURES 8

layout(std430, binding = BINDING_SSBO_SURFACE_TEXTURES) readonly buffer SurfaceTextureInfo {
    ivec4 surfaceTextureInfo[];  // per material: x = layer (-1: none), y = width, z = height
};
layout(binding = BINDING_TEX_SURFACE_TEXTURES) uniform sampler2DArray uSurfaceTextures;

// texelFetch of an sRGB texture returns linear values (OpenGL 4.5, section 8.24), so the
// bilinear blend below filters in linear space as GL's own filtering does.
vec4 surfaceTexelAt(ivec2 i, int layer) { return texelFetch(uSurfaceTextures, ivec3(i, layer), 0); }

// The linear texel of a material's base colour texture at uv; white without a texture.
vec4 surfaceTexel(uint material, vec2 uv) {
    ivec4 info = surfaceTextureInfo[material];
    if (info.x < 0) return vec4(1.0);
    ivec2 size = info.yz;
    // As LinearTexture::sample: the REPEAT period taken out first, so the texel index stays in
    // [-1, size] for any uv; texel i covers [i, i + 1) of p + 0.5, its centre at (i + 0.5) / size.
    vec2 p = fract(uv) * vec2(size) - 0.5;
    vec2 f = floor(p);
    vec2 w = p - f;
    ivec2 i0 = ivec2(f), i1 = i0 + 1;
    i0 = ivec2(i0.x < 0 ? i0.x + size.x : i0.x, i0.y < 0 ? i0.y + size.y : i0.y);
    i1 = ivec2(i1.x >= size.x ? i1.x - size.x : i1.x, i1.y >= size.y ? i1.y - size.y : i1.y);
    vec4 t00 = surfaceTexelAt(ivec2(i0.x, i0.y), info.x), t10 = surfaceTexelAt(ivec2(i1.x, i0.y), info.x);
    vec4 t01 = surfaceTexelAt(ivec2(i0.x, i1.y), info.x), t11 = surfaceTexelAt(ivec2(i1.x, i1.y), info.x);
    return mix(mix(t00, t10, w.x), mix(t01, t11, w.x), w.y);
}
