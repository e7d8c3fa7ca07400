// Debug views of a frame, from its FrameCapture: what each ray did, what it cost, and what the
// G-buffer holds. `cubetrace render --debug KIND[,KIND…]` writes them beside the image.
#pragma once

#include <string_view>
#include <vector>

#include <cubetrace/renderer.h>
#include <cubetrace/scene.h>

namespace cubetrace {

/// status   per mirror pixel: hit green, sky blue, unresolved magenta, resolved by the exact
///          fallback orange; darker per extra bounce; other pixels dim grey
/// fetches  texture fetches per ray, logarithmic ramp (black 1 → white at the frame's p99 or
///          more), a colour bar along the bottom; zero for methods that count none
/// normal   G-buffer normal, n * 0.5 + 0.5
/// position G-buffer world position, fract(position) per unit cell
/// mirror   mirror mask (white) over the dimmed frame
/// probes   the frame with each probe centre marked (a cross, its index in the probe list by
///          colour), drawn only where it projects inside the image
const std::vector<std::string_view>& debugViewKinds();

/// Throws Error(Usage) for an unknown kind, listing the valid ones.
Image debugView(std::string_view kind, const Scene& scene, const FrameCapture& capture, const FrameStats& stats,
                const Image& frame);

}  // namespace cubetrace
