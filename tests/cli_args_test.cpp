// Strict parsing of numeric command-line values.
#include <gtest/gtest.h>

#include <cubetrace/error.h>

#include "args.h"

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

}  // namespace
}  // namespace cubetrace
