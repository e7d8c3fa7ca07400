// Viewer scripts (apps/viewer/script.h): every verb's fields, frame specs, and an error with the
// line number for each way a line can be wrong.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <fstream>
#include <string>

#include <cubetrace/error.h>
#include <cubetrace/renderer.h>

#include "script.h"
#include "testsupport/temp_dir.h"

namespace cubetrace::viewer {
namespace {

/// The one command of a one-line script.
ScriptCommand only(const std::string& line) {
    const Script s = parseScript(line);
    EXPECT_EQ(s.commands.size(), 1u) << line;
    return s.commands.empty() ? ScriptCommand{} : s.commands.front();
}

/// The message of the Error(Usage) that parsing `text` throws ("" and a failure if none).
std::string usageError(const std::string& text) {
    try {
        parseScript(text);
        ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage) << e.what();
        return e.what();
    }
    return "";
}

/// Three lines, the third bad: the message must point at line 3 and contain `expected`.
void expectLine3Error(const std::string& bad, const std::string& expected) {
    const std::string message = usageError("0 reset-camera\n# fine so far\n" + bad + "\n1 reset-camera\n");
    EXPECT_NE(message.find("<script>:3: "), std::string::npos) << bad << " -> " << message;
    EXPECT_NE(message.find(expected), std::string::npos) << bad << " -> " << message;
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

TEST(ViewerScriptVerbs, ListsEveryVerbInEnumOrder) {
    const std::vector<VerbInfo>& verbs = scriptVerbs();
    ASSERT_EQ(verbs.size(), 27u);
    for (std::size_t i = 0; i < verbs.size(); ++i) {
        EXPECT_EQ(static_cast<std::size_t>(verbs[i].verb), i) << verbs[i].name;
        EXPECT_FALSE(verbs[i].name.empty());
    }
    EXPECT_EQ(verbs.front().name, "camera-pos");
    EXPECT_EQ(verbs[static_cast<std::size_t>(Verb::MirrorMove)].synopsis, "dx,dy,dz");
    EXPECT_EQ(verbs.back().name, "screenshot");
}

TEST(ViewerScriptVerbs, EveryVerbsSynopsisParses) {
    // A line built from each synopsis with plausible values must parse to that verb: the table
    // and the parser agree on names and arity.
    for (const VerbInfo& v : scriptVerbs()) {
        std::string line = "0 " + std::string(v.name);
        std::string synopsis(v.synopsis);
        std::size_t start = 0;
        while (start < synopsis.size()) {
            std::size_t end = synopsis.find(' ', start);
            if (end == std::string::npos) end = synopsis.size();
            const std::string word = synopsis.substr(start, end - start);
            start = end + 1;
            if (word.find(',') != std::string::npos)
                line += " 1,2,3";
            else if (word.find('|') != std::string::npos)
                line.append(" ").append(word, 0, word.find('|'));
            else if (word == "[COUNT]")
                continue;
            else if (word == "NAME" || word == "KIND" || word == "PATH")
                line += " word";
            else
                line += " 2";
        }
        const ScriptCommand c = only(line);
        EXPECT_EQ(c.verb, v.verb) << line;
    }
}

TEST(ViewerScriptVerbs, CameraVerbs) {
    ScriptCommand c = only("0 camera-pos 1,-2.5,3e1");
    EXPECT_EQ(c.verb, Verb::CameraPos);
    EXPECT_EQ(c.vector, glm::vec3(1.0f, -2.5f, 30.0f));
    c = only("0 camera-target 0,1,0");
    EXPECT_EQ(c.verb, Verb::CameraTarget);
    EXPECT_EQ(c.vector, glm::vec3(0.0f, 1.0f, 0.0f));
    c = only("0 fov 60");
    EXPECT_EQ(c.verb, Verb::Fov);
    EXPECT_EQ(c.number, 60.0f);
    EXPECT_EQ(only("0 fov 1").number, 1.0f);
    EXPECT_EQ(only("0 fov 179").number, 179.0f);
    c = only("0 orbit -12.5");
    EXPECT_EQ(c.verb, Verb::Orbit);
    EXPECT_EQ(c.number, -12.5f);
    c = only("0 fly right 0.25");
    EXPECT_EQ(c.verb, Verb::Fly);
    EXPECT_EQ(c.text, "right");
    EXPECT_EQ(c.number, 0.25f);
    EXPECT_EQ(only("0 fly forward -1").text, "forward");
    EXPECT_EQ(only("0 fly up +2").number, 2.0f);
    EXPECT_EQ(only("0 reset-camera").verb, Verb::ResetCamera);
}

TEST(ViewerScriptVerbs, RenderingVerbs) {
    ScriptCommand c = only("0 method cubetrace-hier");
    EXPECT_EQ(c.verb, Verb::Method);
    EXPECT_EQ(c.text, "cubetrace-hier");
    c = only("0 view fetches");
    EXPECT_EQ(c.verb, Verb::View);
    EXPECT_EQ(c.text, "fetches");
    c = only("0 bounces 8");
    EXPECT_EQ(c.verb, Verb::Bounces);
    EXPECT_EQ(c.integer, 8);
    EXPECT_EQ(only("0 bounces 1").integer, 1);
    for (const char* policy : {"exact", "envmap", "flag"}) {
        c = only(std::string("0 unresolved ") + policy);
        EXPECT_EQ(c.verb, Verb::Unresolved);
        EXPECT_EQ(c.text, policy);
    }
    for (const char* path : {"fragment", "compute"}) {
        c = only(std::string("0 path ") + path);
        EXPECT_EQ(c.verb, Verb::Path);
        EXPECT_EQ(c.text, path);
    }
    for (const char* self : {"exact", "probe"}) {
        c = only(std::string("0 self ") + self);
        EXPECT_EQ(c.verb, Verb::Self);
        EXPECT_EQ(c.text, self);
    }
    c = only("0 probe-size 4096");
    EXPECT_EQ(c.verb, Verb::ProbeSize);
    EXPECT_EQ(c.integer, 4096);
}

TEST(ViewerScriptVerbs, MirrorVerbs) {
    ScriptCommand c = only("0 select-mirror floor_mirror");
    EXPECT_EQ(c.verb, Verb::SelectMirror);
    EXPECT_EQ(c.text, "floor_mirror");
    EXPECT_EQ(only("0 select-mirror 2").text, "2");  // an index is resolved when it runs
    c = only("0 mirror-move 0.5,0,-1");
    EXPECT_EQ(c.verb, Verb::MirrorMove);
    EXPECT_EQ(c.vector, glm::vec3(0.5f, 0.0f, -1.0f));
    c = only("0 mirror-rotate 0,90,-45");
    EXPECT_EQ(c.verb, Verb::MirrorRotate);
    EXPECT_EQ(c.vector, glm::vec3(0.0f, 90.0f, -45.0f));
    c = only("0 mirror-scale 1.5");
    EXPECT_EQ(c.verb, Verb::MirrorScale);
    EXPECT_EQ(c.number, 1.5f);
}

TEST(ViewerScriptVerbs, ProbeVerbs) {
    ScriptCommand c = only("0 probe-add 1,2,3");
    EXPECT_EQ(c.verb, Verb::ProbeAdd);
    EXPECT_EQ(c.vector, glm::vec3(1.0f, 2.0f, 3.0f));
    EXPECT_EQ(only("0 probe-add-camera").verb, Verb::ProbeAddCamera);
    c = only("0 probe-move 3 -1,0,2");
    EXPECT_EQ(c.verb, Verb::ProbeMove);
    EXPECT_EQ(c.integer, 3);
    EXPECT_EQ(c.vector, glm::vec3(-1.0f, 0.0f, 2.0f));
    c = only("0 probe-remove 0");
    EXPECT_EQ(c.verb, Verb::ProbeRemove);
    EXPECT_EQ(c.integer, 0);
    c = only("0 probes-auto");
    EXPECT_EQ(c.verb, Verb::ProbesAuto);
    EXPECT_EQ(c.integer, cubetrace::kDefaultProbeBudget);  // the default BUDGET
    EXPECT_EQ(only("0 probes-auto 8").integer, 8);
}

TEST(ViewerScriptVerbs, SceneAndCaptureVerbs) {
    ScriptCommand c = only("0 animate on");
    EXPECT_EQ(c.verb, Verb::Animate);
    EXPECT_TRUE(c.on());
    c = only("0 animate off");
    EXPECT_EQ(c.text, "off");
    EXPECT_FALSE(c.on());
    c = only("0 time 2.5");
    EXPECT_EQ(c.verb, Verb::Time);
    EXPECT_EQ(c.number, 2.5f);
    EXPECT_EQ(only("0 time 0").number, 0.0f);
    c = only("0 rebake on");
    EXPECT_EQ(c.verb, Verb::Rebake);
    EXPECT_TRUE(c.on());
    c = only("0 markers off");
    EXPECT_EQ(c.verb, Verb::Markers);
    EXPECT_FALSE(c.on());
    c = only("0 screenshot out/mid-frame_1.png");
    EXPECT_EQ(c.verb, Verb::Screenshot);
    EXPECT_EQ(c.text, "out/mid-frame_1.png");
}

TEST(ViewerScriptFrames, ParsesEveryForm) {
    ScriptCommand c = only("7 reset-camera");
    EXPECT_EQ(c.firstFrame, 7);
    EXPECT_EQ(c.lastFrame, 7);
    c = only("3-29 orbit 12");
    EXPECT_EQ(c.firstFrame, 3);
    EXPECT_EQ(c.lastFrame, 29);
    c = only("5-5 orbit 12");
    EXPECT_EQ(c.firstFrame, 5);
    EXPECT_EQ(c.lastFrame, 5);
    c = only("15+ orbit 1");
    EXPECT_EQ(c.firstFrame, 15);
    EXPECT_EQ(c.lastFrame, -1);
    c = only("* markers on");
    EXPECT_EQ(c.firstFrame, 0);
    EXPECT_EQ(c.lastFrame, -1);
    c = only("10000000 reset-camera");
    EXPECT_EQ(c.firstFrame, 10'000'000);
}

TEST(ViewerScriptFrames, CommandsAtKeepsFileOrder) {
    const Script s = parseScript(
        "0-29 orbit 12\n"
        "15   screenshot out/mid.png\n"
        "*    markers on\n"
        "10+  fly up 1\n"
        "29   view fetches\n");
    ASSERT_EQ(s.commands.size(), 5u);
    auto verbsAt = [&](int frame) {
        std::vector<Verb> verbs;
        for (const ScriptCommand* c : s.commandsAt(frame)) verbs.push_back(c->verb);
        return verbs;
    };
    EXPECT_EQ(verbsAt(0), (std::vector<Verb>{Verb::Orbit, Verb::Markers}));
    EXPECT_EQ(verbsAt(9), (std::vector<Verb>{Verb::Orbit, Verb::Markers}));
    EXPECT_EQ(verbsAt(10), (std::vector<Verb>{Verb::Orbit, Verb::Markers, Verb::Fly}));
    EXPECT_EQ(verbsAt(15), (std::vector<Verb>{Verb::Orbit, Verb::Screenshot, Verb::Markers, Verb::Fly}));
    EXPECT_EQ(verbsAt(29), (std::vector<Verb>{Verb::Orbit, Verb::Markers, Verb::Fly, Verb::View}));
    EXPECT_EQ(verbsAt(30), (std::vector<Verb>{Verb::Markers, Verb::Fly}));
    EXPECT_EQ(verbsAt(1'000'000), (std::vector<Verb>{Verb::Markers, Verb::Fly}));
    EXPECT_TRUE(s.commandsAt(-1).empty());
    // The pointers are the script's own commands.
    EXPECT_EQ(s.commandsAt(15)[1], &s.commands[1]);
    EXPECT_EQ(s.lastFrame(), 29);
}

TEST(ViewerScriptFrames, LastFrame) {
    EXPECT_EQ(parseScript("").lastFrame(), -1);
    EXPECT_EQ(parseScript("# nothing\n\n").lastFrame(), -1);
    EXPECT_EQ(parseScript("* markers on").lastFrame(), 0);
    EXPECT_EQ(parseScript("3 reset-camera\n1-8 orbit 1").lastFrame(), 8);
    // The N of N+ counts: the run must reach it for the command to happen at all.
    EXPECT_EQ(parseScript("0-4 orbit 1\n40+ orbit 2").lastFrame(), 40);
}

TEST(ViewerScriptSyntax, CommentsBlankLinesAndWhitespace) {
    const Script s = parseScript(
        "# orbit the torus\n"
        "\n"
        "   \t  \n"
        "0-29\torbit   12   # 12 degrees every frame\n"
        "  15 screenshot out/mid.png#comment right after the path\n"
        "#29 view fetches\n"
        "29 view fetches\n",
        "demo.txt");
    EXPECT_EQ(s.source, "demo.txt");
    ASSERT_EQ(s.commands.size(), 3u);
    EXPECT_EQ(s.commands[0].line, 4);
    EXPECT_EQ(s.commands[0].number, 12.0f);
    EXPECT_EQ(s.commands[1].line, 5);
    EXPECT_EQ(s.commands[1].text, "out/mid.png");
    EXPECT_EQ(s.commands[2].line, 7);
    EXPECT_EQ(s.commands[2].text, "fetches");
}

TEST(ViewerScriptSyntax, CrlfAndByteOrderMark) {
    const Script s = parseScript("\xEF\xBB\xBF# made on Windows\r\n0 animate on\r\n\r\n2 screenshot a.png\r\n");
    ASSERT_EQ(s.commands.size(), 2u);
    EXPECT_EQ(s.commands[0].text, "on");
    EXPECT_TRUE(s.commands[0].on());
    EXPECT_EQ(s.commands[1].line, 4);
    EXPECT_EQ(s.commands[1].text, "a.png");
    // The last line needs no line ending.
    EXPECT_EQ(parseScript("0 fov 45").commands.at(0).number, 45.0f);
}

TEST(ViewerScriptErrors, UnknownVerbListsTheValidOnes) {
    expectLine3Error("0 orbt 12", "unknown verb 'orbt'");
    expectLine3Error("0 orbt 12", "camera-pos, camera-target, fov");
    expectLine3Error("0 ORBIT 12", "unknown verb");  // verbs are lower case
    expectLine3Error("0", "missing verb");
    expectLine3Error("orbit 12", "missing FRAMES before 'orbit'");
}

TEST(ViewerScriptErrors, ArgumentCountShowsTheSynopsis) {
    expectLine3Error("0 orbit", "orbit takes 1 argument, got 0 (usage: FRAMES orbit DEGREES)");
    expectLine3Error("0 orbit 1 2", "orbit takes 1 argument, got 2");
    expectLine3Error("0 reset-camera now", "reset-camera takes no arguments, got 1");
    expectLine3Error("0 fly up", "usage: FRAMES fly forward|right|up DISTANCE");
    expectLine3Error("0 probe-move 1", "usage: FRAMES probe-move INDEX x,y,z");
    expectLine3Error("0 probes-auto 1 2", "probes-auto takes 0 to 1 arguments, got 2");
    expectLine3Error("0 screenshot my shot.png", "screenshot takes 1 argument, got 2");
    expectLine3Error("0 camera-pos 1, 2, 3", "write vectors without spaces");
}

TEST(ViewerScriptErrors, BadNumbers) {
    expectLine3Error("0 fov 0.5", "fov '0.5': the field of view must be 1..179 degrees");
    expectLine3Error("0 fov 180", "1..179");
    expectLine3Error("0 fov nan", "finite");
    expectLine3Error("0 orbit inf", "finite");
    expectLine3Error("0 orbit 1e999", "out of the range");
    expectLine3Error("0 orbit 12deg", "expected a number");
    expectLine3Error("0 fly up x", "expected a number");
    expectLine3Error("0 bounces 0", "bounces '0': must be a whole number 1..8");
    expectLine3Error("0 bounces 9", "1..8");
    expectLine3Error("0 bounces 1.5", "expected a whole number 1..8");
    expectLine3Error("0 bounces 99999999999999999999", "1..8");
    expectLine3Error("0 probe-size 0", "1..4096");
    expectLine3Error("0 probe-size 4097", "1..4096");
    expectLine3Error("0 probes-auto 0", "1..8");
    expectLine3Error("0 probes-auto 9", "1..8");
    expectLine3Error("0 probe-remove -1", "a whole number >= 0");
    expectLine3Error("0 probe-move -2 0,0,0", "a whole number >= 0");
    expectLine3Error("0 mirror-scale 0", "the factor must be > 0");
    expectLine3Error("0 mirror-scale -2", "> 0");
    expectLine3Error("0 mirror-scale inf", "finite");
    expectLine3Error("0 time -1", "the time must be >= 0");
    expectLine3Error("0 time nan", "finite");
}

TEST(ViewerScriptErrors, BadVectorsNameTheLineAndVerb) {
    expectLine3Error("0 camera-pos 1,2", "camera-pos '1,2': expected three numbers x,y,z");
    expectLine3Error("0 camera-target 1,2,3,4", "camera-target");
    expectLine3Error("0 mirror-move nan,0,0", "finite");
    expectLine3Error("0 mirror-rotate a,b,c", "mirror-rotate");
    expectLine3Error("0 probe-add 1,,3", "probe-add");
    expectLine3Error("0 probe-move 0 1,2", "probe-move '1,2'");
}

TEST(ViewerScriptErrors, BadWords) {
    expectLine3Error("0 animate yes", "animate 'yes': expected on|off");
    expectLine3Error("0 rebake ON", "expected on|off");
    expectLine3Error("0 markers 1", "expected on|off");
    expectLine3Error("0 fly backward 1", "fly 'backward': expected forward|right|up");
    expectLine3Error("0 unresolved skip", "expected exact|envmap|flag");
    expectLine3Error("0 path vertex", "expected fragment|compute");
    expectLine3Error("0 self none", "expected exact|probe");
}

TEST(ViewerScriptErrors, BadFrames) {
    expectLine3Error("-1 reset-camera", "bad FRAMES '-1': frames cannot be negative");
    expectLine3Error("-3+ reset-camera", "negative");
    expectLine3Error("9-3 reset-camera", "bad FRAMES '9-3': the range ends before it starts");
    expectLine3Error("9-3 reset-camera", "3-9");
    expectLine3Error("a reset-camera", "bad FRAMES 'a'");
    expectLine3Error("1.5 reset-camera", "bad FRAMES");
    expectLine3Error("3- reset-camera", "bad FRAMES");
    expectLine3Error("1-2-3 reset-camera", "bad FRAMES");
    expectLine3Error("+ reset-camera", "bad FRAMES");
    expectLine3Error("** reset-camera", "bad FRAMES");
    expectLine3Error("+5 reset-camera", "bad FRAMES");
    expectLine3Error("10000001 reset-camera", "frame numbers go up to 10000000");
    expectLine3Error("0-99999999999999999999 reset-camera", "go up to");
    expectLine3Error("20000000+ reset-camera", "go up to");
}

TEST(ViewerScriptErrors, Limits) {
    expectLine3Error("0 screenshot " + std::string(5000, 'a') + ".png", "more than the limit of 4096");
    // A long comment counts too: the limit is on the line.
    expectLine3Error("# " + std::string(4100, '#'), "4096");
    expectLine3Error(std::string("0 method a\x01" "b"), "control character 0x01 at column 11");

    std::string big;
    while (big.size() <= (std::size_t(1) << 20)) big += "0 reset-camera\n";
    const std::string message = usageError(big);
    EXPECT_NE(message.find("<script>: the script has"), std::string::npos) << message;
    EXPECT_NE(message.find("1 MiB"), std::string::npos) << message;
}

TEST(ViewerScriptErrors, MessagesUseTheSourceName) {
    try {
        parseScript("0 reset-camera\n0 bogus\n", "shots/orbit.txt");
        ADD_FAILURE() << "accepted an unknown verb";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_EQ(std::string(e.what()).rfind("shots/orbit.txt:2: unknown verb 'bogus'", 0), 0u) << e.what();
    }
}

TEST(ViewerScriptFile, LoadsAFile) {
    test::TempDir dir;
    writeFile(dir / "orbit.txt", "0-9 orbit 36\r\n9 screenshot out.png\r\n");
    const Script s = loadScript(dir / "orbit.txt");
    EXPECT_EQ(s.source, (dir / "orbit.txt").string());
    ASSERT_EQ(s.commands.size(), 2u);
    EXPECT_EQ(s.lastFrame(), 9);
}

TEST(ViewerScriptFile, ErrorsNameTheFileAndLine) {
    test::TempDir dir;
    writeFile(dir / "bad.txt", "0 orbit 1\n\n5 fov 500\n");
    try {
        loadScript(dir / "bad.txt");
        ADD_FAILURE() << "accepted fov 500";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find((dir / "bad.txt").string() + ":3: fov '500'"), std::string::npos)
            << e.what();
    }
}

TEST(ViewerScriptFile, MissingFileIsInputError) {
    test::TempDir dir;
    const std::filesystem::path missing = dir / "nope.txt";
    try {
        loadScript(missing);
        ADD_FAILURE() << "loaded a missing file";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
    }
}

TEST(ViewerScriptFile, FolderIsInputError) {
    test::TempDir dir;
    try {
        loadScript(dir.path());
        ADD_FAILURE() << "loaded a folder";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_NE(std::string(e.what()).find(dir.path().string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
}

TEST(ViewerScriptFile, FifoIsInputErrorWithoutBlocking) {
    // Opening a FIFO with no writer would block forever: it must be refused before opening.
    test::TempDir dir;
    const std::filesystem::path fifo = dir / "pipe";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    try {
        loadScript(fifo);
        ADD_FAILURE() << "loaded a FIFO";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
}

TEST(ViewerScriptFile, TooBigFileIsInputError) {
    test::TempDir dir;
    std::filesystem::path big = dir / "big.txt";
    writeFile(big, std::string((std::size_t(1) << 20) + 1, '#'));
    try {
        loadScript(big);
        ADD_FAILURE() << "loaded a file over 1 MiB";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_NE(std::string(e.what()).find("1 MiB"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace cubetrace::viewer
