// `cubetrace bench` end to end through the tool: the quick bench CI runs (files present and
// well formed, every row there, the report self-contained with its strips and plots), the
// reference cache, probe-less methods run once, the layers and budget sweeps, and usage errors.
// Its own test executable and ctest label "bench" (tests/CMakeLists.txt): it runs the whole
// tool several times.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "testsupport/temp_dir.h"

namespace cubetrace {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

struct CliRun {
    int code;
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

CliRun cli(const std::string& args) {
    test::TempDir tmp;
    const std::string cmd = std::string(CUBETRACE_CLI_PATH) + " " + args + " >" + (tmp / "out").string() + " 2>" +
                            (tmp / "err").string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(tmp / "out"), slurp(tmp / "err")};
}

Json readJson(const fs::path& p) {
    std::ifstream in(p);
    return Json::parse(in);  // throws, failing the test, on malformed JSON
}

// RFC 4180 fields of one line (no line breaks inside fields in our files).
std::vector<std::string> csvFields(const std::string& line) {
    std::vector<std::string> out(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
            out.back() += '"';
            ++i;
        } else if (c == '"') {
            quoted = !quoted;
        } else if (c == ',' && !quoted) {
            out.emplace_back();
        } else {
            out.back() += c;
        }
    }
    return out;
}

std::vector<std::vector<std::string>> readCsv(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::vector<std::string>> rows;
    std::string line;
    while (std::getline(in, line))
        if (!line.empty()) rows.push_back(csvFields(line));
    return rows;
}

std::string decodeBase64(std::string_view text) {
    std::string out;
    std::uint32_t acc = 0;
    int bits = 0;
    for (char c : text) {
        int v = -1;
        if (c >= 'A' && c <= 'Z') v = c - 'A';
        else if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
        else if (c >= '0' && c <= '9') v = c - '0' + 52;
        else if (c == '+') v = 62;
        else if (c == '/') v = 63;
        else break;  // '=' padding or the closing quote
        acc = (acc << 6) | std::uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out += char((acc >> bits) & 0xFF);
        }
    }
    return out;
}

std::size_t countOf(const std::string& haystack, const std::string& needle) {
    std::size_t n = 0;
    for (std::size_t p = haystack.find(needle); p != std::string::npos; p = haystack.find(needle, p + 1)) ++n;
    return n;
}

std::vector<std::string> methodNames() {
    const CliRun r = cli("methods");
    std::vector<std::string> names;
    std::istringstream in(r.out);
    std::string line;
    while (std::getline(in, line))
        if (!line.empty()) names.push_back(line.substr(0, line.find(' ')));
    return names;
}

// The keys of `cubetrace compare`'s metrics.json, which every bench row must carry.
Json compareMetrics() {
    test::TempDir dir;
    const CliRun r = cli("compare --scene planar --method envmap --size 16x16 --probe-size 16 --out-dir " + dir.path().string());
    EXPECT_EQ(r.code, 0) << r.err;
    return readJson(dir / "metrics.json");
}

