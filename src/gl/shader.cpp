#include "gl/shader.h"

#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <cubetrace/error.h>

namespace cubetrace::gl {

ShaderSources::ShaderSources(std::optional<std::filesystem::path> overrideDir) : overrideDir_(std::move(overrideDir)) {
    if (!overrideDir_)
        if (const char* env = std::getenv("CUBETRACE_SHADER_DIR"); env && *env) overrideDir_ = env;
    // A mistyped folder would otherwise leave every shader the embedded one, silently.
    std::error_code ec;
    CT_CHECK_AS(ErrorKind::Input, !overrideDir_ || std::filesystem::is_directory(*overrideDir_, ec))
        << "shader folder " << overrideDir_->string() << " (--shader-dir or CUBETRACE_SHADER_DIR) is not a folder";
}

void ShaderSources::replace(std::string path, std::string text) {
    for (auto& [p, t] : replaced_)
        if (p == path) {
            t = std::move(text);
            return;
        }
    replaced_.emplace_back(std::move(path), std::move(text));
}

std::optional<std::string> ShaderSources::find(std::string_view path) const {
    for (const auto& [p, t] : replaced_)
        if (p == path) return t;
    if (overrideDir_) {
        std::ifstream in(*overrideDir_ / std::string(path), std::ios::binary);
        if (in) return std::string(std::istreambuf_iterator<char>(in), {});
    }
    for (const EmbeddedShader& s : embeddedShaders())
        if (s.path == path) return std::string(s.text);
    return std::nullopt;
}

namespace {

struct Preprocessor {
    const ShaderSources& sources;
    PreprocessedShader out;
    std::set<std::string> included;
    std::vector<std::string> stack;

    int fileIndex(const std::string& path) {
        out.files.push_back(path);
        return int(out.files.size()) - 1;
    }

    void expand(const std::string& path, const std::string& text, int index, int firstLine) {
        std::istringstream in(text);
        std::string line;
        int lineNo = 0;
        while (std::getline(in, line)) {
            ++lineNo;
            if (lineNo < firstLine) continue;
            std::size_t p = line.find_first_not_of(" \t");
            if (p != std::string::npos && line.compare(p, 8, "#include") == 0) {
                const std::size_t q0 = line.find('"', p + 8), q1 = q0 == std::string::npos ? q0 : line.find('"', q0 + 1);
                CT_CHECK(q1 != std::string::npos) << path << ":" << lineNo << ": malformed #include";
                include(line.substr(q0 + 1, q1 - q0 - 1), path, lineNo);
                out.text += "#line " + std::to_string(lineNo + 1) + " " + std::to_string(index) + "\n";
                continue;
            }
            out.text += line;
            out.text += '\n';
        }
    }

    void include(const std::string& path, const std::string& from, int fromLine) {
        for (const std::string& s : stack)
            CT_CHECK(s != path) << from << ":" << fromLine << ": #include cycle through " << path;
        if (!included.insert(path).second) return;  // each file once, like #pragma once
        std::optional<std::string> text = sources.find(path);
        CT_CHECK(text.has_value()) << from << ":" << fromLine << ": cannot find #include \"" << path << "\"";
        const int index = fileIndex(path);
        out.text += "#line 1 " + std::to_string(index) + "\n";
        stack.push_back(path);
        expand(path, *text, index, 1);
        stack.pop_back();
    }
};

}  // namespace

PreprocessedShader preprocessShader(const ShaderSources& sources, std::string_view path, const Defines& defines) {
    const std::string file(path);
    std::optional<std::string> text = sources.find(file);
    CT_CHECK(text.has_value()) << "cannot find shader \"" << file << "\"";
    CT_CHECK(text->rfind("#version", 0) == 0) << file << ":1: a top-level shader must start with #version";
    Preprocessor pp{sources, {}, {}, {}};
    const int index = pp.fileIndex(file);
    pp.included.insert(file);
    pp.stack.push_back(file);
    pp.out.text = text->substr(0, text->find('\n') + 1);
    for (const auto& [name, value] : defines) pp.out.text += "#define " + name + " " + value + "\n";
    pp.out.text += "#line 2 " + std::to_string(index) + "\n";
    pp.expand(file, *text, index, 2);
    return std::move(pp.out);
}

std::string mapShaderLog(std::string_view log, const std::vector<std::string>& files) {
    // Mesa: "0:12(7): error: ..."; NVIDIA: "0(12) : error C0000: ...".
    static const std::regex location(R"((^|\n)(\d+)(?::(\d+)\((\d+)\)|\((\d+)\)))");
    std::string out;
    std::string text(log);
    std::sregex_iterator it(text.begin(), text.end(), location), end;
    std::size_t last = 0;
    for (; it != end; ++it) {
        const std::smatch& m = *it;
        out.append(text, last, std::size_t(m.position(0)) - last);
        const std::size_t file = std::stoul(m[2].str());
        const std::string name = file < files.size() ? files[file] : "source " + m[2].str();
        out += m[1].str() + name + ":" + (m[3].matched ? m[3].str() + ":" + m[4].str() : m[5].str());
        last = std::size_t(m.position(0) + m.length(0));
    }
    out.append(text, last);
    return out;
}

namespace {

GLenum stageFromName(const std::string& name) {
    auto ends = [&](std::string_view suffix) {
        return name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    if (ends(".vert.glsl")) return GL_VERTEX_SHADER;
    if (ends(".frag.glsl")) return GL_FRAGMENT_SHADER;
    if (ends(".comp.glsl")) return GL_COMPUTE_SHADER;
    if (ends(".geom.glsl")) return GL_GEOMETRY_SHADER;
    CT_CHECK(false) << name << ": the shader stage must be named *.vert|frag|comp|geom.glsl";
    return 0;
}

std::string infoLog(GLuint object, bool program) {
    GLint length = 0;
    program ? glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length) : glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::string log(std::size_t(std::max(length, 1)), '\0');
    program ? glGetProgramInfoLog(object, length, nullptr, log.data())
            : glGetShaderInfoLog(object, length, nullptr, log.data());
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    return log;
}

}  // namespace

Program buildProgram(const ShaderSources& sources, const ProgramDesc& desc) {
    Program program(desc.label);
    std::vector<Shader> shaders;
    for (const std::string& stage : desc.stages) {
        const PreprocessedShader pre = preprocessShader(sources, stage, desc.defines);
        Shader shader(desc.label + ":" + stage, stageFromName(stage));
        const char* text = pre.text.c_str();
        glShaderSource(shader.id(), 1, &text, nullptr);
        glCompileShader(shader.id());
        GLint ok = GL_FALSE;
        glGetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok);
        if (ok != GL_TRUE)
            throw Error(ErrorKind::Internal, "compiling " + stage + " for program '" + desc.label + "' failed:\n" +
                                                 mapShaderLog(infoLog(shader.id(), false), pre.files));
        glAttachShader(program.id(), shader.id());
        shaders.push_back(std::move(shader));
    }
    glLinkProgram(program.id());
    GLint ok = GL_FALSE;
    glGetProgramiv(program.id(), GL_LINK_STATUS, &ok);
    for (const Shader& s : shaders) glDetachShader(program.id(), s.id());
    if (ok != GL_TRUE)
        throw Error(ErrorKind::Internal, "linking program '" + desc.label + "' failed:\n" + infoLog(program.id(), true));
    return program;
}

}  // namespace cubetrace::gl
