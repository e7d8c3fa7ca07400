// Binding points shared with shaders/common/bindings.glsl. Keep the two in sync.
#pragma once

namespace cubetrace::binding {
inline constexpr unsigned kUboLighting = 0;
inline constexpr unsigned kUboCamera = 1;
inline constexpr unsigned kSsboMaterials = 0;
inline constexpr unsigned kTexBaseColor = 0;
}  // namespace cubetrace::binding
