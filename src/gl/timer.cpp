#include "gl/timer.h"

#include <cubetrace/error.h>
#include <cubetrace/headless_context.h>

namespace cubetrace::gl {

PassTimer::PassTimer(Mode mode) : mode_(mode) {}

PassTimer::Mode PassTimer::defaultMode() { return isSoftwareRenderer() ? Mode::CpuFinish : Mode::GpuTimestamp; }

const char* PassTimer::modeName() const { return mode_ == Mode::CpuFinish ? "glFinish+steady_clock" : "timer_query"; }

void PassTimer::begin(std::string name) {
    Entry e;
    e.name = std::move(name);
    if (mode_ == Mode::CpuFinish) {
        glFinish();
        e.cpuBegin = std::chrono::steady_clock::now();
    } else {
        e.begin = Query("timer:" + e.name + ":begin", GL_TIMESTAMP);
        e.end = Query("timer:" + e.name + ":end", GL_TIMESTAMP);
        glQueryCounter(e.begin.id(), GL_TIMESTAMP);
    }
    entries_.push_back(std::move(e));
}

void PassTimer::end() {
    CT_CHECK(!entries_.empty()) << "PassTimer::end without begin";
    Entry& e = entries_.back();
    if (mode_ == Mode::CpuFinish) {
        glFinish();
        e.cpuEnd = std::chrono::steady_clock::now();
    } else {
        glQueryCounter(e.end.id(), GL_TIMESTAMP);
    }
}

std::vector<std::pair<std::string, double>> PassTimer::results() {
    std::vector<std::pair<std::string, double>> out;
    for (Entry& e : entries_) {
        double ms = 0.0;
        if (mode_ == Mode::CpuFinish) {
            ms = std::chrono::duration<double, std::milli>(e.cpuEnd - e.cpuBegin).count();
        } else {
            GLuint64 t0 = 0, t1 = 0;
            glGetQueryObjectui64v(e.begin.id(), GL_QUERY_RESULT, &t0);
            glGetQueryObjectui64v(e.end.id(), GL_QUERY_RESULT, &t1);
            ms = double(t1 - t0) * 1e-6;
        }
        out.emplace_back(e.name, ms);
    }
    return out;
}

}  // namespace cubetrace::gl
