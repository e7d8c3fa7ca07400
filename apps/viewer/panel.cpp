#include "panel.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <imgui.h>
#include <imgui_stdlib.h>

#include <cubetrace/error.h>

namespace cubetrace::viewer {

namespace {

/// Runs a change; an Error becomes the panel's message instead of ending the program.
void attempt(PanelState& state, const std::function<void()>& change) {
    try {
        change();
        state.lastError.clear();
    } catch (const Error& e) {
        state.lastError = e.what();
    }
}

bool combo(const char* label, std::string& value, const std::vector<std::string>& items) {
    bool changed = false;
    if (ImGui::BeginCombo(label, value.c_str())) {
        for (const std::string& item : items) {
            const bool selected = item == value;
            if (ImGui::Selectable(item.c_str(), selected) && !selected) {
                value = item;
                changed = true;
            }
            if (selected) ImGui::SetItemDefaultFocus();
        }
        ImGui::EndCombo();
    }
    return changed;
}

ImU32 probeColor(std::size_t index) {
    // Golden-ratio steps around the hue circle: neighbours in the list differ most.
    const float hue = float(index) * 0.618034f;
    float r, g, b;
    ImGui::ColorConvertHSVtoRGB(hue - float(int(hue)), 0.8f, 1.0f, r, g, b);
    return ImGui::GetColorU32(ImVec4(r, g, b, 1.0f));
}

void costSection(const Viewer& viewer) {
    const FrameCost& c = viewer.cost;
    ImGui::Text("%.1f fps  (%.1f ms per frame)", c.fps, c.frameMs);
    const FrameStats& s = c.stats;
    ImGui::Text("%d x %d, %s timing", s.width, s.height, s.timing.c_str());
    if (ImGui::BeginTable("passes", 2, ImGuiTableFlags_SizingStretchProp)) {
        for (const auto& [pass, ms] : c.lastMs) {
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(pass.c_str());
            ImGui::TableNextColumn();
            const bool stale = (pass == "bake" || pass == "silhouettes" || pass == "hierarchy") && c.framesSinceBake > 0;
            if (stale)
                ImGui::TextDisabled("%.2f ms (%d frames ago)", ms, c.framesSinceBake);
            else
                ImGui::Text("%.2f ms", ms);
        }
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted("scene update (CPU)");
        ImGui::TableNextColumn();
        if (c.updateMs > 0.0)
            ImGui::Text("%.2f ms", c.updateMs);
        else
            ImGui::TextDisabled("nothing moved");
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("moved meshes' vertices, the method's BVHs, probe placement");
        ImGui::EndTable();
    }
    const RayCounts& r = s.rays;
    ImGui::Text("mirror pixels %llu (%.1f %%)", static_cast<unsigned long long>(r.mirror),
                s.width > 0 && s.height > 0 ? 100.0 * double(r.mirror) / double(s.width * s.height) : 0.0);
    ImGui::Text("hit %.1f %%  sky %.1f %%  unresolved %.2f %%", 100.0 * r.share(r.hit), 100.0 * r.share(r.sky),
                100.0 * r.share(r.unresolved));
    ImGui::Text("probes alone %.2f %%  exact fallback %.2f %%", 100.0 * r.share(r.probeAnswered()), 100.0 * r.share(r.fallback));
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("rays the probes answered without the BVH: what says cubemap tracing works");
    if (!r.layerHits.empty()) {
        std::string hits = "hits per probe layer:";
        for (std::uint64_t h : r.layerHits) {
            hits += ' ';  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on " " + std::string
            hits += std::to_string(h);
        }
        ImGui::TextUnformatted(hits.c_str());
    }
    std::string why;
    for (int k = 1; k < kUnknownReasons; ++k) {
        if (r.unknownReasons[std::size_t(k)] == 0) continue;
        why += why.empty() ? "unknown to the probes:" : ",";
        why += ' ';
        why += unknownReasonName(UnknownReason(k));
        why += ' ';
        why += std::to_string(r.unknownReasons[std::size_t(k)]);
    }
    if (!why.empty()) {
        ImGui::TextWrapped("%s", why.c_str());
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("why the nearest probe left those rays unknown (view 9 shows where; docs/tracing.md)");
    }
    if (r.fetches > 0)
        ImGui::Text("fetches per ray: mean %.1f, max %llu", r.mirror ? double(r.fetches) / double(r.mirror) : 0.0,
                    static_cast<unsigned long long>(r.fetchesMax));
    if (const std::optional<double> bytes = r.bytesPerRay()) {
        ImGui::Text("bytes per ray: %.0f", *bytes);
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("probe texels and BVH records each ray read, every read counted (no cache)");
    }
    ImGui::Text("probes baked this frame: %zu (%zu faces)", s.probesBaked, s.facesBaked);
}

/// File menu: open a scene (a file path typed in, or a built-in one), screenshot, quit.
void fileMenu(Viewer& viewer, PanelState& state) {
    bool openDialog = false;
    if (ImGui::BeginMenuBar()) {
        if (ImGui::BeginMenu("File")) {
            if (ImGui::MenuItem("Open...")) openDialog = true;
            if (ImGui::BeginMenu("Open built-in")) {
                for (const BuiltinSceneInfo& b : builtinScenes())
                    if (ImGui::MenuItem(std::string(b.name).c_str()))
                        attempt(state, [&] { viewer.openScene(std::string(b.name)); });
                ImGui::EndMenu();
            }
            if (ImGui::MenuItem("Screenshot", "F2")) state.screenshotRequested = true;
            if (ImGui::MenuItem("Quit", "Esc")) state.quitRequested = true;
            ImGui::EndMenu();
        }
        ImGui::EndMenuBar();
    }
    if (openDialog) {
        if (state.openPath.empty()) state.openPath = viewer.sceneSource();
        ImGui::OpenPopup("Open scene");
    }
    if (ImGui::BeginPopupModal("Open scene", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::TextUnformatted("A .gltf, .glb or .obj file, or a built-in scene's name:");
        ImGui::SetNextItemWidth(360.0f);
        const bool entered = ImGui::InputText("##path", &state.openPath, ImGuiInputTextFlags_EnterReturnsTrue);
        if (ImGui::Button("Open") || entered) {
            attempt(state, [&] { viewer.openScene(state.openPath); });
            if (state.lastError.empty()) ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
        if (!state.lastError.empty()) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.4f, 1.0f), "%s", state.lastError.c_str());
        ImGui::EndPopup();
    }
}

void sceneSection(const Viewer& viewer) {
    ImGui::Text("%s (%zu meshes, %zu triangles, %zu mirrors)", viewer.scene().name.c_str(), viewer.scene().meshes.size(),
                viewer.scene().triangleCount(), viewer.mirrors().size());
    ImGui::TextDisabled("from %s; File > Open for another", viewer.sceneSource().c_str());
}

void cameraSection(Viewer& viewer, PanelState& state) {
    Camera& c = viewer.camera();
    ImGui::DragFloat3("position", &c.position.x, 0.01f);
    ImGui::DragFloat3("target", &c.target.x, 0.01f);
    ImGui::SliderFloat("fov", &c.fovYDegrees, 10.0f, 120.0f, "%.0f deg");
    ImGui::SliderFloat("speed", &state.flySpeed, state.flySpeedMin, state.flySpeedMax, "%.3g /s", ImGuiSliderFlags_Logarithmic);
    if (ImGui::Button("Reset view (R)")) viewer.resetCamera();
}

void renderingSection(Viewer& viewer, PanelState& state) {
    RenderOptions o = viewer.options();
    std::vector<std::string> methods;
    for (const MethodInfo& m : reflectionMethods()) methods.emplace_back(m.name);
    bool changed = combo("method", o.method, methods);
    changed |= ImGui::SliderInt("bounces", &o.bounces, 1, 8);
    changed |= combo("unresolved", o.unresolved, {"exact", "envmap", "flag"});
    changed |= combo("self", o.self, {"exact", "probe"});
    changed |= combo("path", o.path, {"fragment", "compute"});
    changed |= ImGui::SliderInt("layers", &o.layers, 1, kMaxProbeLayers);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("depth layers per probe texel: what the probes see behind a nearer surface");
    std::string size = std::to_string(o.probeSize);
    if (combo("probe size", size, {"32", "64", "128", "256", "512", "1024", "2048"})) {
        o.probeSize = std::stoi(size);
        changed = true;
    }
    if (o.method == "cubetrace-linear") changed |= ImGui::SliderInt("steps", &o.steps, 2, 4096, "%d", ImGuiSliderFlags_Logarithmic);
    if (changed) attempt(state, [&] { viewer.setOptions(o); });
    combo("view", viewer.view, viewKinds());
    ImGui::Checkbox("probe markers (M)", &viewer.markers);
}

void mirrorsSection(Viewer& viewer, PanelState& state) {
    const std::vector<std::size_t>& mirrors = viewer.mirrors();
    if (mirrors.empty()) {
        ImGui::TextDisabled("the scene has no mirror");
        return;
    }
    for (std::size_t i = 0; i < mirrors.size(); ++i) {
        const std::string label = std::to_string(i) + ": " + viewer.scene().meshes[mirrors[i]].name;
        if (ImGui::Selectable(label.c_str(), viewer.selectedMirror() == int(i))) viewer.selectMirror(int(i));
    }
    const int selected = viewer.selectedMirror();
    if (selected < 0) return;
    MirrorEdit e = viewer.mirrorEdit(selected);
    bool changed = ImGui::DragFloat3("move", &e.offset.x, 0.01f);
    changed |= ImGui::DragFloat3("rotate", &e.rotationDegrees.x, 0.5f, -360.0f, 360.0f, "%.1f deg");
    changed |= ImGui::DragFloat("scale", &e.scale, 0.005f, 0.05f, 20.0f, "%.3f");
    if (ImGui::Button("Undo edits")) {
        e = MirrorEdit{};
        changed = true;
    }
    if (changed) attempt(state, [&] { viewer.setMirrorEdit(selected, e); });
    ImGui::TextDisabled("keys: arrows / PgUp PgDn move, [ ] turn, - = scale, Tab next");
}

void probesSection(Viewer& viewer, PanelState& state) {
    std::vector<glm::vec3> probes = viewer.probes();
    ImGui::Text("%zu probe(s), %s", probes.size(), viewer.probesAutomatic() ? "placed automatically" : "placed by hand");
    int removed = -1;
    bool moved = false;
    for (std::size_t i = 0; i < probes.size(); ++i) {
        ImGui::PushID(int(i));
        ImGui::ColorButton("##colour", ImGui::ColorConvertU32ToFloat4(probeColor(i)), ImGuiColorEditFlags_NoTooltip,
                           ImVec2(12, 12));
        ImGui::SameLine();
        moved |= ImGui::DragFloat3(("probe " + std::to_string(i)).c_str(), &probes[i].x, 0.01f);
        ImGui::SameLine();
        if (ImGui::SmallButton("x")) removed = int(i);
        ImGui::PopID();
    }
    if (moved) attempt(state, [&] { viewer.setProbes(probes); });
    if (removed >= 0) attempt(state, [&] { viewer.removeProbe(removed); });
    if (ImGui::Button("Add at camera (P)")) attempt(state, [&] { viewer.addProbe(viewer.scene().camera.position); });
    if (state.probeBudget <= 0) state.probeBudget = viewer.options().probeBudget;  // --probe-budget's, at first
    ImGui::SliderInt("budget", &state.probeBudget, 1, kMaxProbeBudget);
    ImGui::SameLine();
    if (ImGui::Button("Auto place")) attempt(state, [&] { viewer.autoProbes(state.probeBudget); });
}

void dynamicSection(Viewer& viewer, PanelState& state) {
    if (viewer.hasAnimation()) {
        ImGui::Checkbox("animate (Space)", &viewer.animate);
        float t = float(viewer.time());
        if (ImGui::DragFloat("time", &t, 0.01f, 0.0f, 1e6f, "%.2f s")) attempt(state, [&] { viewer.setTime(t); });
    } else {
        ImGui::TextDisabled("nothing moves by itself here (try the orbit scene)");
    }
    ImGui::Checkbox("re-bake every frame (B)", &viewer.rebakeEveryFrame);
}

}  // namespace

void fitFlySpeed(PanelState& state, const Bounds& sceneBounds) {
    const float size = sceneBounds.empty() ? 1.0f : std::max(glm::length(sceneBounds.extent()), 1e-6f);
    state.flySpeed = 0.1f * size;
    state.flySpeedMin = 1e-4f * size;
    state.flySpeedMax = 10.0f * size;
}

void drawPanel(Viewer& viewer, PanelState& state) {
    if (!state.visible) return;
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(360, 0), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.85f);
    if (!ImGui::Begin("cubetrace (H hides)", nullptr, ImGuiWindowFlags_MenuBar)) {
        ImGui::End();
        return;
    }
    fileMenu(viewer, state);
    costSection(viewer);
    if (ImGui::CollapsingHeader("Scene")) sceneSection(viewer);
    if (ImGui::CollapsingHeader("Camera")) cameraSection(viewer, state);
    if (ImGui::CollapsingHeader("Rendering", ImGuiTreeNodeFlags_DefaultOpen)) renderingSection(viewer, state);
    if (ImGui::CollapsingHeader("Mirrors")) mirrorsSection(viewer, state);
    if (ImGui::CollapsingHeader("Probes")) probesSection(viewer, state);
    if (ImGui::CollapsingHeader("Dynamic scene", ImGuiTreeNodeFlags_DefaultOpen)) dynamicSection(viewer, state);
    if (ImGui::Button("Screenshot (F2)")) state.screenshotRequested = true;
    if (!state.lastMessage.empty()) ImGui::TextWrapped("%s", state.lastMessage.c_str());
    if (!state.lastError.empty()) ImGui::TextColored(ImVec4(1.0f, 0.4f, 0.4f, 1.0f), "%s", state.lastError.c_str());
    ImGui::End();
}

void drawProbeMarkers(const Viewer& viewer) {
    if (!viewer.markers) return;
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    // The image fills the framebuffer; ImGui works in window coordinates (they differ on HiDPI).
    const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
    const std::vector<glm::vec3> probes = viewer.probes();
    for (std::size_t i = 0; i < probes.size(); ++i) {
        const std::optional<glm::vec2> p = viewer.project(probes[i]);
        if (!p) continue;
        const ImVec2 c(p->x / scale.x, p->y / scale.y);
        const ImU32 colour = probeColor(i);
        const float r = 8.0f;
        draw->AddLine(ImVec2(c.x - r, c.y), ImVec2(c.x + r, c.y), colour, 2.0f);
        draw->AddLine(ImVec2(c.x, c.y - r), ImVec2(c.x, c.y + r), colour, 2.0f);
        draw->AddCircle(c, r * 0.7f, colour, 16, 1.5f);
        draw->AddText(ImVec2(c.x + r, c.y - r - 4.0f), colour, std::to_string(i).c_str());
    }
}

}  // namespace cubetrace::viewer
