#include "glare_report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>

#include "bench_report.h"  // htmlEscape

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb/stb_easy_font.h>
#pragma GCC diagnostic pop

namespace cubetrace::cli {

namespace {

using Rgb = std::array<std::uint8_t, 3>;

// A perceptually ordered scale from violet through red and orange to pale yellow (the upper
// three quarters of matplotlib's "inferno", sampled at its control points: its dark end would
// vanish against the dimmed view).
Rgb scaleColour(double t) {
    static constexpr std::array<std::array<double, 3>, 7> kStops = {{{87, 16, 110},
                                                                     {120, 28, 109},
                                                                     {165, 44, 96},
                                                                     {207, 68, 70},
                                                                     {237, 105, 37},
                                                                     {251, 155, 6},
                                                                     {252, 255, 164}}};
    t = std::clamp(t, 0.0, 1.0) * double(kStops.size() - 1);
    const std::size_t i = std::min(kStops.size() - 2, std::size_t(t));
    const double f = t - double(i);
    Rgb c{};
    for (std::size_t k = 0; k < 3; ++k) c[k] = std::uint8_t(std::lround(kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k])));
    return c;
}

double scaleOf(double lux) {
    return (std::log10(std::max(lux, kGlareScaleMinLx)) - std::log10(kGlareScaleMinLx)) /
           (std::log10(kGlareScaleMaxLx) - std::log10(kGlareScaleMinLx));
}

Rgb luxColour(double lux) { return scaleColour(scaleOf(lux)); }

std::string hex(Rgb c) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
    return buf;
}

std::string luxText(double lux) {
    char buf[32];
    if (lux >= 100.0)
        std::snprintf(buf, sizeof buf, "%.0f lx", lux);
    else if (lux >= 0.1)
        std::snprintf(buf, sizeof buf, "%.3g lx", lux);
    else
        std::snprintf(buf, sizeof buf, "%.2g lx", lux);
    return buf;
}

// The decade labels of the legend: 1e-3 .. 1e5 lx.
std::string decadeText(int exponent) {
    if (exponent >= 3) return std::to_string(int(std::lround(std::pow(10.0, exponent - 3)))) + "k";
    if (exponent >= 0) return std::to_string(int(std::lround(std::pow(10.0, exponent))));
    char buf[16];
    std::snprintf(buf, sizeof buf, "%g", std::pow(10.0, exponent));
    return buf;
}

class Canvas {
public:
    explicit Canvas(Image& image) : image_(image) {}

    void set(int x, int y, Rgb c) {
        if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
        std::uint8_t* p = &image_.rgba[(std::size_t(y) * std::size_t(image_.width) + std::size_t(x)) * 4];
        p[0] = c[0];
        p[1] = c[1];
        p[2] = c[2];
        p[3] = 255;
    }
    void fill(int x0, int y0, int x1, int y1, Rgb c) {
        for (int y = std::max(0, y0); y < std::min(image_.height, y1); ++y)
            for (int x = std::max(0, x0); x < std::min(image_.width, x1); ++x) set(x, y, c);
    }
    void ring(double cx, double cy, double radius, double thickness, Rgb c) {
        const int r = int(std::ceil(radius + thickness));
        for (int y = int(cy) - r; y <= int(cy) + r; ++y)
            for (int x = int(cx) - r; x <= int(cx) + r; ++x) {
                const double d = std::hypot(double(x) + 0.5 - cx, double(y) + 0.5 - cy);
                if (std::abs(d - radius) <= 0.5 * thickness) set(x, y, c);
            }
    }
    // stb_easy_font's quads, scaled, with a one-pixel dark shadow so it reads on any background.
    int text(int x, int y, const std::string& s, Rgb c, int scale = 1) {
        std::string copy = s;
        static std::vector<char> buffer(1 << 16);
        const int quads = stb_easy_font_print(0.0f, 0.0f, copy.data(), nullptr, buffer.data(), int(buffer.size()));
        const float* v = reinterpret_cast<const float*>(buffer.data());  // 4 vertices of x, y, z, rgba per quad
        for (const auto& [dx, colour] : {std::pair{1, Rgb{0, 0, 0}}, std::pair{0, c}})
            for (int q = 0; q < quads; ++q) {
                float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
                for (int k = 0; k < 4; ++k) {
                    const float* p = v + (q * 4 + k) * 4;
                    x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]);
                    y0 = std::min(y0, p[1]), y1 = std::max(y1, p[1]);
                }
                fill(x + dx + int(x0) * scale, y + dx + int(y0) * scale, x + dx + int(x1) * scale, y + dx + int(y1) * scale,
                     colour);
            }
        return stb_easy_font_width(copy.data()) * scale;
    }

private:
    Image& image_;
};

}  // namespace

