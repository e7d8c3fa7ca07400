// The pictures of `cubetrace glare` (docs/glare.md): glare.png, the eye's view with the mirror
// pixels that show the sun coloured by the illuminance they add, and glare_map.svg, the
// illuminance at the eye over the swept sun positions. One logarithmic colour scale for both.
#pragma once

#include <string>
#include <vector>

#include <cubetrace/glare.h>
#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

namespace cubetrace::cli {

/// The colour scale's range, lx: fixed, so that pictures of different runs compare.
inline constexpr double kGlareScaleMinLx = 1e-3, kGlareScaleMaxLx = 1e5;

/// The eye's view (`view`, row 0 = top), dimmed to grey, with each pixel of `pixelLux` (GL row
/// order) that adds light coloured by its illuminance, a ring and a label around each mirror's
/// glare, a title line and the colour legend.
Image glareImage(const Image& view, const std::vector<float>& pixelLux, const GlareResult& glare, const Scene& scene,
                 const std::string& title);

/// One cell of the sweep's map: a sun position and the illuminance at the eye (the most over
/// the eyes).
struct GlareCell {
    double azimuth = 0.0, elevation = 0.0, illuminanceLx = 0.0;
};

/// azimuth x elevation, each cell coloured by its illuminance, `worst` (an index of `cells`,
/// -1 for none) outlined, with axes and the legend; self-contained SVG.
std::string glareMapSvg(const std::vector<GlareCell>& cells, int worst, const std::string& title);

}  // namespace cubetrace::cli
