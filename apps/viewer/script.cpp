// Viewer scripts: the line grammar of script.h, checked strictly so that a typo stops the run
// with its line number instead of silently doing nothing on frame 0. Only syntax and ranges are
// checked here; names (methods, views, mirrors) need the scene and are checked when they run.
#include "script.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>
#include <system_error>
#include <utility>

#include <cubetrace/error.h>
#include <cubetrace/renderer.h>

#include "args.h"

namespace cubetrace::viewer {

namespace {

// Bounds on what a script may ask for, so a wrong file (a binary, a log) fails with a message
// instead of filling memory. A hand-written or generated script stays far below them.
constexpr std::size_t kMaxScriptBytes = std::size_t(1) << 20;  // 1 MiB
constexpr std::size_t kMaxLineChars = 4096;
constexpr long long kMaxFrame = 10'000'000;  // about 46 hours at 60 frames per second

// In the enum's order, as scriptVerbs() promises (checked below). The synopsis is also the
// arity: each word is one argument, a word in [brackets] an optional one.
constexpr std::array<VerbInfo, 27> kVerbs{{
    {Verb::CameraPos, "camera-pos", "x,y,z"},
    {Verb::CameraTarget, "camera-target", "x,y,z"},
    {Verb::Fov, "fov", "DEGREES"},
    {Verb::Orbit, "orbit", "DEGREES"},
    {Verb::Fly, "fly", "forward|right|up DISTANCE"},
    {Verb::ResetCamera, "reset-camera", ""},
    {Verb::Method, "method", "NAME"},
    {Verb::View, "view", "KIND"},
    {Verb::Bounces, "bounces", "N"},
    {Verb::Unresolved, "unresolved", "exact|envmap|flag"},
    {Verb::Path, "path", "fragment|compute"},
    {Verb::Self, "self", "exact|probe"},
    {Verb::ProbeSize, "probe-size", "N"},
    {Verb::SelectMirror, "select-mirror", "NAME|INDEX"},
    {Verb::MirrorMove, "mirror-move", "dx,dy,dz"},
    {Verb::MirrorRotate, "mirror-rotate", "rx,ry,rz"},
    {Verb::MirrorScale, "mirror-scale", "FACTOR"},
    {Verb::ProbeAdd, "probe-add", "x,y,z"},
    {Verb::ProbeAddCamera, "probe-add-camera", ""},
    {Verb::ProbeMove, "probe-move", "INDEX x,y,z"},
    {Verb::ProbeRemove, "probe-remove", "INDEX"},
    {Verb::ProbesAuto, "probes-auto", "[BUDGET]"},
    {Verb::Animate, "animate", "on|off"},
    {Verb::Time, "time", "SECONDS"},
    {Verb::Rebake, "rebake", "on|off"},
    {Verb::Markers, "markers", "on|off"},
    {Verb::Screenshot, "screenshot", "PATH"},
}};

constexpr bool inEnumOrder() {
    for (std::size_t i = 0; i < kVerbs.size(); ++i)
        if (static_cast<std::size_t>(kVerbs[i].verb) != i) return false;
    return true;
}
static_assert(inEnumOrder(), "kVerbs must list the verbs in the order of enum Verb");
static_assert(kVerbs.back().verb == Verb::Screenshot, "a verb was added to enum Verb but not to kVerbs");

bool isBlank(char c) { return c == ' ' || c == '\t'; }

std::vector<std::string_view> splitWords(std::string_view s) {
    std::vector<std::string_view> words;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && isBlank(s[i])) ++i;
        const std::size_t start = i;
        while (i < s.size() && !isBlank(s[i])) ++i;
        if (i > start) words.push_back(s.substr(start, i - start));
    }
    return words;
}

const VerbInfo* findVerb(std::string_view name) {
    const auto it = std::find_if(kVerbs.begin(), kVerbs.end(), [&](const VerbInfo& v) { return v.name == name; });
    return it == kVerbs.end() ? nullptr : &*it;
}

/// "VERB SYNOPSIS", as a line would write it after FRAMES.
std::string verbUsage(const VerbInfo& verb) {
    // Appended piecewise: GCC 12's -Wrestrict misfires on `" " + std::string(...)` (PR 105329).
    std::string u(verb.name);
    if (!verb.synopsis.empty()) u.append(" ").append(verb.synopsis);
    return u;
}

std::string verbList() {
    std::string list;
    for (const VerbInfo& v : kVerbs) list += (list.empty() ? "" : ", ") + std::string(v.name);
    return list;
}