Image glareImage(const Image& view, const std::vector<float>& pixelLux, const GlareResult& glare, const Scene& scene,
                 const std::string& title) {
    Image out = view;
    const int w = view.width, h = view.height;
    // The view in grey at 60 %: the glare's colours are then the only colour in the picture.
    for (std::size_t i = 0; i < std::size_t(w) * std::size_t(h); ++i) {
        std::uint8_t* p = &out.rgba[i * 4];
        const double grey = 0.6 * (0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]);
        p[0] = p[1] = p[2] = std::uint8_t(std::lround(grey));
    }
    Canvas canvas(out);
    for (std::size_t i = 0; i < pixelLux.size(); ++i) {
        if (pixelLux[i] <= 0.0f) continue;
        const int x = int(i % std::size_t(w)), y = h - 1 - int(i / std::size_t(w));  // GL rows to image rows
        canvas.set(x, y, luxColour(pixelLux[i]));
    }
    // A sun's image is often a pixel or less: a ring around each mirror's glare finds it. Its
    // label goes to the right, moved down past the rings and labels it would cover.
    std::vector<std::array<int, 4>> placed;  // x0, y0, x1, y1: the rings, then the labels placed
    for (const auto& [mesh, source] : glare.byMirror)
        if (source.illuminanceLx > 0.0)
            placed.push_back({int(source.pixel.x) - 11, int(source.pixel.y) - 11, int(source.pixel.x) + 12, int(source.pixel.y) + 12});
    for (const auto& [mesh, source] : glare.byMirror) {
        if (source.illuminanceLx <= 0.0) continue;
        const Rgb c = luxColour(source.illuminanceLx);
        canvas.ring(source.pixel.x, source.pixel.y, 9.0, 2.0, c);
        const std::string name = mesh < scene.meshes.size() ? scene.meshes[mesh].name : "mirror";
        const std::string label = name + ": " + luxText(source.illuminanceLx);
        std::string measure = label;
        const int x = int(source.pixel.x) + 13, width = stb_easy_font_width(measure.data());
        int y = int(source.pixel.y) - 4;
        for (bool moved = true; moved;) {
            moved = false;
            for (const auto& b : placed)
                if (x < b[2] && b[0] < x + width && y < b[3] && b[1] < y + 11) {
                    y = b[3] + 1;
                    moved = true;
                }
        }
        canvas.text(x, y, label, c);
        placed.push_back({x, y, x + width, y + 11});
    }
    // Title band (the title broken into lines at spaces where the image is too narrow for it)
    // and legend band.
    std::vector<std::string> lines{""};
    for (std::size_t start = 0; start < title.size();) {
        const std::size_t space = title.find(' ', start);
        const std::string word = title.substr(start, space == std::string::npos ? std::string::npos : space - start);
        std::string candidate = lines.back().empty() ? word : lines.back() + " " + word;
        if (!lines.back().empty() && stb_easy_font_width(candidate.data()) > w - 8)
            lines.push_back(word);
        else
            lines.back() = candidate;
        start = space == std::string::npos ? title.size() : space + 1;
    }
    canvas.fill(0, 0, w, 3 + 11 * int(lines.size()), {20, 20, 24});
    for (std::size_t i = 0; i < lines.size(); ++i) canvas.text(4, 3 + 11 * int(i), lines[i], {235, 235, 235});
    const int legendTop = h - 26;
    canvas.fill(0, legendTop, w, h, {20, 20, 24});
    const int x0 = 8, x1 = std::max(x0 + 40, std::min(w - 70, x0 + 400));
    for (int x = x0; x < x1; ++x) canvas.fill(x, legendTop + 4, x + 1, legendTop + 12, scaleColour(double(x - x0) / double(x1 - x0 - 1)));
    const int lo = int(std::lround(std::log10(kGlareScaleMinLx))), hi = int(std::lround(std::log10(kGlareScaleMaxLx)));
    for (int e = lo; e <= hi; ++e) {
        const int x = x0 + int(std::lround(double(e - lo) / double(hi - lo) * double(x1 - x0 - 1)));
        canvas.fill(x, legendTop + 12, x + 1, legendTop + 15, {235, 235, 235});
        if ((x1 - x0) >= 240 || (e - lo) % 2 == 0) canvas.text(x - 6, legendTop + 16, decadeText(e), {200, 200, 200});
    }
    canvas.text(x1 + 6, legendTop + 5, "lx per pixel", {200, 200, 200});
    return out;
}

