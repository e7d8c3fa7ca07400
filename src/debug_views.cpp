#include <cubetrace/debug_views.h>

#include <algorithm>
#include <cmath>
#include <span>

#include <cubetrace/error.h>

#include "methods/method.h"
#include "passes/gpu_scene.h"

namespace cubetrace {

namespace {

using Rgb = glm::vec3;  // 0..1

struct Canvas {
    Image image;
    Canvas(int w, int h) : image{w, h, std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h) * 4, 255)} {}
    // Capture pixels are in GL row order (row 0 = bottom); images are top row first.
    void setGl(std::size_t glIndex, Rgb c) {
        const int x = int(glIndex % std::size_t(image.width)), y = image.height - 1 - int(glIndex / std::size_t(image.width));
        set(x, y, c);
    }
    void set(int x, int y, Rgb c) {
        if (x < 0 || y < 0 || x >= image.width || y >= image.height) return;
        std::uint8_t* p = &image.rgba[(std::size_t(y) * std::size_t(image.width) + std::size_t(x)) * 4];
        for (int k = 0; k < 3; ++k) p[k] = std::uint8_t(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255.0f));
        p[3] = 255;
    }
};

Rgb dimmed(const Image& frame, std::size_t glIndex) {
    const int x = int(glIndex % std::size_t(frame.width)), y = frame.height - 1 - int(glIndex / std::size_t(frame.width));
    const std::uint8_t* p = &frame.rgba[(std::size_t(y) * std::size_t(frame.width) + std::size_t(x)) * 4];
    const float luma = (0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2]) / 255.0f;
    return Rgb(0.25f * luma);
}

// Black → purple → orange → yellow-white: monotone in brightness, readable as a heat map.
Rgb ramp(float t) {
    t = std::clamp(t, 0.0f, 1.0f);
    const Rgb stops[5] = {{0.0f, 0.0f, 0.0f}, {0.35f, 0.05f, 0.55f}, {0.85f, 0.25f, 0.3f}, {1.0f, 0.7f, 0.1f}, {1.0f, 1.0f, 0.85f}};
    const float s = t * 4.0f;
    const int i = std::min(3, int(s));
    return glm::mix(stops[i], stops[i + 1], s - float(i));
}

}  // namespace

const std::vector<std::string_view>& debugViewKinds() {
    static const std::vector<std::string_view> kinds = {"status", "fetches", "layer", "normal", "position", "mirror", "probes", "unknown"};
    return kinds;
}

