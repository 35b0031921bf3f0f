#include "samples/viewer/graph_session.h"

#include "engine/base/error.h"
#include "engine/io/atomic_file.h"
#include "engine/nodes/node.h"
#include "samples/viewer/graph_edits.h"
#include "samples/viewer/print_line.h"

#include <algorithm>
#include <iostream>
#include <system_error>

namespace fs = std::filesystem;

namespace viewer {

GraphSession::GraphSession(ag::vk::Context& ctx, std::string graph_path, SceneSource source)
    : ctx_(ctx), shaders_(std::make_unique<ag::vk::ShaderCompiler>()),
      graph_path_(std::move(graph_path)), source_(std::move(source)) {}

void GraphSession::use_record_path(uint32_t frames_in_flight, std::function<void()> wait_idle) {
    frames_in_flight_ = frames_in_flight;
    wait_idle_ = std::move(wait_idle);
}

std::unique_ptr<ag::Pipeline> GraphSession::make_pipeline(const ag::config::GraphConfig& c,
                                                          const std::vector<ProbeTap>& taps) {
    if (!record_path()) return std::make_unique<ag::Pipeline>(ctx_, *shaders_, c, scene_info());
    if (c.outputs.empty()) ag::fail_config(c.path + ": the graph has no output");
    ag::EmbedOptions embed;
    embed.frames_in_flight = frames_in_flight_;
    // The EXR's slots: uploaded once, read by the graph's first passes every frame.
    const ag::graph::Access read{VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                 VK_ACCESS_2_SHADER_READ_BIT, VK_IMAGE_LAYOUT_GENERAL};
    if (!is_scene())
        for (const std::string& slot : source_.slots)
            embed.images.push_back({"scene." + slot, read, read});
    // The output: its old contents discarded; left for the presenter's blit (and the
    // probe's copy, when gamma is probed: all transfer stages).
    embed.images.push_back(
        {c.outputs.front().first,
         {VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
         {VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
          VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL}});
    // The probe's outputs: left for the frame source's 1x1 copies.
    for (const ProbeTap& t : taps)
        if (t.output != c.outputs.front().first)
            embed.images.push_back(
                {t.output,
                 {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED},
                 {VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                  VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL}});
    return std::make_unique<ag::Pipeline>(
        ctx_, *shaders_, taps.empty() ? c : with_probe_outputs(c, taps), scene_info(), embed);
}

void GraphSession::retire(std::unique_ptr<ag::Pipeline>& p) {
    if (p && wait_idle_) wait_idle_();
    p.reset();
}

uint64_t GraphSession::next_frame(const ag::Pipeline& p) {
    return &p == pipeline_.get() ? frames_++ : raw_frames_++;
}

uint64_t GraphSession::frames_recorded(const ag::Pipeline& p) const {
    return &p == pipeline_.get() ? frames_ : raw_frames_;
}

const std::vector<ag::graph::PassTiming>& GraphSession::timings() const {
    return record_path() ? timings_ : pipeline_->timings();
}

double GraphSession::gpu_frame_ms() const {
    if (!record_path()) return pipeline_->gpu_frame_ms();
    double ms = 0;
    for (const ag::graph::PassTiming& t : timings_)
        ms += t.ms;
    return ms;
}

void GraphSession::start(uint32_t width, uint32_t height) {
    width_ = width;
    height_ = height;
    config_ = ag::config::load_file(graph_path_);
    if (!build(config_)) throw ag::Error(ag::ErrorKind::Config, last_error_);
    watched_ = watched_now();
}

// The graph file, every Path parameter of its nodes (LUTs), and the shader sources.
std::map<std::string, fs::file_time_type> GraphSession::watched_now() const {
    std::map<std::string, fs::file_time_type> files;
    auto add = [&](const fs::path& p) {
        std::error_code ec;
        const auto t = fs::last_write_time(p, ec);
        files[p.string()] = ec ? fs::file_time_type::min() : t;
    };
    add(graph_path_);
    for (const ag::config::NodeDesc& n : config_.nodes) {
        const ag::nodes::NodeType* type = ag::nodes::builtin_nodes().find(n.type);
        if (!type) continue;
        for (const ag::nodes::ParamSpec& p : type->params)
            if (p.type == ag::nodes::ParamType::Path && n.params.contains(p.name) &&
                n.params[p.name].is_string()) {
                const fs::path v = n.params[p.name].get<std::string>();
                add(v.is_absolute() ? v : fs::path(config_.dir) / v);
            }
    }
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(shaders_->shader_dir(), ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        if (it->is_regular_file()) add(it->path());
    return files;
}

bool GraphSession::poll_files() {
    auto now = watched_now();
    if (now == watched_) return false;
    bool shaders_changed = false;
    for (auto& [path, t] : now) {
        auto it = watched_.find(path);
        if (it != watched_.end() && it->second == t) continue;
        if (path.rfind(shaders_->shader_dir(), 0) == 0) shaders_changed = true;
    }
    watched_ = std::move(now);
    // A changed shader: a fresh compiler (its memory cache is by file name; the disk cache
    // is by source hash, so only the changed shader is compiled again).
    if (shaders_changed) shaders_ = std::make_unique<ag::vk::ShaderCompiler>();
    try {
        ag::config::GraphConfig next = ag::config::load_file(graph_path_);
        const bool ok = build(std::move(next));
        if (ok) watched_ = watched_now(); // the new graph may name other LUT files
        print_line(std::cerr,
                   ok ? "afterglow-view: reloaded " + graph_path_
                      : "afterglow-view: error: " + last_error_ + " (keeping the last good graph)");
    } catch (const ag::Error& e) {
        last_error_ = e.what();
        print_line(std::cerr,
                   "afterglow-view: error: " + last_error_ + " (keeping the last good graph)");
    }
    return true;
}

ag::config::SceneInfo GraphSession::scene_info() const {
    ag::config::SceneInfo info;
    info.width = width_;
    info.height = height_;
    info.slots = source_.slots;
    info.scene = source_.rendered.get();
    info.camera = source_.camera;
    return info;
}

ag::Pipeline* GraphSession::compare_side(const std::string& key,
                                         const std::function<ag::config::GraphConfig()>& config) {
    if (key != raw_key_) {
        retire(raw_);
        raw_failed_ = false;
        raw_key_ = key;
    }
    if (raw_ || raw_failed_) return raw_.get();
    try {
        raw_ = make_pipeline(config());
        raw_frames_ = 0;
    } catch (const ag::Error& e) {
        raw_failed_ = true;
        last_error_ = std::string("the B side: ") + e.what();
        print_line(std::cerr, "afterglow-view: error: " + last_error_);
    }
    return raw_.get();
}

ag::Pipeline* GraphSession::compare_pipeline(const std::string& node) {
    return compare_side("node:" + node, [&] {
        ag::config::GraphConfig raw = config_;
        const std::set<std::string> off =
            node.empty() ? std::set<std::string>{} : edits::downstream(raw, node);
        for (ag::config::NodeDesc& n : raw.nodes)
            if (n.type != "gamma" && n.type != "gbuffer" && (node.empty() || off.count(n.id)))
                n.enabled = false;
        return raw;
    });
}

ag::Pipeline* GraphSession::preset_pipeline(const std::string& path) {
    return compare_side("preset:" + path, [&] {
        ag::config::GraphConfig c = ag::config::load_file(path);
        // The frame source binds one output image per side, under the graph's output name.
        if (c.outputs.empty() || c.outputs.front().first != output_name_)
            ag::fail_config(path + ": its first output must be \"" + output_name_ +
                            "\", as the graph's, to be shown beside it");
        return c;
    });
}

bool GraphSession::build(ag::config::GraphConfig next) {
    try {
        const ag::config::SceneInfo info = scene_info();
        std::vector<ProbeTap> taps;
        if (probe_ && record_path()) taps = viewer::probe_taps(next);
        auto p = make_pipeline(next, taps);
        ag::graph::CompileOptions no_alias;
        no_alias.aliasing = false;
        unaliased_bytes_ = ag::plan_for(next, info, no_alias).transient_bytes();
        // Drop the old executor's device objects only after the new one exists.
        retire(pipeline_);
        retire(raw_);
        pipeline_ = std::move(p);
        taps_ = std::move(taps);
        frames_ = 0;
        timings_.clear();
        output_name_ = next.outputs.empty() ? "" : next.outputs.front().first;
        raw_failed_ = false;
        config_ = std::move(next);
        last_error_.clear();
        ++generation_;
        if (!restoring_) history_.remember(config_text());
        return true;
    } catch (const ag::Error& e) {
        last_error_ = e.what();
        return false;
    }
}

bool GraphSession::edit(const std::function<void(ag::config::GraphConfig&)>& change) {
    try {
        ag::config::GraphConfig next = config_;
        change(next);
        // Through the text and the loader, as rebuild() does: validated as a file would be.
        return build(ag::config::parse(ag::config::to_json(next).dump(2), config_.path));
    } catch (const ag::Error& e) {
        last_error_ = e.what();
        return false;
    }
}

bool GraphSession::rebuild() {
    // An edit made in place (a widget): through the loader like any other.
    return edit([](ag::config::GraphConfig&) {});
}

void GraphSession::set_size(uint32_t width, uint32_t height) {
    if (width == width_ && height == height_) return;
    if (!is_scene()) return; // an EXR frame has its own size; the presenter letterboxes
    width_ = width;
    height_ = height;
    if (!build(config_)) print_line(std::cerr, "afterglow-view: error: " + last_error_);
}

void GraphSession::set_camera_pose(const ag::scene::Mat4& world_from_camera) {
    // The G-buffer reads the pose from the frame constants (engine/pipeline.h): nothing to
    // rebuild. The source's camera follows, so a rebuild for another reason keeps the view.
    source_.frame.camera_pose = world_from_camera;
    if (source_.camera) source_.camera->world_from_camera = world_from_camera;
}

std::string GraphSession::config_text() const {
    return ag::config::to_json(config_).dump(2) + "\n";
}

void GraphSession::save(const std::string& path) const {
    const std::string text = config_text();
    ag::write_file_atomic(path, text.data(), text.size());
}

bool GraphSession::restore(const std::string* text, int step) {
    if (!text) return false;
    restoring_ = true;
    bool ok = false;
    try {
        ok = build(ag::config::parse(*text, config_.path));
    } catch (const ag::Error& e) {
        last_error_ = e.what();
    }
    restoring_ = false;
    if (ok) history_.moved(step);
    return ok;
}

bool GraphSession::undo() {
    // An edit made in place that did not build is not an entry: going back to the last
    // built config undoes it.
    if (history_.current() && *history_.current() != config_text())
        return restore(history_.current(), 0);
    return restore(history_.undo_text(), -1);
}

bool GraphSession::redo() {
    return restore(history_.redo_text(), +1);
}

bool GraphSession::reset_param(const std::string& node, const std::string& param) {
    for (ag::config::NodeDesc& n : config_.nodes)
        if (n.id == node) {
            n.params.erase(param);
            n.written_params.erase(param);
            return rebuild();
        }
    last_error_ = "reset: the graph has no node " + node;
    return false;
}

bool GraphSession::reset_node(const std::string& node) {
    for (ag::config::NodeDesc& n : config_.nodes)
        if (n.id == node) {
            n.params = nlohmann::json::object();
            n.written_params = nlohmann::json::object();
            return rebuild();
        }
    last_error_ = "reset: the graph has no node " + node;
    return false;
}

void GraphSession::add_preset(const std::string& path) {
    if (std::find(presets_.begin(), presets_.end(), path) == presets_.end())
        presets_.push_back(path);
}

void GraphSession::save_as(const std::string& path) {
    save(path);
    add_preset(path);
}

bool GraphSession::load_preset(const std::string& path) {
    try {
        if (!build(ag::config::load_file(path))) return false;
    } catch (const ag::Error& e) {
        last_error_ = e.what();
        return false;
    }
    add_preset(path);
    return true;
}

} // namespace viewer
