// A progress bar on stderr for the tools' long runs (`bench`, `glare`): redrawn in place on a
// terminal; plain lines, one per finished step, anywhere else (CI logs). Steps are the unit of
// work: the estimate of what is left assumes they cost alike.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <string>

namespace cubetrace::cli {

class Progress {
public:
    explicit Progress(std::size_t totalSteps);

    void dropFrames(std::size_t n) { total_ -= std::min(total_, n); }
    void frameDone() { ++done_; }
    double elapsed() const;
    std::string timeText() const;
    /// What is running now (redraws the bar on a terminal, prints nothing otherwise).
    void status(const std::string& what);
    /// A line that stays (a finished run, a warning).
    void line(const std::string& text);
    void finish();
    bool tty() const { return tty_; }
    std::size_t done() const { return done_; }
    std::size_t total() const { return total_; }

private:
    using Clock = std::chrono::steady_clock;
    std::size_t total_, done_ = 0;
    bool tty_;
    bool drawn_ = false;
    Clock::time_point start_;
};

}  // namespace cubetrace::cli
