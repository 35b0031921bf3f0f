#pragma once
// The graph the viewer runs: its config (editable live), the scene it runs on, the files it
// came from (watched for hot reload) and the compiled ag::Pipeline. Every change of the
// graph (a file on disk, a widget, a toggle, a new window size) goes through rebuild(),
// which keeps the last good pipeline on any error and reports the message. A camera move
// is per-frame data (FrameInputs::camera_pose): no rebuild, no device wait.
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/scene.h"
#include "engine/vk/context.h"
#include "engine/vk/shader_compiler.h"
#include "samples/viewer/edit_history.h"
#include "samples/viewer/pixel_probe.h"

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace viewer {

// What the graph runs on: a rendered scene (demo or glTF) or a fixed EXR frame.
struct SceneSource {
    std::unique_ptr<ag::scene::Scene> rendered; // null for an EXR input
    ag::FrameInputs frame; // EXR pixels (unused for a rendered scene), the camera's pose
    std::set<std::string> slots = {"color"};
    std::optional<ag::scene::Camera> camera;
    uint32_t width = 0, height = 0; // the EXR's size (a scene takes the window's)
    std::string description;
};

class GraphSession {
  public:
    GraphSession(ag::vk::Context& ctx, std::string graph_path, SceneSource source);

    // The recorded GPU path (the window's): every pipeline is built with EmbedOptions
    // (`frames_in_flight`, the config's first output and, for an EXR, its scene slots as
    // host images), and `wait_idle` runs before a pipeline with frames in flight is
    // destroyed. Call before start(). Without it: the CPU-image path (in-process tests).
    void use_record_path(uint32_t frames_in_flight, std::function<void()> wait_idle);
    bool record_path() const { return frames_in_flight_ > 0; }
    // The host image name of the graph's output ("final" in the shipped configs).
    const std::string& output_name() const { return output_name_; }
    // The frame counter to record `p` with next (+1 per call; a new pipeline starts at 0).
    uint64_t next_frame(const ag::Pipeline& p);
    // How many frames `p` has been recorded for (the next one's counter).
    uint64_t frames_recorded(const ag::Pipeline& p) const;
    // Per-pass GPU times of the last finished frame (record path: set by the frame source
    // from Pipeline::frame_timings; CPU path: the pipeline's last run) and their sum.
    void set_timings(std::vector<ag::graph::PassTiming> t) { timings_ = std::move(t); }
    const std::vector<ag::graph::PassTiming>& timings() const;
    double gpu_frame_ms() const;

    // Loads the graph file and builds for this size; throws ag::Error when the first build
    // fails (there is no last good graph yet).
    void start(uint32_t width, uint32_t height);

    // Rebuilds if a watched file changed (graph JSON, files its params name, shaders).
    // Returns true if it tried; the result is in last_error().
    bool poll_files();
    // Rebuild from the current (edited) config, for this size and camera.
    bool rebuild();
    // A structural edit (graph_edits.h) on a copy of the config, validated and built; on
    // any error the config and the pipeline stay as they were (last_error() says why).
    bool edit(const std::function<void(ag::config::GraphConfig&)>& change);
    void set_size(uint32_t width, uint32_t height);
    // A rendered scene's camera moved (pose only: the projection is the build's). The next
    // frame records with it (camera_pose()); a later rebuild builds with it too.
    void set_camera_pose(const ag::scene::Mat4& world_from_camera);
    const std::optional<ag::scene::Mat4>& camera_pose() const { return source_.frame.camera_pose; }

    ag::Pipeline& pipeline() { return *pipeline_; }
    const ag::Pipeline& pipeline() const { return *pipeline_; }
    ag::config::GraphConfig& config() { return config_; } // edit, then rebuild()
    const ag::config::GraphConfig& config() const { return config_; }
    const SceneSource& source() const { return source_; }
    const std::string& graph_path() const { return graph_path_; }
    const std::string& last_error() const { return last_error_; }
    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }
    uint64_t unaliased_bytes() const { return unaliased_bytes_; }
    bool is_scene() const { return source_.rendered != nullptr; }
    uint32_t generation() const { return generation_; } // successful builds so far

    // The B side of the A/B view and the graph toggle: the same config with nodes bypassed
    // (gamma is kept, so B is display-encoded too). With an empty `node`, every node: the
    // raw scene colour; else that node and everything downstream of it: the node's input.
    // Built on first use after each rebuild or change of node; null if that fails.
    ag::Pipeline* compare_pipeline(const std::string& node = "");

    // The pixel probe (pixel_probe.h; record path only): on, the graph is built with each
    // node's "color" as an extra output, bound to the frame source's probe images. Takes
    // effect at the next rebuild().
    void set_probe(bool on) { probe_ = on; }
    bool probe() const { return probe_; }
    const std::vector<ProbeTap>& probe_taps() const { return taps_; }

    // The current config as graph JSON, written atomically to `path`.
    void save(const std::string& path) const;
    // What save() writes, and what the history holds.
    std::string config_text() const;

    // Undo / redo (edit_history.h): every build that changed the config is an entry. They
    // build the previous / next config (a widget's edit that failed to build is undone
    // first); false at either end or if that build fails (last_error()).
    bool undo();
    bool redo();
    const EditHistory& history() const { return history_; }
    // A parameter, or every parameter of a node, back to its type's default (the loader
    // fills it in); rebuilt. False for an unknown node, or if the build fails.
    bool reset_param(const std::string& node, const std::string& param);
    bool reset_node(const std::string& node);

    // Presets: plain graph files. save_as() writes the config and lists the file;
    // load_preset() builds one (any graph file: its nodes, parameters and outputs; the
    // scene, size and camera stay) and lists it. Each throws or returns false with the
    // message in last_error().
    void save_as(const std::string& path);
    bool load_preset(const std::string& path);
    void add_preset(const std::string& path); // to the list only
    const std::vector<std::string>& presets() const { return presets_; }
    // The A/B view's B side from a preset file (tuning A against tuning B), built on first
    // use after each rebuild; null if that fails (the message on stderr and last_error()).
    ag::Pipeline* preset_pipeline(const std::string& path);

  private:
    ag::config::SceneInfo scene_info() const;
    // `taps`: the probe's extra outputs (the graph's own pipeline only, not the B side).
    std::unique_ptr<ag::Pipeline> make_pipeline(const ag::config::GraphConfig& c,
                                                const std::vector<ProbeTap>& taps = {});
    void retire(std::unique_ptr<ag::Pipeline>& p); // waits for its frames, then destroys
    std::map<std::string, std::filesystem::file_time_type> watched_now() const;
    bool build(ag::config::GraphConfig next);
    // The B side keyed by what it shows ("node:<id>", "preset:<path>"): kept until the key
    // or the graph changes.
    ag::Pipeline* compare_side(const std::string& key,
                               const std::function<ag::config::GraphConfig()>& config);
    bool restore(const std::string* text, int step);

    ag::vk::Context& ctx_;
    std::unique_ptr<ag::vk::ShaderCompiler> shaders_;
    std::string graph_path_;
    SceneSource source_;
    ag::config::GraphConfig config_;
    std::unique_ptr<ag::Pipeline> pipeline_;
    std::unique_ptr<ag::Pipeline> raw_;
    std::string raw_key_;
    bool raw_failed_ = false;
    std::map<std::string, std::filesystem::file_time_type> watched_;
    std::string last_error_;
    uint32_t width_ = 0, height_ = 0;
    uint64_t unaliased_bytes_ = 0;
    uint32_t generation_ = 0;
    uint32_t frames_in_flight_ = 0; // 0: the CPU-image path
    std::function<void()> wait_idle_;
    std::string output_name_;
    uint64_t frames_ = 0, raw_frames_ = 0;
    std::vector<ag::graph::PassTiming> timings_;
    bool probe_ = false;
    std::vector<ProbeTap> taps_; // the current pipeline's
    EditHistory history_;
    bool restoring_ = false; // an undo / redo builds: not a new entry
    std::vector<std::string> presets_;
};

} // namespace viewer
