#version 450 core
// The mirror mask of the reflection pass's fragment path: a fragment (and the stencil it sets)
// stays only on a mirror pixel of the G-buffer. The pass after it shades only those, so a
// rasterizer skips the rest of the screen before it runs the tracing shader there.
layout(binding = 2) uniform sampler2D uNormal;

void main() {
    if (texelFetch(uNormal, ivec2(gl_FragCoord.xy), 0).w < 0.5) discard;
}
