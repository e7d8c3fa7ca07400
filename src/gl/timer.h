// Per-pass timing. On software rasterizers (llvmpipe) GL_TIME_ELAPSED is unreliable, so a
// pass is bracketed by glFinish and timed with a steady clock; on real GPUs GL_TIMESTAMP
// queries measure GPU time without stalling the pipeline between passes.
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "gl/objects.h"

namespace cubetrace::gl {

class PassTimer {
public:
    enum class Mode { CpuFinish, GpuTimestamp };
    explicit PassTimer(Mode mode);
    /// Mode fit for the current context: CpuFinish on software renderers, else GpuTimestamp.
    static Mode defaultMode();

    void begin(std::string name);
    void end();
    /// Milliseconds per pass in the order they ran (waits for GPU queries).
    std::vector<std::pair<std::string, double>> results();
    Mode mode() const { return mode_; }
    /// "glFinish+steady_clock" or "timer_query".
    const char* modeName() const;

private:
    struct Entry {
        std::string name;
        Query begin, end;
        std::chrono::steady_clock::time_point cpuBegin, cpuEnd;
    };
    Mode mode_;
    std::vector<Entry> entries_;
};

}  // namespace cubetrace::gl
