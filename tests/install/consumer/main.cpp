// Renders a built-in scene headless through the installed library and writes a PNG: what a
// user's first program does. Exit 0 when the frame has mirror pixels the probes answered.
#include <cstdio>
#include <exception>

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>
#include <cubetrace/image_io.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: consumer OUT.png\n");
        return 2;
    }
    try {
        cubetrace::HeadlessContext context;
        const cubetrace::Scene scene = cubetrace::loadScene("sphere-room");
        const cubetrace::RenderOptions options{.width = 64, .height = 64, .probeSize = 64};
        cubetrace::Renderer renderer(scene, options);
        cubetrace::FrameStats stats;
        const cubetrace::Image image = renderer.render(&stats);
        cubetrace::writePng(argv[1], image);
        std::printf("cubetrace on %s: %dx%d, %llu mirror rays, %llu hit, %llu sky\n", cubetrace::glRenderer().c_str(), image.width, image.height,
                    static_cast<unsigned long long>(stats.rays.mirror), static_cast<unsigned long long>(stats.rays.hit),
                    static_cast<unsigned long long>(stats.rays.sky));
        return stats.rays.mirror > 0 && stats.rays.hit > 0 ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "consumer: %s\n", e.what());
        return 1;
    }
}