/// One line being parsed: where it is (for messages) and the verb once known.
class LineParser {
public:
    LineParser(std::string_view source, int line) : where_(std::string(source) + ":" + std::to_string(line)) {}

    [[noreturn]] void fail(const std::string& why) const { throw Error(ErrorKind::Usage, where_ + ": " + why); }

    /// "SOURCE:LINE: VERB": the flag name parseVec3 puts in front of its message.
    std::string flag() const { return where_ + ": " + std::string(verb_->name); }

    std::string usage() const { return std::string("usage: FRAMES ").append(verbUsage(*verb_)); }

    void setVerb(const VerbInfo& verb) { verb_ = &verb; }

    /// The argument `value` of the verb is wrong: "VERB 'value': why (usage: ...)".
    [[noreturn]] void failArg(std::string_view value, const std::string& why) const {
        fail(std::string(verb_->name) + " '" + std::string(value) + "': " + why + " (" + usage() + ")");
    }

    void parseFrames(std::string_view word, ScriptCommand& cmd) const {
        if (word == "*") {
            cmd.firstFrame = 0;
            cmd.lastFrame = -1;
            return;
        }
        if (word.front() == '-') failFrames(word, "frames cannot be negative; they count from 0");
        if (word.back() == '+') {
            cmd.firstFrame = frameNumber(word.substr(0, word.size() - 1), word);
            cmd.lastFrame = -1;
            return;
        }
        // Searched from 1: a leading '-' is a sign, reported above, not the range separator.
        const std::size_t dash = word.find('-', 1);
        if (dash == std::string_view::npos) {
            cmd.firstFrame = cmd.lastFrame = frameNumber(word, word);
            return;
        }
        cmd.firstFrame = frameNumber(word.substr(0, dash), word);
        cmd.lastFrame = frameNumber(word.substr(dash + 1), word);
        if (cmd.lastFrame < cmd.firstFrame)
            failFrames(word, "the range ends before it starts; write N-M with M >= N, e.g. " +
                                 std::to_string(cmd.lastFrame) + "-" + std::to_string(cmd.firstFrame));
    }

    /// A finite float; the caller checks the range.
    float number(std::string_view word) const {
        std::string_view digits = word;
        // A leading '+' is accepted as in x,y,z vectors (cli::parseVec3); from_chars refuses it.
        if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-') digits.remove_prefix(1);
        float v = 0.0f;
        const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
        if (ec == std::errc::result_out_of_range) failArg(word, "the number is out of the range of a float");
        if (ec != std::errc() || end != digits.data() + digits.size())
            failArg(word, "expected a number like 12 or -2.5");
        if (!std::isfinite(v)) failArg(word, "the number must be finite");
        return v;
    }

    /// A whole number in lo..hi (hi = INT_MAX: no upper bound).
    int integer(std::string_view word, int lo, int hi) const {
        const std::string range = hi == std::numeric_limits<int>::max()
                                      ? "a whole number >= " + std::to_string(lo)
                                      : "a whole number " + std::to_string(lo) + ".." + std::to_string(hi);
        std::string_view digits = word;
        if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-') digits.remove_prefix(1);
        long long v = 0;
        const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
        if (ec == std::errc::result_out_of_range) failArg(word, "must be " + range);
        if (ec != std::errc() || end != digits.data() + digits.size()) failArg(word, "expected " + range);
        if (v < lo || v > hi) failArg(word, "must be " + range);
        return static_cast<int>(v);
    }

    /// `word` is one of `choices` (separated by '|' as in the synopsis).
    std::string choice(std::string_view word, std::string_view choices) const {
        std::size_t start = 0;
        while (start <= choices.size()) {
            const std::size_t bar = std::min(choices.find('|', start), choices.size());
            if (choices.substr(start, bar - start) == word) return std::string(word);
            start = bar + 1;
        }
        failArg(word, "expected " + std::string(choices));
    }

private:
    [[noreturn]] void failFrames(std::string_view word, const std::string& why) const {
        fail("bad FRAMES '" + std::string(word) + "': " + why + " (FRAMES is N, N-M, N+ or *)");
    }