Image debugView(std::string_view kind, const Scene& scene, const FrameCapture& c, const FrameStats& stats, const Image& frame) {
    const std::size_t n = std::size_t(c.width) * std::size_t(c.height);
    CT_CHECK(c.normal.size() == n && c.info.size() == n && frame.width == c.width) << "debugView needs a full capture";
    Canvas out(c.width, c.height);
    auto isMirror = [&](std::size_t i) { return c.normal[i].w > 0.5f; };
    // Mirror pixels by their ray's outcome (the unresolved and fallback colours shared by the
    // views), the rest dimmed; darker for each bounce.
    auto paintRays = [&](float perBounce, auto&& colourOf) {
        for (std::size_t i = 0; i < n; ++i) {
            if (!isMirror(i)) {
                out.setGl(i, dimmed(frame, i));
                continue;
            }
            const RayInfo info = unpackRayInfo(c.info[i].y);
            Rgb col = colourOf(info);
            if (info.status == RayStatus::Unresolved) col = {1.0f, 0.0f, 1.0f};
            if (info.fallback) col = {1.0f, 0.55f, 0.1f};
            out.setGl(i, col * std::pow(perBounce, float(info.bounces)));
        }
    };
    // A bar of swatches along the bottom, left to right.
    auto legend = [&](std::span<const Rgb> swatches) {
        const int bar = std::max(2, c.height / 40), count = int(swatches.size());
        for (int y = c.height - bar; y < c.height; ++y)
            for (int x = 0; x < c.width; ++x) out.set(x, y, swatches[std::size_t(std::min(count - 1, x * count / std::max(1, c.width)))]);
    };
    if (kind == "status") {
        paintRays(0.7f, [](const RayInfo& info) {
            if (info.status == RayStatus::Hit) return Rgb(0.2f, 0.85f, 0.3f);
            if (info.status == RayStatus::Sky) return Rgb(0.3f, 0.55f, 1.0f);
            return Rgb(0.5f);
        });
    } else if (kind == "layer") {
        // Which probe layer answered the ray's last segment: a colour per layer; sky light blue,
        // a reflector hit (no probe) white, unresolved magenta, the exact fallback orange (as in
        // the status view).
        const Rgb layers[8] = {{0.2f, 0.85f, 0.3f}, {0.95f, 0.85f, 0.1f}, {0.1f, 0.6f, 1.0f}, {0.9f, 0.2f, 0.2f},
                               {0.6f, 0.3f, 0.9f}, {0.1f, 0.85f, 0.85f}, {0.6f, 0.45f, 0.25f}, {0.55f, 0.55f, 0.55f}};
        paintRays(0.75f, [&](const RayInfo& info) {
            if (info.status == RayStatus::Sky) return Rgb(0.6f, 0.8f, 1.0f);
            return info.layer >= 0 ? layers[std::min(info.layer, 7)] : Rgb(1.0f);
        });
        // Legend: a swatch per layer the probes have, from layer 0 at the left.
        legend(std::span<const Rgb>(layers, std::size_t(std::clamp(stats.layers, 1, 8))));
    } else if (kind == "unknown") {
        // Why the nearest probe left a ray unknown (the rays that went unresolved or to the
        // fallback), a colour per UnknownReason; every other mirror pixel grey, by bounce.
        const Rgb reasons[kUnknownReasons] = {{0.5f, 0.5f, 0.5f}, {0.9f, 0.2f, 0.2f}, {0.55f, 0.3f, 0.1f},
                                              {1.0f, 0.85f, 0.1f}, {0.1f, 0.6f, 1.0f}, {0.2f, 0.85f, 0.3f},
                                              {0.1f, 0.85f, 0.85f}, {1.0f, 0.55f, 0.1f}, {0.9f, 0.3f, 0.9f},
                                              {1.0f, 1.0f, 1.0f}};
        for (std::size_t i = 0; i < n; ++i) {
            if (!isMirror(i)) {
                out.setGl(i, dimmed(frame, i));
                continue;
            }
            const RayInfo info = unpackRayInfo(c.info[i].y);
            out.setGl(i, info.why == UnknownReason::None ? Rgb(0.35f) * std::pow(0.8f, float(info.bounces))
                                                         : reasons[std::size_t(info.why)]);
        }
        // Legend: a swatch per reason, behind_layers at the left (docs/tracing.md lists them).
        legend(std::span<const Rgb>(reasons + 1, std::size_t(kUnknownReasons - 1)));
    } else if (kind == "fetches") {
        std::vector<std::uint32_t> f;
        for (std::size_t i = 0; i < n; ++i)
            if (isMirror(i)) f.push_back(c.info[i].x);
        std::sort(f.begin(), f.end());
        const float top = f.empty() ? 1.0f : float(std::max<std::uint32_t>(2, f[std::min(f.size() - 1, f.size() * 99 / 100)]));
        auto scale = [&](float v) { return std::log(std::max(v, 1.0f)) / std::log(top); };
        for (std::size_t i = 0; i < n; ++i) out.setGl(i, isMirror(i) ? ramp(scale(float(c.info[i].x))) : dimmed(frame, i));
        // Colour bar: 1 fetch at the left, the p99 at the right.
        const int bar = std::max(2, c.height / 40);
        for (int y = c.height - bar; y < c.height; ++y)
            for (int x = 0; x < c.width; ++x) out.set(x, y, ramp(float(x) / float(std::max(1, c.width - 1))));
    } else if (kind == "normal") {
        for (std::size_t i = 0; i < n; ++i)
            out.setGl(i, c.position[i].w > 0.5f ? glm::vec3(c.normal[i]) * 0.5f + 0.5f : Rgb(0.0f));
    } else if (kind == "position") {
        for (std::size_t i = 0; i < n; ++i)
            out.setGl(i, c.position[i].w > 0.5f ? glm::fract(glm::vec3(c.position[i])) : Rgb(0.0f));
    } else if (kind == "mirror") {
        for (std::size_t i = 0; i < n; ++i) out.setGl(i, isMirror(i) ? Rgb(1.0f) : dimmed(frame, i));
    } else if (kind == "probes") {
        out.image = frame;
        const CameraUniforms cam = makeCameraUniforms(scene.camera, scene.worldBounds(), c.width, c.height);
        const Rgb colours[4] = {{1.0f, 0.1f, 0.1f}, {0.1f, 1.0f, 0.2f}, {0.2f, 0.5f, 1.0f}, {1.0f, 0.9f, 0.1f}};
        for (std::size_t k = 0; k < stats.probes.size(); ++k) {
            const glm::vec4 clip = cam.clipFromWorld * glm::vec4(stats.probes[k], 1.0f);
            if (clip.w <= 0.0f) continue;  // behind the camera
            const int x = int(std::floor((clip.x / clip.w * 0.5f + 0.5f) * float(c.width)));
            const int y = c.height - 1 - int(std::floor((clip.y / clip.w * 0.5f + 0.5f) * float(c.height)));
            const int r = std::max(3, c.width / 64);
            for (int d = -r; d <= r; ++d)
                for (int w = -1; w <= 1; ++w) {
                    out.set(x + d, y + w, colours[k % 4]);
                    out.set(x + w, y + d, colours[k % 4]);
                }
        }
    } else {
        std::string valid;
        for (std::string_view k : debugViewKinds()) valid += std::string(valid.empty() ? "" : ", ") + std::string(k);
        throw Error(ErrorKind::Usage, "--debug " + std::string(kind) + ": unknown view (valid: " + valid + ")");
    }
    return out.image;
}

}  // namespace cubetrace
