#include "samples/viewer/overlay.h"

#include "engine/base/error.h"
#include "engine/nodes/node.h"
#include "engine/nodes/registry.h"
#include "engine/vk/check.h"
#include "samples/viewer/graph_edits.h"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace viewer {

namespace {
void check_vk(VkResult r) {
    if (r != VK_SUCCESS)
        ag::fail_runtime("Dear ImGui's Vulkan backend: VkResult " + std::to_string(int(r)));
}
std::string mib(uint64_t bytes) {
    char s[32];
    std::snprintf(s, sizeof s, "%.2f MiB", double(bytes) / (1024.0 * 1024.0));
    return s;
}
} // namespace

Overlay::Overlay(Presenter& presenter) : presenter_(presenter) {
    VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16}};
    VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
    pi.maxSets = 16;
    pi.poolSizeCount = 1;
    pi.pPoolSizes = sizes;
    VK_CHECK(vkCreateDescriptorPool(presenter.device(), &pi, nullptr, &pool_));

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr; // no imgui.ini left in the working directory
    ImGui::StyleColorsDark();
    ImGui::GetStyle().Alpha = 0.92f;
    ImGui_ImplGlfw_InitForVulkan(presenter.window(), true);
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = presenter.instance();
    info.PhysicalDevice = presenter.physical_device();
    info.Device = presenter.device();
    info.QueueFamily = presenter.queue_family();
    info.Queue = presenter.queue();
    info.DescriptorPool = pool_;
    info.MinImageCount = 2;
    image_count_ = std::max(2u, presenter.image_count());
    info.ImageCount = image_count_;
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = check_vk;
    ImGui_ImplVulkan_Init(&info, presenter.render_pass());
    presenter.submit_once([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
}

Overlay::~Overlay() {
    presenter_.wait_idle();
    ImGui_ImplVulkan_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    vkDestroyDescriptorPool(presenter_.device(), pool_, nullptr);
}

void Overlay::set_image_count(uint32_t n) {
    (void)n; // the backend keeps one vertex buffer per image it was told of at Init; its
             // MinImageCount only matters for its own swapchain helpers, which we don't use
}

bool Overlay::wants_mouse() const {
    return ImGui::GetIO().WantCaptureMouse;
}
bool Overlay::wants_keyboard() const {
    return ImGui::GetIO().WantCaptureKeyboard;
}

// One widget per parameter of the node's type, from its ParamSpec: the range, the unit,
// the choices. Writes into written_params (what a save writes) and params alike.
// `reset`: the widget's context menu (right click) asked for the parameter's default.
static bool param_widget(ag::config::NodeDesc& node, const ag::nodes::ParamSpec& p, bool& reset) {
    using ag::nodes::ParamType;
    nlohmann::json& v = node.params[p.name];
    const std::string label = p.name + "##" + node.id;
    bool changed = false;
    const bool bounded = std::isfinite(p.min) && std::isfinite(p.max);
    const std::string fmt_f = "%.3f" + (p.unit.empty() ? "" : " " + p.unit);
    const std::string fmt_i = "%d" + (p.unit.empty() ? "" : " " + p.unit);
    switch (p.type) {
    case ParamType::Number: {
        float f = v.is_number() ? v.get<float>() : 0.0f;
        changed =
            bounded
                ? ImGui::SliderFloat(label.c_str(), &f, float(p.min), float(p.max), fmt_f.c_str())
                : ImGui::DragFloat(label.c_str(), &f, 0.01f,
                                   std::isfinite(p.min) ? float(p.min) : -1e9f,
                                   std::isfinite(p.max) ? float(p.max) : 1e9f, fmt_f.c_str());
        if (changed) v = double(f);
        break;
    }
    case ParamType::Integer: {
        int i = v.is_number() ? v.get<int>() : 0;
        changed = bounded && p.max - p.min <= 4096
                      ? ImGui::SliderInt(label.c_str(), &i, int(p.min), int(p.max), fmt_i.c_str())
                      : ImGui::DragInt(label.c_str(), &i, 1.0f,
                                       std::isfinite(p.min) ? int(p.min) : -1000000,
                                       std::isfinite(p.max) ? int(p.max) : 1000000, fmt_i.c_str());
        if (changed) v = i;
        break;
    }
    case ParamType::Boolean: {
        bool b = v.is_boolean() && v.get<bool>();
        changed = ImGui::Checkbox(label.c_str(), &b);
        if (changed) v = b;
        break;
    }
    case ParamType::Enum: {
        const std::string cur = v.is_string() ? v.get<std::string>() : "";
        if (ImGui::BeginCombo(label.c_str(), cur.c_str())) {
            for (const std::string& c : p.choices)
                if (ImGui::Selectable(c.c_str(), c == cur) && c != cur) {
                    v = c;
                    changed = true;
                }
            ImGui::EndCombo();
        }
        break;
    }
    case ParamType::String:
    case ParamType::Path:
        ImGui::Text("%s: %s", p.name.c_str(), v.is_null() ? "(none)" : v.dump().c_str());
        break;
    }
    if (!p.doc.empty() && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", p.doc.c_str());
    if (ImGui::BeginPopupContextItem(("reset##" + p.name).c_str())) {
        reset = ImGui::MenuItem("Reset to its default");
        ImGui::EndPopup();
    }
    if (changed) node.written_params[p.name] = v;
    return changed;
}

// Insert a node of any registered type before or after this one, remove it, move it along
// its chain (graph_edits.h).
static void graph_edit_menu(GraphSession& session, const std::string& id,
                            std::function<void()>& action) {
    auto edit = [&](std::function<void(ag::config::GraphConfig&)> change) {
        action = [&session, change] { session.edit(change); };
    };
    for (const char* where : {"Insert after", "Insert before"})
        if (ImGui::BeginMenu(where)) {
            for (const ag::nodes::NodeType& t : ag::nodes::builtin_nodes().types())
                if (!t.inputs.empty() && t.inputs.front().name == "color" &&
                    ImGui::MenuItem(t.name.c_str())) {
                    const bool after = where[7] == 'a';
                    edit([id, after, type = t.name](ag::config::GraphConfig& c) {
                        edits::insert_node(c, type, after ? id : edits::colour_feed(c, id));
                    });
                }
            ImGui::EndMenu();
        }
    if (ImGui::MenuItem("Move up the chain"))
        edit([id](ag::config::GraphConfig& c) { edits::move_up(c, id); });
    if (ImGui::MenuItem("Move down the chain"))
        edit([id](ag::config::GraphConfig& c) { edits::move_down(c, id); });
    if (ImGui::MenuItem("Remove"))
        edit([id](ag::config::GraphConfig& c) { edits::remove_node(c, id); });
}

// Each input slot of the node's type: what it reads, any source without a cycle.
static void input_widgets(GraphSession& session, const ag::config::NodeDesc& node,
                          std::function<void()>& action) {
    const ag::nodes::NodeType* type = ag::nodes::builtin_nodes().find(node.type);
    if (!type) return;
    for (const ag::nodes::SlotSpec& slot : type->inputs) {
        std::string now = "(none)";
        for (const auto& [s, ref] : node.inputs)
            if (s == slot.name) now = ref;
        if (!ImGui::BeginCombo(("in: " + slot.name).c_str(), now.c_str())) continue;
        for (const std::string& src : edits::sources(session.config(), node.id))
            if (ImGui::Selectable(src.c_str(), src == now) && src != now)
                action = [&session, id = node.id, s = slot.name, src] {
                    session.edit([&](ag::config::GraphConfig& c) { edits::rewire(c, id, s, src); });
                };
        ImGui::EndCombo();
    }
}

bool Overlay::node_widgets(GraphSession& session, std::function<void()>& action) {
    bool changed = false;
    for (ag::config::NodeDesc& node : session.config().nodes) {
        const ag::nodes::NodeType* type = ag::nodes::builtin_nodes().find(node.type);
        ImGui::PushID(node.id.c_str());
        changed |= ImGui::Checkbox("##enabled", &node.enabled);
        ImGui::SameLine();
        const std::string header = node.id + " (" + node.type + ")";
        // Open at first: a screenshot with the UI shows every node's parameters.
        const bool open = ImGui::TreeNodeEx(header.c_str(), ImGuiTreeNodeFlags_DefaultOpen);
        // Resets and edits rebuild the config: run after the loop over its nodes (action).
        if (ImGui::BeginPopupContextItem("node")) {
            if (ImGui::MenuItem("Reset every parameter to its default"))
                action = [&session, id = node.id] { session.reset_node(id); };
            graph_edit_menu(session, node.id, action);
            ImGui::EndPopup();
        }
        // The compiler's or loader's message under the node it names.
        const std::string& err = session.last_error();
        if (!err.empty() && (err.find("\"" + node.id + "\"") != std::string::npos ||
                             err.find(" " + node.id + " ") != std::string::npos ||
                             err.find(node.pointer + "/") != std::string::npos)) {
            ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
            ImGui::TextWrapped("%s", err.c_str());
            ImGui::PopStyleColor();
        }
        if (open) {
            input_widgets(session, node, action);
            if (type)
                for (const ag::nodes::ParamSpec& p : type->params) {
                    bool reset = false;
                    changed |= param_widget(node, p, reset);
                    if (reset)
                        action = [&session, id = node.id, name = p.name] {
                            session.reset_param(id, name);
                        };
                }
            ImGui::TreePop();
        }
        ImGui::PopID();
    }
    return changed;
}

void Overlay::timings(const GraphSession& session, const ViewState& view) {
    const auto& t = session.timings();
    std::vector<float> ms;
    float top = 0;
    for (const auto& p : t) {
        ms.push_back(float(p.ms));
        top = std::max(top, float(p.ms));
    }
    const double fps = view.present_ms > 0 ? 1000.0 / view.present_ms : 0.0;
    ImGui::TextWrapped("GPU %.2f ms, frame %.2f ms (%.1f fps), CPU record %.2f ms",
                       session.gpu_frame_ms(), view.present_ms, fps, view.source_ms);
    if (!view.swapchain.empty()) ImGui::TextWrapped("%s", view.swapchain.c_str());
    if (!ms.empty())
        ImGui::PlotHistogram("##passes", ms.data(), int(ms.size()), 0, "per-pass GPU ms", 0.0f,
                             top * 1.1f, ImVec2(0, 80));
    if (ImGui::TreeNode("per pass")) {
        for (const auto& p : t)
            ImGui::Text("%-24s %8.3f ms", p.name.c_str(), p.ms);
        ImGui::TreePop();
    } else if (ImGui::IsItemHovered() || ImGui::IsItemFocused()) {
        ImGui::SetTooltip("the bars, in plan order");
    }
}

void Overlay::plan(const GraphSession& session) {
    const ag::graph::Plan& plan = session.pipeline().plan();
    ImGui::Text("%zu passes, %zu culled", plan.steps.size(), plan.culled.size());
    for (ag::graph::PassId c : plan.culled)
        ImGui::BulletText("culled: %s", plan.graph.passes()[c].name.c_str());
    ImGui::Text("image memory: %s aliased, %s without aliasing",
                mib(plan.transient_bytes()).c_str(), mib(session.unaliased_bytes()).c_str());
    for (const std::string& n : session.pipeline().notes())
        ImGui::TextWrapped("note: %s", n.c_str());
}

// The probed pixel after each node: linear RGB, luminance, EV from middle grey and the
// 8-bit display code, with a swatch of that code.
void Overlay::probe(const ViewState& view) {
    ImGui::Text("pixel %u, %u", view.probe_samples_pixel[0], view.probe_samples_pixel[1]);
    if (view.probe_samples.empty())
        ImGui::TextWrapped("(click the image; values follow two frames later)");
    if (!ImGui::BeginTable("probe", 5, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp))
        return;
    for (const char* h : {"node", "linear R G B", "Y", "EV", "code"})
        ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    for (const ProbeSample& s : view.probe_samples) {
        const std::array<float, 3> l = s.linear();
        const std::array<int, 3> code = s.display_code();
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextUnformatted(s.tap.node.c_str());
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", s.text().c_str());
        ImGui::TableNextColumn();
        ImGui::Text("%.3g %.3g %.3g", double(l[0]), double(l[1]), double(l[2]));
        ImGui::TableNextColumn();
        ImGui::Text("%.3g", s.luminance());
        ImGui::TableNextColumn();
        ImGui::Text("%+.2f", s.ev());
        ImGui::TableNextColumn();
        ImGui::ColorButton(
            "##code", ImVec4(float(code[0]) / 255, float(code[1]) / 255, float(code[2]) / 255, 1),
            ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
        ImGui::SameLine();
        ImGui::Text("%d %d %d", code[0], code[1], code[2]);
    }
    ImGui::EndTable();
}

// Undo / redo, save-as, and the saved tunings: load one, or show it left of the divider.
void Overlay::presets(GraphSession& session, ViewState& view, std::function<void()>& action) {
    const EditHistory& h = session.history();
    if (ImGui::Button("Undo (Ctrl+Z)")) action = [&session] { session.undo(); };
    ImGui::SameLine();
    if (ImGui::Button("Redo (Ctrl+Y)")) action = [&session] { session.redo(); };
    ImGui::SameLine();
    ImGui::Text("edit %zu of %zu", h.position() + 1, h.size());
    ImGui::InputText("##save as", &view.save_as);
    ImGui::SameLine();
    if (ImGui::Button("Save as"))
        action = [&session, &view] {
            try {
                session.save_as(view.save_as);
                view.status = "saved the tuning to " + view.save_as;
            } catch (const ag::Error& e) {
                view.status = std::string("save failed: ") + e.what();
            }
        };
    for (const std::string& path : session.presets()) {
        ImGui::PushID(path.c_str());
        const bool b = view.split && view.compare_preset == path;
        if (ImGui::SmallButton(b ? "B (shown)" : "as B")) {
            view.compare_preset = b ? "" : path;
            view.split = !b;
        }
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("show it left of the A/B divider");
        ImGui::SameLine();
        if (ImGui::Selectable(path.c_str()))
            action = [&session, path] { session.load_preset(path); };
        ImGui::PopID();
    }
}

namespace {
// A count as a cell's brightness: log scale, so one pixel shows and a full one is white.
float shade(uint32_t count, uint32_t top) {
    return count ? 0.25f + 0.75f * std::log1p(float(count)) / std::log1p(float(top)) : 0.0f;
}

// The log2 EV (from 0.18) below which `percent` of the histogram's count lies.
double ev_percentile(const uint32_t* bins, double percent) {
    double total = 0, seen = 0;
    for (int i = 0; i < 256; ++i)
        total += bins[i];
    for (int i = 0; i < 256; ++i) {
        seen += bins[i];
        if (seen >= total * percent / 100.0)
            return ScopeCounts::kEvMin + (i + 0.5) / ScopeCounts::kBinsPerEv;
    }
    return ScopeCounts::kEvMin + 256 / ScopeCounts::kBinsPerEv;
}
} // namespace

// The GPU-computed scopes of the shown image (scopes.h), as counts read back per frame.
void Overlay::scopes(const GraphSession& session, const ViewState& view) {
    const ScopeCounts* c = view.scope_counts;
    if (!c || c->counts.empty() || !(c->which & view.scopes)) {
        ImGui::TextUnformatted("(the first counts follow two frames later)");
        return;
    }
    const uint32_t* n = c->counts.data();
    const float width = ImGui::GetContentRegionAvail().x;
    ImDrawList* dl = ImGui::GetWindowDrawList();
    if (c->which & kHistogram) {
        float lin[256], ev[256], top_lin = 1, top_ev = 1;
        for (int i = 0; i < 256; ++i) {
            // Log counts: the sky's one bin must not flatten the rest.
            lin[i] = std::log1p(float(n[ScopeCounts::kHistLinear + size_t(i)]));
            ev[i] = std::log1p(float(n[ScopeCounts::kHistEv + size_t(i)]));
            top_lin = std::max(top_lin, lin[i]);
            top_ev = std::max(top_ev, ev[i]);
        }
        ImGui::PlotHistogram("##linear", lin, 256, 0, "luminance, linear 0..1 (log count)", 0,
                             top_lin, ImVec2(width, 60));
        ImGui::PlotHistogram("##ev", ev, 256, 0, "log2 EV from 0.18: -12..+4", 0, top_ev,
                             ImVec2(width, 60));
        const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
        auto at = [&](double e) {
            return a.x +
                   float((e - ScopeCounts::kEvMin) * ScopeCounts::kBinsPerEv / 256.0) * (b.x - a.x);
        };
        dl->AddLine(ImVec2(at(0), a.y), ImVec2(at(0), b.y), IM_COL32(160, 160, 160, 200));
        // The exposure node's percentile window, placed on this (the shown image's) histogram.
        for (const ag::config::NodeDesc& e : session.config().nodes)
            if (e.type == "exposure" && e.enabled &&
                e.params.value("mode", "") == "auto_histogram") {
                const double lo =
                    ev_percentile(n + ScopeCounts::kHistEv, e.params.value("low_percent", 50.0));
                const double hi =
                    ev_percentile(n + ScopeCounts::kHistEv, e.params.value("high_percent", 95.0));
                dl->AddRectFilled(ImVec2(at(lo), a.y), ImVec2(at(hi), b.y),
                                  IM_COL32(255, 210, 60, 50));
                dl->AddLine(ImVec2(at(lo), a.y), ImVec2(at(lo), b.y), IM_COL32(255, 210, 60, 255));
                dl->AddLine(ImVec2(at(hi), a.y), ImVec2(at(hi), b.y), IM_COL32(255, 210, 60, 255));
                ImGui::TextWrapped("%s's metering window (%.0f-%.0f %%): EV %+.2f to %+.2f here",
                                   e.id.c_str(), e.params.value("low_percent", 50.0),
                                   e.params.value("high_percent", 95.0), lo, hi);
            }
    }
    if (c->which & kWaveform) {
        // Three panels (R, G, B), 128 columns x 64 levels each (2 x 2 bins a cell).
        const float h = 96, cw = width / 3 / 128, ch = h / 64;
        ImGui::InvisibleButton("##parade", ImVec2(width, h));
        const ImVec2 a = ImGui::GetItemRectMin();
        dl->AddRectFilled(a, ImVec2(a.x + width, a.y + h), IM_COL32(10, 10, 10, 255));
        uint32_t top = 1;
        for (size_t i = ScopeCounts::kWave; i < ScopeCounts::kVector; ++i)
            top = std::max(top, n[i]);
        for (int ch_i = 0; ch_i < 3; ++ch_i)
            for (size_t x = 0; x < 128; ++x)
                for (size_t v = 0; v < 64; ++v) {
                    uint32_t sum = 0;
                    for (size_t dx = 0; dx < 2; ++dx)
                        for (size_t dv = 0; dv < 2; ++dv)
                            sum += n[ScopeCounts::kWave + (size_t(ch_i) * 256 + 2 * x + dx) * 128 +
                                     2 * v + dv];
                    if (!sum) continue;
                    const int k = int(255 * shade(sum, 4 * top));
                    const ImU32 col = ch_i == 0   ? IM_COL32(k, k / 5, k / 5, 255)
                                      : ch_i == 1 ? IM_COL32(k / 5, k, k / 5, 255)
                                                  : IM_COL32(k / 4, k / 4, k, 255);
                    const float x0 = a.x + float(ch_i) * width / 3 + float(x) * cw;
                    const float y0 = a.y + h - float(v + 1) * ch;
                    dl->AddRectFilled(ImVec2(x0, y0), ImVec2(x0 + cw, y0 + ch), col);
                }
    }
    if (c->which & kVectorscope) {
        const float side = std::min(width, 160.0f), cell = side / 64;
        ImGui::InvisibleButton("##vectorscope", ImVec2(side, side));
        const ImVec2 a = ImGui::GetItemRectMin();
        dl->AddRectFilled(a, ImVec2(a.x + side, a.y + side), IM_COL32(10, 10, 10, 255));
        const ImVec2 mid(a.x + side / 2, a.y + side / 2);
        dl->AddCircle(mid, side / 2, IM_COL32(90, 90, 90, 255), 48);
        dl->AddLine(ImVec2(a.x, mid.y), ImVec2(a.x + side, mid.y), IM_COL32(90, 90, 90, 255));
        dl->AddLine(ImVec2(mid.x, a.y), ImVec2(mid.x, a.y + side), IM_COL32(90, 90, 90, 255));
        uint32_t top = 1;
        for (size_t i = ScopeCounts::kVector; i < ScopeCounts::kTotal; ++i)
            top = std::max(top, n[i]);
        for (size_t r = 0; r < 64; ++r)
            for (size_t col = 0; col < 64; ++col) {
                uint32_t sum = 0;
                for (size_t dr = 0; dr < 2; ++dr)
                    for (size_t dc = 0; dc < 2; ++dc)
                        sum += n[ScopeCounts::kVector + (2 * r + dr) * 128 + 2 * col + dc];
                if (!sum) continue;
                const int k = int(255 * shade(sum, 4 * top));
                const ImVec2 p(a.x + float(col) * cell, a.y + float(r) * cell);
                dl->AddRectFilled(p, ImVec2(p.x + cell, p.y + cell), IM_COL32(k, k, k, 255));
            }
        ImGui::TextUnformatted("Cb across, Cr up (Rec. 709)");
    }
}

bool Overlay::build(GraphSession& session, ViewState& view) {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    bool changed = false;
    // Debian's Dear ImGui 1.86 has no docking branch: the panel is docked by hand, full
    // height at the left or right edge under the menu bar, resizable by its inner edge.
    float menu_height = 0;
    if (ImGui::BeginMainMenuBar()) {
        if (ImGui::BeginMenu("View")) {
            if (ImGui::MenuItem("Hide the UI", "H")) view.ui_visible = false;
            if (ImGui::MenuItem("Panel at the right", nullptr, view.panel_right))
                view.panel_right = !view.panel_right;
            ImGui::MenuItem("Pixel probe (click a pixel)", nullptr, &view.probe);
            for (const auto& [name, bit] :
                 {std::pair{"Histogram", kHistogram}, std::pair{"RGB parade", kWaveform},
                  std::pair{"Vectorscope", kVectorscope}})
                if (ImGui::MenuItem(name, nullptr, (view.scopes & bit) != 0)) view.scopes ^= bit;
            ImGui::MenuItem("Graph on", "G", &view.graph_on);
            ImGui::MenuItem("A/B split", "B", &view.split);
            ImGui::EndMenu();
        }
        menu_height = ImGui::GetWindowSize().y;
        ImGui::EndMainMenuBar();
    }
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    const float max_width = std::max(120.0f, display.x - 40.0f);
    view.panel_width = std::clamp(view.panel_width, 120.0f, max_width);
    ImGui::SetNextWindowPos(
        ImVec2(view.panel_right ? display.x - view.panel_width : 0.0f, menu_height));
    ImGui::SetNextWindowSize(ImVec2(view.panel_width, display.y - menu_height));
    ImGui::SetNextWindowSizeConstraints(ImVec2(120, display.y - menu_height),
                                        ImVec2(max_width, display.y - menu_height));
    ImGui::Begin("afterglow", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse |
                     ImGuiWindowFlags_NoTitleBar);
    ImGui::TextWrapped("%s", session.graph_path().c_str());
    ImGui::Checkbox("graph on (G)", &view.graph_on);
    ImGui::SameLine();
    ImGui::Checkbox("A/B split (B)", &view.split);
    if (view.split) {
        const std::string shown = !view.compare_preset.empty() ? view.compare_preset
                                  : view.compare_node.empty()  ? "raw scene colour"
                                                               : view.compare_node + "'s input";
        if (ImGui::BeginCombo("left side", shown.c_str())) {
            if (ImGui::Selectable("raw scene colour", view.compare_node.empty())) {
                view.compare_node.clear();
                view.compare_preset.clear();
            }
            for (const ag::config::NodeDesc& n : session.config().nodes)
                if (n.type != "gamma" &&
                    ImGui::Selectable((n.id + "'s input").c_str(), view.compare_node == n.id)) {
                    view.compare_node = n.id;
                    view.compare_preset.clear();
                }
            ImGui::EndCombo();
        }
    }
    if (!session.last_error().empty()) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
        ImGui::TextWrapped("error: %s", session.last_error().c_str());
        ImGui::PopStyleColor();
    }
    if (!view.status.empty()) ImGui::TextWrapped("%s", view.status.c_str());
    if (!view.playback.empty()) ImGui::TextWrapped("%s", view.playback.c_str());
    if (view.has_reference &&
        ImGui::CollapsingHeader("Error view", ImGuiTreeNodeFlags_DefaultOpen)) {
        int mode = int(view.error_view);
        ImGui::Combo("shown", &mode, "the image\0difference x4\0FLIP heat map\0");
        view.error_view = ErrorView(mode);
        ImGui::TextWrapped("%s", view.error_text.c_str());
    }
    if (view.probe && ImGui::CollapsingHeader("Pixel probe", ImGuiTreeNodeFlags_DefaultOpen))
        probe(view);
    if (view.scopes && ImGui::CollapsingHeader("Scopes", ImGuiTreeNodeFlags_DefaultOpen))
        scopes(session, view);
    if (ImGui::CollapsingHeader("Timings", ImGuiTreeNodeFlags_DefaultOpen)) timings(session, view);
    std::function<void()> action; // a reset, undo or preset: it rebuilds by itself
    if (ImGui::CollapsingHeader("Presets and history", ImGuiTreeNodeFlags_DefaultOpen))
        presets(session, view, action);
    if (ImGui::CollapsingHeader("Nodes", ImGuiTreeNodeFlags_DefaultOpen))
        changed = node_widgets(session, action);
    if (ImGui::CollapsingHeader("Plan")) plan(session);
    view.panel_width = ImGui::GetWindowSize().x; // the user's resize, kept for the session
    ImGui::End();
    if (action) {
        action();
        changed = false; // built already (or refused, with the message in last_error())
    }
    if (view.split) {
        // The divider: a thin draggable handle across the whole height.
        const ImVec2 size = ImGui::GetIO().DisplaySize;
        const float x = view.divider * size.x;
        ImGui::GetForegroundDrawList()->AddLine(ImVec2(x, 0), ImVec2(x, size.y),
                                                IM_COL32(255, 255, 255, 200), 2.0f);
        const ImVec2 mouse = ImGui::GetIO().MousePos;
        if (ImGui::IsMouseClicked(0) && std::fabs(mouse.x - x) < 6 &&
            !ImGui::GetIO().WantCaptureMouse)
            view.dragging_divider = true;
        if (!ImGui::IsMouseDown(0)) view.dragging_divider = false;
        if (view.dragging_divider && size.x > 0)
            view.divider = std::clamp(mouse.x / size.x, 0.0f, 1.0f);
    }
    if (view.probe) {
        // A click on the image (not on the UI, not on the divider) picks the pixel; a cross
        // marks it.
        const ImVec2 mouse = ImGui::GetIO().MousePos;
        const ImVec2 size = ImGui::GetIO().DisplaySize;
        if (ImGui::IsMouseClicked(0) && !ImGui::GetIO().WantCaptureMouse &&
            !view.dragging_divider && mouse.x >= 0 && mouse.y >= 0 && mouse.x < size.x &&
            mouse.y < size.y)
            view.probe_pixel = {uint32_t(mouse.x), uint32_t(mouse.y)};
        const ImVec2 c(float(view.probe_pixel[0]) + 0.5f, float(view.probe_pixel[1]) + 0.5f);
        ImDrawList* dl = ImGui::GetForegroundDrawList();
        for (const ImU32 col : {IM_COL32(0, 0, 0, 220), IM_COL32(255, 255, 255, 255)}) {
            const float w = col == IM_COL32(0, 0, 0, 220) ? 3.0f : 1.0f;
            dl->AddLine(ImVec2(c.x - 9, c.y), ImVec2(c.x - 3, c.y), col, w);
            dl->AddLine(ImVec2(c.x + 3, c.y), ImVec2(c.x + 9, c.y), col, w);
            dl->AddLine(ImVec2(c.x, c.y - 9), ImVec2(c.x, c.y - 3), col, w);
            dl->AddLine(ImVec2(c.x, c.y + 3), ImVec2(c.x, c.y + 9), col, w);
        }
    }
    ImGui::Render();
    return changed;
}

void Overlay::record(VkCommandBuffer cmd) {
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
}

} // namespace viewer