std::string glareMapSvg(const std::vector<GlareCell>& cells, int worst, const std::string& title) {
    std::set<double> azimuths, elevations;
    for (const GlareCell& c : cells) {
        azimuths.insert(c.azimuth);
        elevations.insert(c.elevation);
    }
    const std::vector<double> az(azimuths.begin(), azimuths.end()), el(elevations.begin(), elevations.end());
    // Whole-pixel cells, drawn crisp: fractional ones leave hairline gaps between rows.
    const double cellW = std::max(4.0, std::min(24.0, std::floor(720.0 / double(std::max<std::size_t>(1, az.size())))));
    const double cellH = std::max(4.0, std::min(24.0, std::floor(360.0 / double(std::max<std::size_t>(1, el.size())))));
    const double left = 64, top = 40, plotW = cellW * double(az.size()), plotH = cellH * double(el.size());
    const double width = left + plotW + 24, height = top + plotH + 110;
    auto column = [&](double a) { return double(std::lower_bound(az.begin(), az.end(), a) - az.begin()); };
    auto row = [&](double e) { return double(el.end() - std::upper_bound(el.begin(), el.end(), e)); };  // high at the top
    std::string s;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
                  "font-family=\"sans-serif\" font-size=\"12\" shape-rendering=\"crispEdges\">\n<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
                  width, height, width, height);
    s += buf;
    s += "<text x=\"" + std::to_string(int(left)) + "\" y=\"22\" font-size=\"14\">" + bench::htmlEscape(title) + "</text>\n";
    for (const GlareCell& c : cells) {
        const std::string fill = c.illuminanceLx > 0.0 ? hex(luxColour(c.illuminanceLx)) : "#eeeeee";
        char tip[96];
        std::snprintf(tip, sizeof tip, "azimuth %g, elevation %g: %s", c.azimuth, c.elevation,
                      c.illuminanceLx > 0.0 ? luxText(c.illuminanceLx).c_str() : "no glare");
        std::snprintf(buf, sizeof buf,
                      "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\"><title>%s</title></rect>\n",
                      left + column(c.azimuth) * cellW, top + row(c.elevation) * cellH, cellW, cellH, fill.c_str(), tip);
        s += buf;
    }
    std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"#888\"/>\n",
                  left, top, plotW, plotH);
    s += buf;
    if (worst >= 0 && std::size_t(worst) < cells.size()) {
        const GlareCell& c = cells[std::size_t(worst)];
        const double x = left + column(c.azimuth) * cellW, y = top + row(c.elevation) * cellH;
        std::snprintf(buf, sizeof buf,
                      "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"black\" stroke-width=\"3\"/>\n"
                      "<text x=\"%.1f\" y=\"%.1f\">worst: azimuth %g, elevation %g, %s</text>\n",
                      x - 1.5, y - 1.5, cellW + 3, cellH + 3, left, top + plotH + 34, c.azimuth, c.elevation,
                      luxText(c.illuminanceLx).c_str());
        s += buf;
    }
    // Axes: a label every 30 degrees of azimuth and 15 of elevation where the sweep has them.
    for (std::size_t i = 0; i < az.size(); ++i) {
        if (std::fmod(az[i], 30.0) != 0.0 && az.size() > 12) continue;
        std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">%g</text>\n",
                      left + (double(i) + 0.5) * cellW, top + plotH + 14, az[i]);
        s += buf;
    }
    for (std::size_t i = 0; i < el.size(); ++i) {
        if (std::fmod(el[i], 15.0) != 0.0 && el.size() > 8) continue;
        std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\">%g</text>\n", left - 6,
                      top + row(el[i]) * cellH + 0.5 * cellH + 4, el[i]);
        s += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\">sun azimuth (degrees, from +Z toward +X)</text>\n"
                  "<text transform=\"translate(16 %.1f) rotate(-90)\" text-anchor=\"middle\">sun elevation (degrees)</text>\n",
                  left + 0.5 * plotW, top + plotH + 52, top + 0.5 * plotH);
    s += buf;
    // Legend: the colour scale, its decades, and the no-glare grey.
    const double ly = top + plotH + 66, lw = std::min(360.0, plotW - 90);
    for (int i = 0; i < 60; ++i) {
        std::snprintf(buf, sizeof buf, "<rect x=\"%.2f\" y=\"%.1f\" width=\"%.2f\" height=\"10\" fill=\"%s\"/>\n",
                      left + lw * i / 60.0, ly, lw / 60.0 + 0.3, hex(scaleColour(i / 59.0)).c_str());
        s += buf;
    }
    const int lo = int(std::lround(std::log10(kGlareScaleMinLx))), hi = int(std::lround(std::log10(kGlareScaleMaxLx)));
    for (int e = lo; e <= hi; ++e) {
        std::snprintf(buf, sizeof buf, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" font-size=\"10\">%s</text>\n",
                      left + lw * double(e - lo) / double(hi - lo), ly + 22, decadeText(e).c_str());
        s += buf;
    }
    std::snprintf(buf, sizeof buf,
                  "<text x=\"%.1f\" y=\"%.1f\">lx at the eye</text>\n"
                  "<rect x=\"%.1f\" y=\"%.1f\" width=\"10\" height=\"10\" fill=\"#eeeeee\" stroke=\"#888\"/>"
                  "<text x=\"%.1f\" y=\"%.1f\">none</text>\n",
                  left + lw + 8, ly + 9, left + lw + 90, ly, left + lw + 104, ly + 9);
    s += buf;
    s += "</svg>\n";
    return s;
}

}  // namespace cubetrace::cli
