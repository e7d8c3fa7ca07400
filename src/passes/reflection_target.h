// The reflection target: where every reflection method writes, per mirror pixel, and what the
// passes after it (compose, ray statistics) and the tools read. A pass-level type, so that
// passes need not know the methods (src/methods/method.h builds on it).
#pragma once

#include <cstdint>

#include <cubetrace/renderer.h>  // UnknownReason

#include "gl/objects.h"
#include "reference/rays.h"  // RayStatus

namespace cubetrace {

/// Where a method writes, per mirror pixel: linear reflected radiance, the final hit, and
/// what the ray cost and where it ended (for tests, the metrics and debug views).
struct ReflectionTarget {
    int width = 0, height = 0;
    gl::Texture color;  ///< RGBA16F: linear reflected radiance (attachment 0 / image unit 0)
    gl::Texture hit;    ///< RGBA32F: xyz final hit position (sky: exit direction), w = RayStatus (attachment 1 / image unit 1)
    /// RGBA32UI (attachment 2 / image unit 2): x = texture fetches the ray took, y = packed
    /// outcome: bits 0-3 RayStatus, 4-11 probe index + 1 that answered (0: none), 12-15 extra
    /// mirror bounces, 16 exact fallback used, 17-20 probe layer + 1 of the last segment's hit
    /// (0: none), 21-24 UnknownReason (0: none), z = bytes the whole path read (probe texels and BVH records, for methods
    /// that count them: ReflectionMethod::countsBytes), w = 0. Layout of y in
    /// shaders/common/rays.glsl (packRayInfo).
    gl::Texture info;
    /// STENCIL_INDEX8 (the stencil attachment): a method's own use, e.g. a mask of the pixels
    /// its fragment pass shades (stencil 1), set before the pass each frame.
    gl::Texture stencil;
    gl::Framebuffer framebuffer;
};

/// Unpacks ReflectionTarget::info.y.
struct RayInfo {
    RayStatus status = RayStatus::None;
    int probe = -1;  ///< probe that answered, -1 for none
    int bounces = 0;
    bool fallback = false;  ///< the exact fallback resolved part of the path
    int layer = -1;         ///< probe layer of the last segment's hit, -1 for none
    /// Why the nearest probe left the segment that went unresolved or to the fallback unknown.
    UnknownReason why = UnknownReason::None;
};
inline RayInfo unpackRayInfo(std::uint32_t packed) {
    const std::uint32_t why = (packed >> 21) & 0xFu;
    return {RayStatus(packed & 0xFu), int((packed >> 4) & 0xFFu) - 1, int((packed >> 12) & 0xFu), (packed & 0x10000u) != 0,
            int((packed >> 17) & 0xFu) - 1, why < std::uint32_t(kUnknownReasons) ? UnknownReason(why) : UnknownReason::None};
}

ReflectionTarget makeReflectionTarget(int width, int height);

}  // namespace cubetrace
