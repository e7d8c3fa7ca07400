// The viewer's state without a window: edits through scripts (mirror moves, probes, options,
// views) must give the frame a renderer built from scratch on the edited scene gives, and bad
// edits must leave the viewer as it was.
#include <sstream>

#include <gtest/gtest.h>

#include <cmath>

#include <cubetrace/debug_views.h>
#include <cubetrace/error.h>
#include <cubetrace/renderer.h>

#include "script.h"
#include "testsupport/gl_fixture.h"
#include "viewer.h"

namespace cubetrace::viewer {
namespace {

class ViewerGlTest : public test::GlTest {};

RenderOptions small() { return {.width = 64, .height = 48, .probeSize = 32}; }

void run(Viewer& v, const std::string& script, int frames = 1) {
    const Script s = parseScript(script, "test.ctscript");
    for (int f = 0; f < frames; ++f) {
        for (const ScriptCommand* c : s.commandsAt(f)) v.apply(*c, s.source);
        v.renderFrame(0.0);
    }
}

/// What a renderer made for the viewer's scene as it is now, with the viewer's options, shows.
Image fresh(const Viewer& v, FrameCapture* capture = nullptr, FrameStats* stats = nullptr) {
    Renderer r(v.scene(), v.options());
    return r.render(stats, capture);
}

TEST_F(ViewerGlTest, MirrorEditsMatchAFreshRenderOfTheEditedScene) {
    // A scene's own probe (as a glTF probe node would give) stays put, and leaves the mirror
    // out (self = exact).
    Scene scene = loadScene("sphere-room");
    scene.probes = {glm::vec3(1.0f, 1.5f, 1.0f)};
    Viewer v(std::move(scene), small(), "sphere-room");
    run(v, "0 camera-pos 0,1.5,4.5\n");
    const Image before = v.shownImage();
    run(v, "0 mirror-move 0.5,0.3,0\n0 mirror-rotate 0,30,10\n0 mirror-scale 0.8\n");
    EXPECT_EQ(v.cost.stats.probesBaked, 0u);
    const Image after = v.shownImage();
    EXPECT_NE(after.rgba, before.rgba);
    EXPECT_EQ(after.rgba, fresh(v).rgba);
    EXPECT_FLOAT_EQ(v.mirrorEdit(0).scale, 0.8f);
}

TEST_F(ViewerGlTest, AutomaticProbesFollowTheMirror) {
    // Without probes of its own a scene gets automatic ones, placed around its mirrors: a moved
    // mirror re-places them (as a fresh renderer of the edited scene would) and re-bakes them.
    Scene scene = loadScene("sphere-room");
    scene.probes.clear();
    Viewer v(std::move(scene), small(), "sphere-room");
    const std::vector<glm::vec3> before = v.probes();
    run(v, "0 mirror-move 0.5,0.3,0\n");
    EXPECT_GE(v.cost.stats.probesBaked, 1u);
    EXPECT_NE(v.probes(), before);
    EXPECT_EQ(v.shownImage().rgba, fresh(v).rgba);
}

TEST_F(ViewerGlTest, HandPlacedProbesStayWhenTheMirrorMoves) {
    Scene scene = loadScene("sphere-room");
    scene.probes = {glm::vec3(1.0f, 1.5f, 1.0f)};
    Viewer v(std::move(scene), small(), "sphere-room");
    run(v, "0 probe-add 0,1,2\n0 probe-remove 0\n");
    ASSERT_EQ(v.probes().size(), 1u);
    EXPECT_EQ(v.probes()[0], glm::vec3(0, 1, 2));
    run(v, "0 mirror-move 0.3,0,0\n");
    EXPECT_EQ(v.cost.stats.probesBaked, 0u);  // the probes leave the mirror out (self = exact)
    EXPECT_EQ(v.shownImage().rgba, fresh(v).rgba);
    EXPECT_THROW(run(v, "0 probe-remove 0\n"), Error);  // never no probe at all
    run(v, "0 probes-auto\n");
    EXPECT_TRUE(v.probesAutomatic());
}

TEST_F(ViewerGlTest, DebugViewsShowWhatTheCommandLineWouldWrite) {
    Viewer v(loadScene("occluders"), small(), "occluders");
    run(v, "0 unresolved flag\n0 view status\n");
    FrameCapture capture;
    FrameStats stats;
    const Image frame = fresh(v, &capture, &stats);
    EXPECT_EQ(v.shownImage().rgba, debugView("status", v.scene(), capture, stats, frame).rgba);
    run(v, "0 view final\n");
    EXPECT_EQ(v.shownImage().rgba, frame.rgba);
}

TEST_F(ViewerGlTest, BadEditsLeaveTheViewerAsItWas) {
    Viewer v(loadScene("torus"), small(), "torus");
    run(v, "0 orbit 10\n");
    const RenderOptions before = v.options();
    try {
        run(v, "\n0 method nope\n");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("test.ctscript:2:"), std::string::npos) << e.what();
    }
    EXPECT_EQ(v.options().method, before.method);
    EXPECT_THROW(run(v, "0 probe-size 48\n"), Error);  // the hierarchy needs a power of two
    EXPECT_EQ(v.options().probeSize, before.probeSize);
    EXPECT_THROW(run(v, "0 select-mirror 7\n"), Error);
    const Camera camera = v.scene().camera;
    std::ostringstream onItself;
    onItself.precision(9);
    onItself << "0 camera-target " << camera.position.x << "," << camera.position.y << "," << camera.position.z << "\n";
    EXPECT_THROW(run(v, onItself.str()), Error);  // no view direction: refused, the camera stays
    EXPECT_EQ(v.scene().camera.target, camera.target);
    EXPECT_THROW(run(v, "0 time 1\n"), Error);  // nothing moves in the torus scene
    EXPECT_THROW(v.openScene("/no/such/file.gltf"), Error);
    EXPECT_EQ(v.scene().name, "torus");
    run(v, "0 view final\n");
    EXPECT_EQ(v.shownImage().rgba, fresh(v).rgba);
}

TEST_F(ViewerGlTest, APlanViewFromAScriptIsRenderAsTheCommandLine) {
    // Looking straight down the up axis is a plan view (Camera::imageUp), as `render` draws it;
    // the script refused it as "looking nowhere", and flying there turned the camera into NaN.
    Viewer v(loadScene("torus"), small(), "torus");
    run(v, "0 camera-pos 0,6,0\n0 camera-target 0,1,0\n");
    EXPECT_EQ(v.shownImage().rgba, fresh(v).rgba);
    run(v, "0 fly right 0.5\n");
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isfinite(v.scene().camera.position[k]));
    EXPECT_EQ(v.shownImage().rgba, fresh(v).rgba);
}

