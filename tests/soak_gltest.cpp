// Soak: the orbit scene's box moved every frame, the scene re-uploaded (Renderer::sceneChanged)
// and the probes re-baked, 500 times. Whatever a frame creates it must release: the GL objects
// alive (counted by the RAII layer) and the process' resident memory stay flat.
#include <cstdio>
#include <fstream>
#include <string>

#include <malloc.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

#include "gl/objects.h"
#include "scene/builtin_scenes.h"
#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class SoakGlTest : public test::GlTest {};

/// Resident set size of this process, in KiB (the second field of /proc/self/statm is pages).
long residentKiB() {
    // Hand freed heap pages back first: otherwise glibc keeps them resident in its arenas
    // (several MiB up and down from frame to frame with Embree's and Mesa's threads), which
    // would hide a real leak or fake one. What stays resident after that is in use.
    malloc_trim(0);
    std::ifstream statm("/proc/self/statm");
    long size = 0, resident = 0;
    statm >> size >> resident;
    return resident * (::sysconf(_SC_PAGESIZE) / 1024);
}

std::array<int, std::size_t(gl::ObjectType::Count)> liveObjects() {
    std::array<int, std::size_t(gl::ObjectType::Count)> out{};
    for (std::size_t t = 0; t < out.size(); ++t) out[t] = gl::liveObjectCount(gl::ObjectType(t));
    return out;
}

// Under AddressSanitizer freed memory waits in a quarantine (256 MiB), so resident memory grows
// by design and every frame is several times slower: there LeakSanitizer checks for leaks
// instead, and fewer frames still show whether the GL object count stays flat.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

TEST_F(SoakGlTest, FiveHundredFramesWithAMovingObjectKeepObjectsAndMemoryFlat) {
    constexpr int kFrames = kAddressSanitizer ? 120 : 500, kWarmUp = 50;
    const int before = gl::liveObjectCount();
    {
        Scene scene = loadScene("orbit");
        // The default method: the one with the most per-scene GPU data (probes and the mirrors'
        // BVH), all of it rebuilt by sceneChanged.
        Renderer renderer(scene, {.width = 32, .height = 32, .probeSize = 16});
        std::array<int, std::size_t(gl::ObjectType::Count)> atWarmUp{};
        long rssWarmUp = 0;
        for (int frame = 1; frame <= kFrames; ++frame) {
            builtin::setOrbitTime(scene, float(frame) / 60.0f);
            renderer.sceneChanged();
            FrameStats stats;
            (void)renderer.render(&stats);
            ASSERT_GT(stats.mirrorPixels, 0u) << "frame " << frame;
            if (frame == kWarmUp) {
                // After 50 frames allocator pools and the driver's caches have settled.
                atWarmUp = liveObjects();
                rssWarmUp = residentKiB();
            }
        }
        const long rssEnd = residentKiB();
        EXPECT_EQ(liveObjects(), atWarmUp) << "GL objects leak per frame";
        std::printf("soak: resident memory %ld KiB at frame %d, %ld KiB at frame %d (%+ld KiB)\n", rssWarmUp, kWarmUp,
                    rssEnd, kFrames, rssEnd - rssWarmUp);
        RecordProperty("rss_kib_frame_50", std::to_string(rssWarmUp));
        RecordProperty("rss_kib_frame_500", std::to_string(rssEnd));
        // A leak of one small buffer per frame (a 32x32 image, 4 KiB) would add 1.8 MiB over
        // the 450 frames; 1 MiB of slack covers allocator noise.
        if (!kAddressSanitizer) {
            EXPECT_LT(rssEnd - rssWarmUp, 1024) << "resident memory grew";
        }
    }
    EXPECT_EQ(gl::liveObjectCount(), before) << "the renderer left GL objects behind";
}

}  // namespace
}  // namespace cubetrace
