#include "progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "bench_report.h"  // clockTime

namespace cubetrace::cli {

namespace {

int terminalWidth() {
    winsize w{};
    return ioctl(fileno(stderr), TIOCGWINSZ, &w) == 0 && w.ws_col > 20 ? int(w.ws_col) : 100;
}

}  // namespace

Progress::Progress(std::size_t totalSteps) : total_(totalSteps), tty_(isatty(fileno(stderr))), start_(Clock::now()) {}

double Progress::elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

std::string Progress::timeText() const {
    std::string s = bench::clockTime(elapsed()) + " elapsed";
    if (done_ > 0 && total_ > done_) s += ", ~" + bench::clockTime(elapsed() / double(done_) * double(total_ - done_)) + " left";
    return s;
}

void Progress::status(const std::string& what) {
    if (!tty_) return;
    const int width = terminalWidth();
    const int barWidth = 24;
    const double f = total_ > 0 ? double(done_) / double(total_) : 1.0;
    const int filled = int(std::lround(f * barWidth));
    std::string bar = "[";
    for (int i = 0; i < barWidth; ++i) bar += i < filled ? "#" : "-";
    bar += "] ";
    char pct[16];
    std::snprintf(pct, sizeof pct, "%3d%% ", int(std::lround(100.0 * f)));
    std::string text = bar + pct + what + "  " + timeText();
    if (int(text.size()) > width - 1) text.resize(std::size_t(std::max(0, width - 1)));
    std::fprintf(stderr, "\r\x1b[K%s", text.c_str());
    std::fflush(stderr);
    drawn_ = true;
}

void Progress::line(const std::string& text) {
    if (drawn_) std::fprintf(stderr, "\r\x1b[K");
    drawn_ = false;
    std::fprintf(stderr, "%s\n", text.c_str());
    std::fflush(stderr);
}

void Progress::finish() {
    if (drawn_) std::fprintf(stderr, "\r\x1b[K");
    drawn_ = false;
}

}  // namespace cubetrace::cli
