// Strict parsing of numeric command-line values.
#include <gtest/gtest.h>

#include <fstream>

#include <cubetrace/error.h>

#include "args.h"
#include "tool_args.h"
#include "testsupport/temp_dir.h"

namespace cubetrace {
namespace {

TEST(CliArgs, ParsesSize) {
    EXPECT_EQ(cli::parseSize("256x128", "--size", 8192), std::make_pair(256, 128));
    EXPECT_EQ(cli::parseSize("8192X1", "--size", 8192), std::make_pair(8192, 1));
}

TEST(CliArgs, RejectsBadSizes) {
    for (const char* bad : {"0x10", "10x0", "8193x10", "-5x5", "10", "x", "10x", "10x10x10", "axb", "1e3x2", ""}) {
        try {
            cli::parseSize(bad, "--size", 8192);
            ADD_FAILURE() << "accepted " << bad;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Usage) << bad;
            EXPECT_NE(std::string(e.what()).find("--size"), std::string::npos) << e.what();
        }
    }
}

TEST(CliArgs, ParsesVectors) {
    EXPECT_EQ(cli::parseVec3("1,-2.5, 3e1", "--camera-pos"), glm::vec3(1.0f, -2.5f, 30.0f));
    EXPECT_EQ(cli::parseVec3("+1,0,0", "--camera-pos"), glm::vec3(1.0f, 0.0f, 0.0f));
    const std::vector<glm::vec3> list = cli::parseVec3List("0,0,0;1,2,3", "--probes");
    ASSERT_EQ(list.size(), 2u);
    EXPECT_EQ(list[1], glm::vec3(1.0f, 2.0f, 3.0f));
}

TEST(CliArgs, RejectsBadVectors) {
    for (const char* bad : {"", "1,2", "1,2,3,4", "1,,3", "a,b,c", "nan,0,0", "inf,0,0", "1e999,0,0", "1,2,3;"}) {
        EXPECT_THROW(cli::parseVec3List(bad, "--probes"), Error) << bad;
    }
}

TEST(CliArgs, ParsesSunPositions) {
    EXPECT_EQ(cli::parseSunAngles("120,35", "--sun"), (cli::SunAngles{120.0, 35.0}));
    EXPECT_EQ(cli::parseSunAngles("-40, 90", "--sun"), (cli::SunAngles{-40.0, 90.0}));
    for (const char* bad : {"", "120", "120,35,1", "a,b", "0,91", "0,-90.5", "nan,0"}) {
        try {
            cli::parseSunAngles(bad, "--sun");
            ADD_FAILURE() << "accepted " << bad;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Usage) << bad;
            EXPECT_NE(std::string(e.what()).find("--sun"), std::string::npos) << e.what();
        }
    }
}

TEST(CliArgs, ParsesSunSweepsWithTheirEndsAndWithoutRepeatingAFullTurn) {
    // A full turn of azimuth stops short of its start again; elevations keep both ends.
    const std::vector<cli::SunAngles> sweep = cli::parseSunSweep("0:360:10,0:90:5", "--sun-sweep");
    ASSERT_EQ(sweep.size(), 36u * 19u);
    EXPECT_EQ(sweep.front(), (cli::SunAngles{0.0, 0.0}));
    EXPECT_EQ(sweep[18], (cli::SunAngles{0.0, 90.0}));
    EXPECT_EQ(sweep.back(), (cli::SunAngles{350.0, 90.0}));
    // A part of a turn keeps both ends, steps that do not divide the range stop before the end.
    EXPECT_EQ(cli::parseSunSweep("90:180:45,10:10:5", "--sun-sweep").size(), 3u);
    EXPECT_EQ(cli::parseSunSweep("0:100:30,0:20:7", "--sun-sweep").size(), 4u * 3u);
    EXPECT_NEAR(cli::parseSunSweep("0:0.3:0.1,0:0:1", "--sun-sweep").back().azimuth, 0.3, 1e-12);
    for (const char* bad : {"", "0:360:10", "0:360,0:90:5", "0:360:0,0:90:5", "10:0:5,0:90:5", "0:360:10,0:95:5",
                            "0:360:0.001,0:90:0.001", "0:360:10:1,0:90:5"}) {
        EXPECT_THROW(cli::parseSunSweep(bad, "--sun-sweep"), Error) << bad;
    }
}

TEST(CliArgs, ReadsEyePointsFromAFileAndNamesTheBadLine) {
    test::TempDir dir;
    const std::string path = (dir / "eyes.txt").string();
    std::ofstream(path) << "# an eye box\n-0.37,1.2,0.3\n\n  -0.3,1.25,0.3\n";
    const std::vector<glm::vec3> eyes = cli::readPointsFile(path, "--eyes");
    ASSERT_EQ(eyes.size(), 2u);
    EXPECT_EQ(eyes[1], glm::vec3(-0.3f, 1.25f, 0.3f));
    std::ofstream(path) << "0,0,0\n1,2\n";
    try {
        cli::readPointsFile(path, "--eyes");
        ADD_FAILURE() << "accepted a line of two numbers";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_NE(std::string(e.what()).find("eyes.txt:2"), std::string::npos) << e.what();
    }
    std::ofstream(path) << "# nothing\n";
    EXPECT_THROW(cli::readPointsFile(path, "--eyes"), Error);
    EXPECT_THROW(cli::readPointsFile((dir / "missing.txt").string(), "--eyes"), Error);
}

TEST(CliArgs, StatsJsonGivesNullsForWhatAMethodDoesNotHave) {
    // exact has no probes and counts no fetches: no probe share of 1.0, no mean of 0 fetches.
    Scene scene;
    FrameStats stats;
    stats.method = "exact";
    stats.rays.mirror = 10;
    stats.rays.hit = 10;
    const nlohmann::json none = cli::statsJson(scene, stats);
    for (const char* key : {"probe_answered", "probe_share", "fallback_share", "fetches_mean", "fetches_max"})
        EXPECT_TRUE(none["rays"][key].is_null()) << key;
    stats.method = "cubetrace";
    stats.probeSize = 64;
    stats.countsFetches = true;
    stats.rays.fetches = 200;
    stats.rays.fallback = 2;
    const nlohmann::json some = cli::statsJson(scene, stats);
    EXPECT_EQ(some["rays"]["probe_answered"], 8);
    EXPECT_DOUBLE_EQ(some["rays"]["probe_share"].get<double>(), 0.8);
    EXPECT_DOUBLE_EQ(some["rays"]["fetches_mean"].get<double>(), 20.0);
}

}  // namespace
}  // namespace cubetrace
