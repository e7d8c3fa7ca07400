// The viewer's Dear ImGui panel and overlays: what the user can change (scene, camera, method,
// views, mirrors, probes, the dynamic scene) and what the frame cost, live.
#pragma once

#include <string>

#include "viewer.h"

namespace cubetrace::viewer {

struct PanelState {
    bool visible = true;
    std::string openPath;      ///< File > Open: a built-in name or a file path
    std::string lastError;     ///< shown in red until the next successful change
    std::string lastMessage;   ///< e.g. "wrote out/view-003.png"
    float flySpeed = 1.0f;     ///< world units per second
    /// The range the wheel and the panel's slider keep flySpeed in, from the scene's size
    /// (fitFlySpeed): one range for both, whatever units the scene is in.
    float flySpeedMin = 0.01f, flySpeedMax = 100.0f;
    int probeBudget = 0;       ///< the panel's "Auto place" budget; 0: the viewer's options' own
    bool screenshotRequested = false;
    bool quitRequested = false;
};

/// flySpeed a tenth of the scene's size per second, and its range 1e-4 to 10 scene sizes.
void fitFlySpeed(PanelState& state, const Bounds& sceneBounds);

/// Draws the panel (between ImGui::NewFrame and ImGui::Render) and applies what the user
/// changed to the viewer; errors land in state.lastError instead of escaping.
void drawPanel(Viewer& viewer, PanelState& state);

/// Probe markers over the image: a cross and the probe's index at each probe centre in view.
void drawProbeMarkers(const Viewer& viewer);

}  // namespace cubetrace::viewer