    int frameNumber(std::string_view digits, std::string_view word) const {
        if (!digits.empty() && digits.front() == '-') failFrames(word, "frames cannot be negative; they count from 0");
        const bool allDigits = !digits.empty() && std::all_of(digits.begin(), digits.end(), [](char c) {
            return c >= '0' && c <= '9';
        });
        if (!allDigits) failFrames(word, "expected frame numbers, counted from 0");
        long long v = 0;
        const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
        if (ec != std::errc() || v > kMaxFrame)
            failFrames(word, "frame numbers go up to " + std::to_string(kMaxFrame));
        return static_cast<int>(v);
    }

    std::string where_;
    const VerbInfo* verb_ = nullptr;
};

/// The arguments one verb's synopsis allows: each word one, a [bracketed] word optional.
std::pair<std::size_t, std::size_t> arity(const VerbInfo& verb) {
    std::size_t required = 0, optional = 0;
    for (std::string_view w : splitWords(verb.synopsis)) ++(w.front() == '[' ? optional : required);
    return {required, required + optional};
}

void parseArguments(const LineParser& p, const VerbInfo& verb, const std::vector<std::string_view>& args,
                    ScriptCommand& cmd) {
    const auto [minArgs, maxArgs] = arity(verb);
    if (args.size() < minArgs || args.size() > maxArgs) {
        std::string why = std::string(verb.name) + " takes ";
        if (maxArgs == 0)
            why += "no arguments";
        else if (minArgs == maxArgs)
            why += std::to_string(minArgs) + (minArgs == 1 ? " argument" : " arguments");
        else
            why += std::to_string(minArgs) + " to " + std::to_string(maxArgs) + " arguments";
        why += ", got " + std::to_string(args.size()) + " (" + p.usage();
        // The likeliest way to get too many: "1, 2, 3" instead of "1,2,3".
        if (args.size() > maxArgs && verb.synopsis.find(',') != std::string_view::npos)
            why += "; write vectors without spaces, e.g. 1,2,3";
        p.fail(why + ")");
    }

    constexpr int kAnyInt = std::numeric_limits<int>::max();
    switch (verb.verb) {
    case Verb::CameraPos:
    case Verb::CameraTarget:
    case Verb::MirrorMove:
    case Verb::MirrorRotate:
    case Verb::ProbeAdd: cmd.vector = cli::parseVec3(args[0], p.flag()); break;
    case Verb::Fov:
        cmd.number = p.number(args[0]);
        if (cmd.number < 1.0f || cmd.number > 179.0f) p.failArg(args[0], "the field of view must be 1..179 degrees");
        break;
    case Verb::Orbit: cmd.number = p.number(args[0]); break;
    case Verb::Fly:
        cmd.text = p.choice(args[0], "forward|right|up");
        cmd.number = p.number(args[1]);
        break;
    case Verb::ResetCamera:
    case Verb::ProbeAddCamera: break;
    case Verb::Method:
    case Verb::View:
    case Verb::SelectMirror:
    case Verb::Screenshot: cmd.text = std::string(args[0]); break;
    case Verb::Bounces: cmd.integer = p.integer(args[0], 1, 8); break;
    case Verb::Unresolved:
    case Verb::Path:
    case Verb::Self:
    case Verb::Animate:
    case Verb::Rebake:
    case Verb::Markers: cmd.text = p.choice(args[0], verb.synopsis); break;
    case Verb::ProbeSize: cmd.integer = p.integer(args[0], 1, 4096); break;
    case Verb::MirrorScale:
        cmd.number = p.number(args[0]);
        if (!(cmd.number > 0.0f)) p.failArg(args[0], "the factor must be > 0");
        break;
    case Verb::ProbeMove:
        cmd.integer = p.integer(args[0], 0, kAnyInt);
        cmd.vector = cli::parseVec3(args[1], p.flag());
        break;
    case Verb::ProbeRemove: cmd.integer = p.integer(args[0], 0, kAnyInt); break;
    case Verb::ProbesAuto: cmd.integer = args.empty() ? cubetrace::kDefaultProbeBudget : p.integer(args[0], 1, cubetrace::kMaxProbeBudget); break;
    case Verb::Time:
        cmd.number = p.number(args[0]);
        if (cmd.number < 0.0f) p.failArg(args[0], "the time must be >= 0 seconds");
        break;
    }
}