TEST_F(ViewerGlTest, AScriptedTimeIsTheTimeOfThatFrame) {
    // "time T" then the frame: the clock is not stepped by the frame's dt on top of it.
    Viewer v(loadScene("orbit"), small(), "orbit");
    const Script s = parseScript("0 time 2\n", "t.ctscript");
    for (const ScriptCommand* c : s.commandsAt(0)) v.apply(*c, s.source);
    v.renderFrame(1.0 / 60.0);
    EXPECT_DOUBLE_EQ(v.time(), 2.0);
    v.renderFrame(1.0 / 60.0);
    EXPECT_DOUBLE_EQ(v.time(), 2.0 + 1.0 / 60.0);
}

TEST_F(ViewerGlTest, AMethodThatRefusesTheSceneLeavesTheViewerWorking) {
    // planar fits one flat mirror: sphere-room's curved one makes the renderer throw as it is
    // built. The viewer must keep its method and go on rendering.
    Viewer v(loadScene("sphere-room"), small(), "sphere-room");
    run(v, "0 orbit 5\n");
    EXPECT_THROW(run(v, "0 method planar\n"), Error);
    EXPECT_EQ(v.options().method, "cubetrace");
    run(v, "0 orbit 5\n");
    EXPECT_EQ(v.shownImage().rgba, fresh(v).rgba);
    // And a scene the current method refuses does not replace the one loaded.
    Viewer flat(loadScene("planar"), [] {
        RenderOptions o = small();
        o.method = "planar";
        return o;
    }(), "planar");
    run(flat, "");
    EXPECT_THROW(flat.openScene("torus"), Error);
    EXPECT_EQ(flat.scene().name, "planar");
    run(flat, "0 orbit 3\n");
    EXPECT_EQ(flat.shownImage().rgba, fresh(flat).rgba);
}

TEST_F(ViewerGlTest, ARefusedProbeListLeavesTheProbesAsTheyWere) {
    Viewer v(loadScene("torus"), small(), "torus");
    run(v, "");
    const std::vector<glm::vec3> before = v.probes();
    EXPECT_THROW(v.setProbes(std::vector<glm::vec3>(std::size_t(kMaxProbes) + 1, glm::vec3(0, 1, 0))), Error);
    EXPECT_EQ(v.probes(), before);
    EXPECT_TRUE(v.probesAutomatic());
    run(v, "");
    EXPECT_EQ(v.shownImage().rgba, fresh(v).rgba);
}

TEST_F(ViewerGlTest, ResizingKeepsTheProbes) {
    Viewer v(loadScene("torus"), small(), "torus");
    run(v, "");
    v.setSize(80, 60);
    EXPECT_THROW(v.shownImage(), Error);  // the new targets hold no frame yet
    run(v, "");
    EXPECT_EQ(v.cost.stats.probesBaked, 0u);
    EXPECT_EQ(v.shownImage().width, 80);
    EXPECT_EQ(v.shownImage().rgba, fresh(v).rgba);
}

TEST_F(ViewerGlTest, OpenSceneStartsFromTheNewScenesView) {
    Viewer v(loadScene("torus"), small(), "torus");
    run(v, "0 probe-add 1,1,1\n0 orbit 30\n");
    v.openScene("orbit");
    EXPECT_TRUE(v.probesAutomatic());
    EXPECT_TRUE(v.hasAnimation());
    run(v, "0 time 2.5\n");
    EXPECT_EQ(v.shownImage().rgba, fresh(v).rgba);
}

}  // namespace
}  // namespace cubetrace::viewer
