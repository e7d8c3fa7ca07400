// A reference traced once serves every method of the same frame, in memory and through its
// serialized (cache file) form, and is never used for rays it does not belong to.
#include <gtest/gtest.h>

#include <cubetrace/compare.h>

#include "testsupport/gl_fixture.h"

namespace cubetrace {
namespace {

class CompareReuseGlTest : public test::GlTest {};

void expectSameFigures(const CompareResult& a, const CompareResult& b) {
    EXPECT_EQ(a.mirrorPixels, b.mirrorPixels);
    EXPECT_EQ(a.hitAccuracy, b.hitAccuracy);
    EXPECT_EQ(a.hitAccuracyStrict, b.hitAccuracyStrict);
    EXPECT_EQ(a.falseHits, b.falseHits);
    EXPECT_EQ(a.unresolved, b.unresolved);
    EXPECT_EQ(a.mae, b.mae);
    EXPECT_EQ(a.ssim, b.ssim);
    EXPECT_TRUE(a.reference.rgba == b.reference.rgba);
    EXPECT_TRUE(a.error.rgba == b.error.rgba);
}

TEST_F(CompareReuseGlTest, ReusedReferenceGivesTheFiguresOfAFreshOne) {
    const Scene scene = loadScene("torus");
    const RenderOptions options{.width = 48, .height = 40, .probeSize = 32, .method = "envmap"};
    const CompareResult first = compareWithReference(scene, options);
    EXPECT_FALSE(first.referenceReused);
    ASSERT_FALSE(first.referenceFrame.empty());
    EXPECT_EQ(first.referenceFrame.rays(), first.mirrorPixels);
    EXPECT_EQ(first.referenceFrame.width(), 48);
    EXPECT_EQ(first.referenceFrame.bounces(), 3);

    RenderOptions exact = options;
    exact.method = "exact";
    const CompareResult fresh = compareWithReference(scene, exact);
    const CompareResult reused = compareWithReference(scene, exact, {.reference = &first.referenceFrame});
    EXPECT_TRUE(reused.referenceReused);
    EXPECT_EQ(reused.referenceMs, first.referenceMs);  // the time of the trace that made it
    expectSameFigures(fresh, reused);

    // Through the cache file's form.
    const std::optional<ReferenceFrame> loaded = ReferenceFrame::deserialize(first.referenceFrame.serialize());
    ASSERT_TRUE(loaded.has_value());
    const CompareResult fromBytes = compareWithReference(scene, exact, {.reference = &*loaded});
    EXPECT_TRUE(fromBytes.referenceReused);
    expectSameFigures(fresh, fromBytes);
}

TEST_F(CompareReuseGlTest, ReferenceOfAnotherFrameIsTracedAnew) {
    Scene scene = loadScene("torus");
    const RenderOptions options{.width = 40, .height = 40, .probeSize = 32, .method = "envmap"};
    const CompareResult first = compareWithReference(scene, options);
    // Another bounce budget, another camera, another size: none may reuse it.
    EXPECT_FALSE(compareWithReference(scene, options, {.bounces = 1, .reference = &first.referenceFrame}).referenceReused);
    RenderOptions bigger = options;
    bigger.width = 41;
    EXPECT_FALSE(compareWithReference(scene, bigger, {.reference = &first.referenceFrame}).referenceReused);
    scene.camera.position += glm::vec3(0.0f, 0.01f, 0.0f);
    const CompareResult moved = compareWithReference(scene, options, {.reference = &first.referenceFrame});
    EXPECT_FALSE(moved.referenceReused);
    expectSameFigures(moved, compareWithReference(scene, options));
}

TEST(ReferenceFrameTest, RejectsBytesThatAreNotAReference) {
    EXPECT_FALSE(ReferenceFrame::deserialize("").has_value());
    EXPECT_FALSE(ReferenceFrame::deserialize("not a reference at all, but long enough to hold a header").has_value());
    EXPECT_TRUE(ReferenceFrame().empty());
    EXPECT_EQ(ReferenceFrame().rays(), 0u);
}

TEST_F(CompareReuseGlTest, TruncatedOrAlteredBytesAreRejected) {
    const Scene scene = loadScene("planar");
    const CompareResult r = compareWithReference(scene, {.width = 24, .height = 24, .probeSize = 16, .method = "envmap"});
    const std::string bytes = r.referenceFrame.serialize();
    ASSERT_TRUE(ReferenceFrame::deserialize(bytes).has_value());
    EXPECT_FALSE(ReferenceFrame::deserialize(bytes.substr(0, bytes.size() - 1)).has_value());
    EXPECT_FALSE(ReferenceFrame::deserialize(bytes + "x").has_value());
    std::string version = bytes;
    version[7] = '9';  // the format's version digit
    EXPECT_FALSE(ReferenceFrame::deserialize(version).has_value());
}

}  // namespace
}  // namespace cubetrace