TEST(BenchGlTest, QuickWritesWellFormedResultsAndReport) {
    test::TempDir dir;
    const fs::path out = dir / "b";
    const CliRun r = cli("bench --quick --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("hit acc."), std::string::npos) << r.out;  // the summary table
    EXPECT_NE(r.out.find("bytes/ray"), std::string::npos) << r.out;

    const Json j = readJson(out / "results.json");
    const std::vector<std::string> methods = methodNames();
    ASSERT_FALSE(methods.empty());
    const std::set<std::string> scenes = {"sphere-room", "torus", "planar"};
    const std::vector<int> probeSizes = {32, 64};
    EXPECT_EQ(j["options"]["methods"].get<std::vector<std::string>>(), methods);  // all of them by default
    EXPECT_EQ(j["options"]["probe_sizes"].get<std::vector<int>>(), probeSizes);
    // A layers sweep on one scene; the others and the summary at the default layers.
    const int defaultLayers = j["options"]["summary_layers"].get<int>();
    EXPECT_EQ(j["options"]["layers"].get<std::vector<int>>(), (std::vector<int>{1, defaultLayers}));
    EXPECT_EQ(j["options"]["sweep_scenes"].get<std::vector<std::string>>(), std::vector<std::string>{"sphere-room"});

    // One row per scene x method x probe size (x layer count, on the sweep scene, for methods
    // that trace layers); one per scene x method for methods without probes; none where the
    // method refused the scene (then it is listed under "skipped").
    const Json metrics = compareMetrics();
    std::map<std::pair<std::string, std::string>, std::vector<std::pair<int, int>>> runs;
    std::set<std::string> tracesLayers;  // methods whose probes had the layers asked for
    for (const Json& row : j["rows"]) {
        for (const auto& [key, value] : metrics.items()) EXPECT_TRUE(row.contains(key)) << "row lacks " << key;
        EXPECT_EQ(row["width"], 64);
        EXPECT_EQ(row["height"], 64);
        EXPECT_EQ(row["repeats"], 1);
        EXPECT_TRUE(scenes.count(row["scene"].get<std::string>())) << row["scene"];
        EXPECT_TRUE(row["time_ms"].contains("reflection"));
        EXPECT_TRUE(row["time_ms"].contains("total"));
        const double acc = row["hit_accuracy"].get<double>();
        EXPECT_TRUE(acc >= 0.0 && acc <= 1.0);
        // Bytes per ray where the method counts them (the cubemap tracers and exact), null
        // elsewhere rather than a 0 that reads as measured.
        const std::string m = row["method"].get<std::string>();
        if (m.rfind("cubetrace", 0) == 0 || m == "exact") {
            EXPECT_TRUE(row["bytes_per_ray"].is_number() && row["bytes_per_ray"].get<double>() > 0.0) << m << " " << row["bytes_per_ray"];
        } else {
            EXPECT_TRUE(row["bytes_per_ray"].is_null()) << m << " " << row["bytes_per_ray"];
        }
        // Every ray the probes did not answer alone has a reason, and only those.
        ASSERT_TRUE(row["unknown_reasons"].is_object()) << m;
        if (row["coverage"].is_number()) {
            double unknown = 0.0;
            for (const auto& [reason, count] : row["unknown_reasons"].items()) unknown += count.get<double>();
            EXPECT_NEAR(unknown, (1.0 - row["coverage"].get<double>()) * row["mirror_pixels"].get<double>(), 1e-6) << m;
        } else {
            EXPECT_TRUE(row["unknown_reasons"].empty()) << m;
        }
        runs[{row["scene"].get<std::string>(), row["method"].get<std::string>()}].emplace_back(row["probe_size"].get<int>(),
                                                                                                 row["layers"].get<int>());
        if (row["layers"] == defaultLayers) tracesLayers.insert(row["method"].get<std::string>());
    }
    EXPECT_TRUE(tracesLayers.count("cubetrace"));
    EXPECT_FALSE(tracesLayers.count("envmap"));  // reads one layer: one row per probe size
    std::set<std::pair<std::string, std::string>> skipped;
    for (const Json& s : j["skipped"]) {
        skipped.insert({s["scene"].get<std::string>(), s["method"].get<std::string>()});
        EXPECT_FALSE(s["reason"].get<std::string>().empty());
    }
    for (const std::string& scene : scenes)
        for (const std::string& method : methods) {
            const auto it = runs.find({scene, method});
            if (skipped.count({scene, method})) {
                EXPECT_EQ(it, runs.end()) << scene << " " << method << " both skipped and run";
                continue;
            }
            ASSERT_NE(it, runs.end()) << scene << " " << method << " neither run nor skipped";
            if (it->second == std::vector<std::pair<int, int>>{{0, 0}}) continue;  // no probes: one run
            std::vector<std::pair<int, int>> expected;
            for (int size : probeSizes) {
                if (!tracesLayers.count(method)) expected.emplace_back(size, 1);
                else if (scene == "sphere-room") expected.insert(expected.end(), {{size, 1}, {size, defaultLayers}});
                else expected.emplace_back(size, defaultLayers);
            }
            EXPECT_EQ(it->second, expected) << scene << " " << method;
        }
    EXPECT_TRUE(skipped.count({"sphere-room", "planar"}));  // planar refuses curved mirrors
    EXPECT_FALSE(skipped.count({"planar", "planar"}));
    for (const Json& row : j["rows"])
        if (row["scene"] == "planar" && row["method"] == "planar") {
            EXPECT_GE(row["hit_accuracy"].get<double>(), 0.99);
        }
    EXPECT_FALSE(j["summary"].empty());

    // results.csv: the same rows, a column per scalar metrics key and per timed pass.
    const auto csv = readCsv(out / "results.csv");
    ASSERT_EQ(csv.size(), j["rows"].size() + 1);
    const std::vector<std::string>& header = csv[0];
    const auto column = [&](const std::string& name) { return std::find(header.begin(), header.end(), name) != header.end(); };
    for (const auto& [key, value] : metrics.items()) {
        if (value.is_object()) continue;  // time_ms: one column per pass, checked below
        EXPECT_TRUE(column(key)) << "CSV lacks column " << key;
    }
    for (const Json& row : j["rows"])
        for (const auto& [pass, ms] : row["time_ms"].items()) EXPECT_TRUE(column("time_ms_" + pass)) << pass;
    for (std::size_t i = 1; i < csv.size(); ++i) {
        EXPECT_EQ(csv[i].size(), header.size()) << "CSV line " << i;
        EXPECT_EQ(csv[i][0], j["rows"][i - 1]["scene"].get<std::string>());
        EXPECT_EQ(csv[i][1], j["rows"][i - 1]["method"].get<std::string>());
    }

    // report.html: self-contained, a strip of inlined PNGs and two plots per scene.
    const std::string html = slurp(out / "report.html");
    EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
    EXPECT_NE(html.find("</html>"), std::string::npos);
    EXPECT_EQ(html.find("src=\"http"), std::string::npos) << "the report must not load anything";
    EXPECT_EQ(html.find("href=\"http"), std::string::npos);
    bool anyFetches = false;
    for (const Json& row : j["rows"]) anyFetches |= !row["fetches_mean"].is_null();
    EXPECT_GE(countOf(html, "<svg"), scenes.size() * (anyFetches ? 2 : 1));
    EXPECT_NE(html.find("Texture fetches per ray"), std::string::npos);
    EXPECT_NE(html.find("Hit accuracy vs reflection time"), std::string::npos);
    EXPECT_NE(html.find("<th>bytes / ray</th>"), std::string::npos);  // the summary table's column
    EXPECT_EQ(countOf(html, "Coverage vs probe layers"), 1u);  // the sweep scene only
    // Per scene: the reference, and for every method that ran its frame and its heatmap.
    const std::string img = "<img src=\"data:image/png;base64,";
    EXPECT_GE(countOf(html, img), scenes.size() * (1 + 2 * methods.size()) - 2 * skipped.size());
    const std::string png = decodeBase64(std::string_view(html).substr(html.find(img) + img.size(), 64));
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    for (const std::string& s : scenes) EXPECT_NE(html.find("<h2 id=\"scene-" + s + "\""), std::string::npos) << s;

    EXPECT_NE(slurp(out / "results.md").find("| bytes / ray |"), std::string::npos);
    for (const Json& line : j["summary"])
        if (line["method"] == "cubetrace" || line["method"] == "envmap") {
            EXPECT_EQ(line["bytes_per_ray"].is_number(), line["method"] == "cubetrace") << line.dump();
        }
    EXPECT_TRUE(fs::exists(out / "summary.txt"));
    std::size_t cached = 0;
    for (const auto& e : fs::directory_iterator(out / "cache")) cached += e.path().extension() == ".bin";
    EXPECT_EQ(cached, scenes.size());
}

TEST(BenchGlTest, ProbelessMethodsRunOnceAndTheReferenceIsCached) {
    test::TempDir dir;
    const std::string args =
        "bench --scenes planar --methods envmap,exact,planar --size 24x20 --probe-sizes 8,16 --repeat 2 --out " +
        (dir / "b").string();
    ASSERT_EQ(cli(args).code, 0);
    Json j = readJson(dir / "b" / "results.json");
    std::vector<std::pair<std::string, int>> rows;
    for (const Json& row : j["rows"]) rows.emplace_back(row["method"].get<std::string>(), row["probe_size"].get<int>());
    const std::vector<std::pair<std::string, int>> expected = {{"envmap", 8}, {"envmap", 16}, {"exact", 0}, {"planar", 0}};
    EXPECT_EQ(rows, expected);
    for (const Json& row : j["rows"]) {
        EXPECT_EQ(row["repeats"], 2);
        EXPECT_EQ(row["time_ms_samples"]["reflection"].size(), 2u);
        EXPECT_LE(row["time_ms_min"]["reflection"].get<double>(), row["time_ms"]["reflection"].get<double>());
        EXPECT_LE(row["time_ms"]["reflection"].get<double>(), row["time_ms_max"]["reflection"].get<double>());
    }
    // Traced once, for the first row; reused by the others.
    EXPECT_FALSE(j["rows"][0]["reference_reused"].get<bool>());
    for (std::size_t i = 1; i < j["rows"].size(); ++i) EXPECT_TRUE(j["rows"][i]["reference_reused"].get<bool>());
    EXPECT_EQ(j["scenes"][0]["reference_source"], "traced");

    // A second run into the same folder takes the reference from the cache, with the same figures.
    ASSERT_EQ(cli(args).code, 0);
    const Json again = readJson(dir / "b" / "results.json");
    for (std::size_t i = 0; i < again["rows"].size(); ++i) {
        EXPECT_TRUE(again["rows"][i]["reference_reused"].get<bool>());
        EXPECT_EQ(again["rows"][i]["hit_accuracy"], j["rows"][i]["hit_accuracy"]);
        EXPECT_EQ(again["rows"][i]["mae"], j["rows"][i]["mae"]);
    }
    EXPECT_NE(again["scenes"][0]["reference_source"].get<std::string>().find("cache"), std::string::npos);

    // A damaged cache file is traced anew, not trusted.
    for (const auto& e : fs::directory_iterator(dir / "b" / "cache")) std::ofstream(e.path(), std::ios::trunc) << "garbage";
    ASSERT_EQ(cli(args).code, 0);
    const Json third = readJson(dir / "b" / "results.json");
    EXPECT_FALSE(third["rows"][0]["reference_reused"].get<bool>());
    EXPECT_EQ(third["rows"][0]["hit_accuracy"], j["rows"][0]["hit_accuracy"]);
}

// A layers sweep of the default method: a row per layer count, each with its coverage, the
// columns that say which run a row is, and the coverage-vs-layers plot in the report.
TEST(BenchGlTest, LayersSweepHasARowPerLayerCountAndTheCoveragePlot) {
    test::TempDir dir;
    const fs::path out = dir / "b";
    const CliRun r = cli("bench --scenes sphere-room --methods cubetrace --size 32x32 --probe-sizes 32 --layers 1,2 "
                         "--probe-budgets 1 --unresolved flag --repeat 1 --out " + out.string());
    ASSERT_EQ(r.code, 0) << r.err;
    const Json j = readJson(out / "results.json");
    EXPECT_EQ(j["options"]["layers"].get<std::vector<int>>(), (std::vector<int>{1, 2}));
    EXPECT_EQ(j["options"]["probe_budgets"].get<std::vector<int>>(), std::vector<int>{1});
    EXPECT_EQ(j["options"]["unresolved"], "flag");
    EXPECT_EQ(j["options"]["summary_layers"], 1);  // the default (4) not run: the first listed
    ASSERT_EQ(j["rows"].size(), 2u);
    for (int i = 0; i < 2; ++i) {
        const Json& row = j["rows"][i];
        EXPECT_EQ(row["layers"], i + 1);  // in list order, whatever order they ran in
        EXPECT_EQ(row["probe_budget"], 1);
        EXPECT_EQ(row["probe_source"], "auto");  // sphere-room: automatic placement
        EXPECT_EQ(row["probe_count"], 1);  // the budget
        EXPECT_EQ(row["probe_count"].get<std::size_t>(), row["probes"].size());
        ASSERT_TRUE(row["coverage"].is_number()) << row["coverage"];
    }
    // A second layer can only add surfaces a ray may stop at or pass behind: with the same single
    // probe it answers at least the rays one layer did (the probe may move with the layer count,
    // so this is what the default placement gives here, not a law).
    EXPECT_GE(j["rows"][1]["coverage"].get<double>(), j["rows"][0]["coverage"].get<double>());

    const auto csv = readCsv(out / "results.csv");
    ASSERT_EQ(csv.size(), 3u);
    const auto col = [&](const std::string& name) {
        const auto it = std::find(csv[0].begin(), csv[0].end(), name);
        EXPECT_NE(it, csv[0].end()) << "CSV lacks column " << name;
        return std::size_t(it - csv[0].begin());
    };
    for (int i = 1; i <= 2; ++i) {
        EXPECT_EQ(csv[i][col("layers")], std::to_string(i));
        EXPECT_EQ(csv[i][col("probe_budget")], "1");
        EXPECT_EQ(csv[i][col("probe_count")], j["rows"][i - 1]["probe_count"].dump());
        EXPECT_FALSE(csv[i][col("coverage")].empty());
    }

    const std::string html = slurp(out / "report.html");
    EXPECT_NE(html.find("Coverage vs probe layers (cubetrace, 32²)"), std::string::npos);
    EXPECT_NE(html.find("Fetches per ray vs layers"), std::string::npos);
    EXPECT_EQ(countOf(html, "<svg"), 4u);  // fetches and cost, coverage and fetches against layers
    EXPECT_NE(slurp(out / "results.md").find("| layers | budget | probes |"), std::string::npos);

    // One layer count: no layer plots.
    const CliRun one = cli("bench --scenes sphere-room --methods cubetrace --size 32x32 --probe-sizes 32 --layers 2 "
                           "--probe-budgets 1 --repeat 1 --out " + out.string());
    ASSERT_EQ(one.code, 0) << one.err;
    EXPECT_EQ(slurp(out / "report.html").find("Coverage vs probe layers"), std::string::npos);
}

// envmap reads one probe layer: once per probe size and budget, not per layer count. Fixed
// probes (--probes) leave the budget unused: one run, and no budget in the row.
TEST(BenchGlTest, RunsThatWouldRepeatAFrameRunOnce) {
    test::TempDir dir;
    const fs::path out = dir / "b";
    const std::string common = "bench --scenes sphere-room --methods envmap,cubetrace --size 16x16 --probe-sizes 16 "
                               "--layers 1,2 --probe-budgets 1,2 --repeat 1 --out " + out.string();
    const auto runs = [&](const Json& j) {
        std::vector<std::tuple<std::string, int, Json>> v;
        for (const Json& row : j["rows"])
            v.emplace_back(row["method"].get<std::string>(), row["layers"].get<int>(), row["probe_budget"]);
        return v;
    };
    CliRun r = cli(common);
    ASSERT_EQ(r.code, 0) << r.err;
    using Run = std::tuple<std::string, int, Json>;
    EXPECT_EQ(runs(readJson(out / "results.json")),
              (std::vector<Run>{{"envmap", 1, 1}, {"envmap", 1, 2}, {"cubetrace", 1, 1}, {"cubetrace", 2, 1},
                                {"cubetrace", 1, 2}, {"cubetrace", 2, 2}}));

    r = cli(common + " --probes -0.75,1.25,-0.25");
    ASSERT_EQ(r.code, 0) << r.err;
    const Json j = readJson(out / "results.json");
    EXPECT_EQ(runs(j), (std::vector<Run>{{"envmap", 1, nullptr}, {"cubetrace", 1, nullptr}, {"cubetrace", 2, nullptr}}));
    for (const Json& row : j["rows"]) {
        EXPECT_EQ(row["probe_source"], "probes");
        EXPECT_EQ(row["probe_count"], 1);
    }
}

TEST(BenchGlTest, BadFlagsAreUsageErrors) {
    test::TempDir dir;
    const std::string out = " --out " + (dir / "b").string();
    for (const char* args : {"--repeat 0", "--probe-sizes 0", "--probe-sizes 64,x", "--probe-sizes 64,64", "--methods nope",
                             "--methods envmap,envmap", "--scenes nope", "--size 0x5", "--scenes ,", "--layers 0",
                             "--layers 9", "--layers 1,1", "--probe-budgets 0", "--probe-budgets 9", "--unresolved nope",
                             "--self nope", "--placement nope", "--probes 1,2", "--probes 1,2,x"}) {
        const CliRun r = cli(std::string("bench --quick ") + args + out);
        EXPECT_EQ(r.code, 2) << args << ": " << r.err;
        EXPECT_FALSE(r.err.empty()) << args;
    }
    EXPECT_EQ(cli("bench --quick").code, 2);  // --out is required
    const CliRun r = cli("bench --quick --methods nope" + out);
    EXPECT_NE(r.err.find("envmap"), std::string::npos) << "lists the valid methods: " << r.err;
}

}  // namespace
}  // namespace cubetrace