/// One line's command, or nothing for a blank or comment line.
std::optional<ScriptCommand> parseLine(std::string_view line, std::string_view source, int number) {
    LineParser p(source, number);
    if (line.size() > kMaxLineChars)
        p.fail("the line has " + std::to_string(line.size()) + " characters, more than the limit of " +
               std::to_string(kMaxLineChars) + " (split it into several commands)");
    line = line.substr(0, line.find('#'));
    for (std::size_t i = 0; i < line.size(); ++i) {
        const auto c = static_cast<unsigned char>(line[i]);
        if ((c < 0x20 && c != '\t') || c == 0x7f) {
            static constexpr char kHex[] = "0123456789abcdef";
            p.fail(std::string("control character 0x") + kHex[c >> 4] + kHex[c & 15] + " at column " +
                   std::to_string(i + 1) + " (a script is plain text; words are separated by spaces or tabs)");
        }
    }
    const std::vector<std::string_view> words = splitWords(line);
    if (words.empty()) return std::nullopt;

    if (const VerbInfo* verb = findVerb(words[0]))
        p.fail("missing FRAMES before '" + std::string(verb->name) +
               "' (each line is FRAMES VERB [ARGUMENTS], e.g. 0 " + verbUsage(*verb) + ")");
    ScriptCommand cmd;
    cmd.line = number;
    p.parseFrames(words[0], cmd);
    if (words.size() < 2) p.fail("missing verb after FRAMES '" + std::string(words[0]) + "' (valid verbs: " + verbList() + ")");
    const VerbInfo* verb = findVerb(words[1]);
    if (!verb) p.fail("unknown verb '" + std::string(words[1]) + "' (valid verbs: " + verbList() + ")");
    cmd.verb = verb->verb;
    p.setVerb(*verb);
    parseArguments(p, *verb, std::vector<std::string_view>(words.begin() + 2, words.end()), cmd);
    return cmd;
}

}  // namespace

std::vector<const ScriptCommand*> Script::commandsAt(int frame) const {
    std::vector<const ScriptCommand*> due;
    for (const ScriptCommand& c : commands)
        if (frame >= c.firstFrame && (c.lastFrame < 0 || frame <= c.lastFrame)) due.push_back(&c);
    return due;
}

int Script::lastFrame() const {
    // N of `N+` counts too: the run must reach frame N for that command to happen at all.
    int last = -1;
    for (const ScriptCommand& c : commands) last = std::max({last, c.firstFrame, c.lastFrame});
    return last;
}

Script parseScript(std::string_view text, std::string source) {
    if (text.size() > kMaxScriptBytes)
        throw Error(ErrorKind::Usage, source + ": the script has " + std::to_string(text.size()) +
                                          " bytes, more than the limit of " + std::to_string(kMaxScriptBytes) +
                                          " (1 MiB)");
    // Editors on Windows may start a UTF-8 file with a byte order mark; it is not part of FRAMES.
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);

    Script script;
    script.source = std::move(source);
    int number = 0;
    std::size_t start = 0;
    while (start < text.size()) {
        const std::size_t newline = std::min(text.find('\n', start), text.size());
        std::string_view line = text.substr(start, newline - start);
        if (line.ends_with('\r')) line.remove_suffix(1);  // CRLF line endings
        start = newline + 1;
        if (std::optional<ScriptCommand> cmd = parseLine(line, script.source, ++number))
            script.commands.push_back(std::move(*cmd));
    }
    return script;
}

Script loadScript(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    // Checked before opening: a folder opens as an empty stream, and a FIFO or a device such as
    // /dev/zero would block or never end.
    const std::filesystem::file_status status = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(status))
        throw Error(ErrorKind::Input, "cannot open script " + name + ": no such file");
    if (!std::filesystem::is_regular_file(status))
        throw Error(ErrorKind::Input, "cannot read script " + name + ": not a regular file (a folder, device or FIFO)");
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) throw Error(ErrorKind::Input, "cannot read script " + name + ": " + ec.message());
    if (size > kMaxScriptBytes)
        throw Error(ErrorKind::Input, name + ": the script has " + std::to_string(size) +
                                          " bytes, more than the limit of " + std::to_string(kMaxScriptBytes) +
                                          " (1 MiB)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorKind::Input, "cannot open script " + name + " (check that it is readable)");
    std::string text(static_cast<std::size_t>(size), '\0');
    // Read what the size promised and no more: a file that grows meanwhile cannot pass the limit.
    in.read(text.data(), static_cast<std::streamsize>(size));
    if (std::uintmax_t(in.gcount()) != size) throw Error(ErrorKind::Input, "cannot read script " + name);
    return parseScript(text, name);
}

const std::vector<VerbInfo>& scriptVerbs() {
    static const std::vector<VerbInfo> verbs(kVerbs.begin(), kVerbs.end());
    return verbs;
}

}  // namespace cubetrace::viewer
