// libFuzzer target: the viewer's script parser (apps/viewer/script.h) on any text, as
// cubetrace-view --script FILE reads it, then the frame queries the viewer makes of the result.
// A bad script must end in Error(Usage) "SOURCE:LINE: ..."; anything else (a crash, a sanitizer
// report, another exception, a command outside the ranges script.h and docs/viewer.md promise,
// or commandsAt/lastFrame disagreeing with the commands' frames) is a bug.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <cubetrace/error.h>

#include "script.h"

namespace {

using cubetrace::viewer::Script;
using cubetrace::viewer::ScriptCommand;
using cubetrace::viewer::Verb;

constexpr const char* kSource = "fuzz.ctscript";
constexpr int kMaxFrame = 10'000'000;  // script.cpp's kMaxFrame: FRAMES go up to it

[[noreturn]] void broken(const ScriptCommand* cmd, const char* what) {
    if (cmd)
        std::fprintf(stderr, "invariant broken: line %d: %s\n", cmd->line, what);
    else
        std::fprintf(stderr, "invariant broken: %s\n", what);
    std::abort();
}

void expect(bool ok, const ScriptCommand* cmd, const char* what) {
    if (!ok) broken(cmd, what);
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

bool covers(const ScriptCommand& c, int frame) {
    return frame >= c.firstFrame && (c.lastFrame < 0 || frame <= c.lastFrame);
}

/// One word of the line: the parser splits on blanks and cuts at '#'.
bool isWord(const std::string& s) {
    if (s.empty()) return false;
    for (const char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        if (c <= 0x20 || c == 0x7f || c == '#') return false;
    }
    return true;
}

/// What one parsed command may hold: the ranges of script.h's verb list and docs/viewer.md.
void checkCommand(const ScriptCommand& c) {
    const ScriptCommand* at = &c;
    expect(c.firstFrame >= 0 && c.firstFrame <= kMaxFrame, at, "firstFrame outside 0..10000000");
    expect(c.lastFrame == -1 || (c.lastFrame >= c.firstFrame && c.lastFrame <= kMaxFrame), at,
           "lastFrame is neither -1 nor in firstFrame..10000000");
    expect(std::isfinite(c.number), at, "non-finite number");
    expect(finite(c.vector), at, "non-finite vector");
    const auto oneOf = [&](std::initializer_list<std::string_view> choices) {
        for (std::string_view s : choices)
            if (c.text == s) return true;
        return false;
    };
    switch (c.verb) {
    case Verb::Fov: expect(c.number >= 1.0f && c.number <= 179.0f, at, "fov outside 1..179"); break;
    case Verb::Fly: expect(oneOf({"forward", "right", "up"}), at, "fly axis not forward|right|up"); break;
    case Verb::Method:
    case Verb::View:
    case Verb::SelectMirror:
    case Verb::Screenshot: expect(isWord(c.text), at, "name or path is not one word"); break;
    case Verb::Bounces: expect(c.integer >= 1 && c.integer <= 8, at, "bounces outside 1..8"); break;
    case Verb::Unresolved: expect(oneOf({"exact", "envmap", "flag"}), at, "unresolved not exact|envmap|flag"); break;
    case Verb::Path: expect(oneOf({"fragment", "compute"}), at, "path not fragment|compute"); break;
    case Verb::Self: expect(oneOf({"exact", "probe"}), at, "self not exact|probe"); break;
    case Verb::ProbeSize: expect(c.integer >= 1 && c.integer <= 4096, at, "probe-size outside 1..4096"); break;
    case Verb::MirrorScale: expect(c.number > 0.0f, at, "mirror-scale factor not > 0"); break;
    case Verb::ProbeMove:
    case Verb::ProbeRemove: expect(c.integer >= 0, at, "negative probe index"); break;
    case Verb::ProbesAuto: expect(c.integer >= 1 && c.integer <= 16, at, "probes-auto count outside 1..16"); break;
    case Verb::Animate:
    case Verb::Rebake:
    case Verb::Markers: expect(c.text == "on" || c.text == "off", at, "switch not on|off"); break;
    case Verb::Time: expect(c.number >= 0.0f, at, "negative time"); break;
    case Verb::CameraPos:
    case Verb::CameraTarget:
    case Verb::Orbit:
    case Verb::ResetCamera:
    case Verb::MirrorMove:
    case Verb::MirrorRotate:
    case Verb::ProbeAdd:
    case Verb::ProbeAddCamera: break;
    }
}

/// commandsAt(frame) must be exactly the commands whose range holds `frame`, in file order.
void checkFrame(const Script& script, int frame) {
    const std::vector<const ScriptCommand*> due = script.commandsAt(frame);
    for (const ScriptCommand* c : due)
        expect(covers(*c, frame), c, "commandsAt returned a command not due on that frame");
    std::size_t next = 0;
    for (const ScriptCommand& c : script.commands) {
        if (!covers(c, frame)) continue;
        expect(next < due.size() && due[next] == &c, &c, "commandsAt left out a due command or broke file order");
        ++next;
    }
    expect(next == due.size(), nullptr, "commandsAt returned more commands than are due");
}

void checkScript(const Script& script) {
    expect(script.source == kSource, nullptr, "the script lost its source name");
    int previousLine = 0;
    int last = -1;
    for (const ScriptCommand& c : script.commands) {
        expect(c.line > previousLine, &c, "line numbers not increasing");
        previousLine = c.line;
        checkCommand(c);
        last = std::max({last, c.firstFrame, c.lastFrame});
    }

    // lastFrame(): the largest frame any command names, -1 for none (script.h).
    const int lastFrame = script.lastFrame();
    expect(lastFrame == last, nullptr, "lastFrame() is not the largest frame a command names");
    checkFrame(script, 0);
    if (lastFrame < 0) return;
    checkFrame(script, lastFrame);
    expect(!script.commandsAt(lastFrame).empty(), nullptr, "no command due on lastFrame()");
    // Past lastFrame() only `N+` and `*` commands run.
    checkFrame(script, lastFrame + 1);
    for (const ScriptCommand* c : script.commandsAt(lastFrame + 1))
        expect(c->lastFrame == -1, c, "a bounded command is due after lastFrame()");
    // Each end of the first and the last command's range: the edges an off-by-one would miss.
    for (const ScriptCommand* c : {&script.commands.front(), &script.commands.back()}) {
        checkFrame(script, c->firstFrame);
        if (c->firstFrame > 0) checkFrame(script, c->firstFrame - 1);
        if (c->lastFrame >= 0) checkFrame(script, c->lastFrame);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    Script script;
    try {
        script = cubetrace::viewer::parseScript(text, kSource);
    } catch (const cubetrace::Error& e) {
        // A clear error is the expected answer to a bad script: Usage, naming the source first.
        if (e.kind() != cubetrace::ErrorKind::Usage) broken(nullptr, "parseScript threw an Error that is not Usage");
        if (!std::string_view(e.what()).starts_with(std::string(kSource) + ":"))
            broken(nullptr, "parseScript's message does not start with SOURCE:");
        return 0;
    }
    checkScript(script);
    return 0;
}
