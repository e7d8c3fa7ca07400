// Runs the cubetrace tool as a user would, for the *_gltest.cpp that check exit codes, messages
// and files. Header-only: CUBETRACE_CLI_PATH is defined for the GL test target only.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <sys/wait.h>

#include "testsupport/temp_dir.h"

namespace cubetrace::test {

struct CliRun {
    int code = -1;  ///< exit code; -1 when the tool died of a signal (a crash)
    std::string out, err;
};

/// `env` goes before the command (e.g. "MESA_GL_VERSION_OVERRIDE=3.3"); stdin is /dev/null.
inline CliRun runCli(const std::string& args, const std::string& env = "") {
    TempDir tmp;
    const std::string cmd = env + " " + CUBETRACE_CLI_PATH + " " + args + " >" + (tmp / "out").string() + " 2>" +
                            (tmp / "err").string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    const auto slurp = [](const std::filesystem::path& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(tmp / "out"), slurp(tmp / "err")};
}

}  // namespace cubetrace::test
