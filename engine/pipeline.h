#pragma once
// The embedding API: a graph config compiled for one scene, ready to run frames.
//
// The GPU path (docs/embedding.md): the host's device, images and command buffers.
//   ag::vk::Context ctx(host_device);          // adopts, never destroys
//   ag::EmbedOptions embed;                    // frames in flight, host images + states
//   embed.images = {{"scene.color", before, after}, {"final", before, after}};
//   ag::Pipeline p(ctx, shaders, ag::shipped::load_config("default.json"), {w, h}, embed);
//   p.record(cmd, frame, {{"scene.color", {img, view, format, {w, h}, usage}},  // checked
//                         {"final", {out, out_view, out_format, {w, h}, out_usage}}});
//
// The CPU path, layered on the same executor:
//   ag::vk::Context ctx;                       // device, validation from the environment
//   ag::vk::ShaderCompiler shaders;
//   ag::Pipeline p(ctx, shaders, ag::config::load_file("default.json"), {1920, 1080});
//   p.run({.color = frame});
//   ag::Image out = p.output("final");
#include "engine/config/builder.h"
#include "engine/config/shipped_config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>

namespace ag {

struct FrameInputs {
    Image color;                 // linear HDR, 3 or 4 channels
    std::optional<Image> depth;  // 1 channel, view-space metres
    std::optional<Image> normal; // 3 or 4 channels
    float dt_s = 1.0f / 60.0f;   // time since the previous frame (temporal nodes)
    // The frame's absolute number in its shot (1001 for beauty.1001.exr; 0 for a single
    // image): per-frame noise (film_grain) is seeded by it, so a shard renders what one
    // run does. Unlike the pipeline's own frame count it does not depend on where a run began.
    uint32_t shot_frame = 0;
    // The camera's pose for this frame (world-from-camera, column-major, rigid), replacing
    // the scene camera's: a rendered scene's G-buffer reads it per frame, so moving the
    // camera needs no rebuild. The projection (field of view, near/far, lens) stays the
    // built one: changing it is a rebuild (SceneInfo::camera). Ignored without a scene.
    std::optional<scene::Mat4> camera_pose;
    // This frame's sub-pixel offset of the projection in pixels (frame constants'
    // jitter_px), for temporal nodes; the host applies the same to its own projection.
    std::array<float, 2> jitter_px = {0, 0};
    // A rendered scene's moving objects: pose i (world from rest pose, affine) moves the
    // meshes whose Mesh::object is i (engine/scene/objects.h); absent ones stay at rest. Per
    // frame, no rebuild; the G-buffer's motion follows them. Ignored without a scene.
    std::vector<scene::Mat4> object_poses;
    // Any scene slot by its name in kSceneSlots (engine/base/scene_slots.h): "material",
    // "motion", ... (color, depth and normal may be given here too; a field above wins).
    // An unknown name is an error naming the known ones.
    std::map<std::string, Image> slots;
    // The image of slot `name` (the fields color, depth, normal, else `slots`), or null.
    const Image* slot(const std::string& name) const;
};

// The per-frame values of a recorded frame (FrameInputs has the same for run()): they fill
// the frame constants, so none of them rebuilds the graph.
struct FrameValues {
    float dt_s = 1.0f / 60.0f;               // FrameInputs::dt_s
    uint32_t shot_frame = 0;                 // FrameInputs::shot_frame
    std::optional<scene::Mat4> camera_pose;  // FrameInputs::camera_pose
    std::array<float, 2> jitter_px = {0, 0}; // FrameInputs::jitter_px
    std::vector<scene::Mat4> object_poses;   // FrameInputs::object_poses
};

// A scene input ("scene.color", "scene.depth", "scene.normal") or a graph output (its
// config name, e.g. "final") bound to one of the host's images.
struct HostBinding {
    std::string name;
    // The image's layout, and the stages/accesses that last touched it, before the graph
    // (the graph waits for them); and what it must be in after (later host work waits on
    // the graph's last access through these). `write` is not used.
    graph::Access before, after;
    // The host image's format; VK_FORMAT_UNDEFINED: the graph resource's (host_format()).
    // An output may be R8G8B8A8_UNORM, R8G8B8A8_SRGB, B8G8R8A8_UNORM, B8G8R8A8_SRGB,
    // R16G16B16A16_SFLOAT (scRGB swapchains), A2B10G10R10_UNORM_PACK32 (HDR10 swapchains) or
    // R32G32B32A32_SFLOAT (docs/embedding.md, "Output formats").
    VkFormat format = VK_FORMAT_UNDEFINED;
};

// What a host image bound to one name must be (Pipeline::host_requirements): record()
// checks a described graph::HostImage against it before it records anything.
struct HostRequirements {
    std::string name;                      // as the host names it ("final", "scene.color")
    VkFormat format = VK_FORMAT_UNDEFINED; // the one format record() accepts now
    std::vector<VkFormat> formats;         // what a HostBinding may name instead (a rebuild)
    VkExtent2D extent = {0, 0};            // mip 0; one mip level, one layer, 2D
    VkImageUsageFlags usage = 0;           // at least these (0: culled, record() ignores the name)
    graph::Access before, after; // the binding's layouts, stages and accesses at the boundary
};

struct EmbedOptions {
    uint32_t frames_in_flight = 2; // 1..3 (descriptor sets and timestamps per frame)
    std::vector<HostBinding> images;
};

class Pipeline {
  public:
    Pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders, config::GraphConfig config,
             const config::SceneInfo& scene, const graph::CompileOptions& options = {});
    // The GPU path: records into the host's command buffers (record()); run() and
    // output() are refused.
    Pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders, config::GraphConfig config,
             const config::SceneInfo& scene, const EmbedOptions& embed,
             const graph::CompileOptions& options = {});

    // Records frame `frame` (the host's counter, +1 per frame) into cmd: no submit, no wait,
    // no host-visible memory. images: one per EmbedOptions::images name. Before recording
    // frame n the host must have seen frame n - frames_in_flight finish (its fence).
    void record(VkCommandBuffer cmd, uint64_t frame,
                const std::map<std::string, graph::HostImage>& images, float dt_s = 1.0f / 60.0f,
                uint32_t shot_frame = 0, // FrameInputs::shot_frame
                const std::optional<scene::Mat4>& camera_pose = std::nullopt); // and its pose
    void record(VkCommandBuffer cmd, uint64_t frame,
                const std::map<std::string, graph::HostImage>& images, const FrameValues& values);
    // Per-pass GPU timings of a recorded frame the host knows has finished (else empty).
    std::vector<graph::PassTiming> frame_timings(uint64_t frame) const;
    // The Vulkan format a host image bound to `name` must have: its binding's format if it
    // names one, else the graph resource's.
    VkFormat host_format(const std::string& name) const;
    // What a host image bound to `name` (one of EmbedOptions::images) must be; the GPU path
    // only. Throws ag::Error (Config) for a name that is not bound.
    HostRequirements host_requirements(const std::string& name) const;
    // A new extent: rebuilds the graph (history starts afresh). The host must have waited
    // for every frame it recorded. On error keeps the old graph and returns the message.
    std::string resize(uint32_t width, uint32_t height);

    void run(const FrameInputs& frame);
    Image output(const std::string& name) const;
    const std::vector<std::pair<std::string, graph::ResourceId>>& outputs() const {
        return built_.outputs;
    }

    // Replaces the graph with a new config; on any error keeps the old graph running and
    // returns the message (empty on success).
    std::string reload(const std::string& path);

    const graph::Plan& plan() const { return executor_->plan(); }
    const std::vector<std::string>& notes() const { return built_.notes; }
    const std::vector<graph::PassTiming>& timings() const { return executor_->timings(); }
    double gpu_frame_ms() const { return executor_->gpu_frame_ms(); }
    const config::GraphConfig& config() const { return config_; }
    uint64_t host_visible_bytes() const { return executor_->host_visible_bytes(); }

  private:
    // This frame's constants; throws ag::Error (InputData) for a bad dt_s, pose or jitter.
    nodes::FrameConstants frame_constants(const FrameValues& values) const;
    // After a frame ran: what the next frame's constants carry over from this one.
    void advance(const std::optional<nodes::FrameConstants>& ran);
    static void upload_constants(graph::Executor& executor, const config::BuiltGraph& built);
    // Builds, compiles and prepares an executor for (config, scene) with this pipeline's
    // options; throws on error and leaves the pipeline as it was.
    std::unique_ptr<graph::Executor> make_executor(const config::GraphConfig& config,
                                                   const config::SceneInfo& scene,
                                                   config::BuiltGraph& built) const;
    // Builds the replacement first: on any error the old graph stays and the message returns.
    std::string replace(const std::function<config::GraphConfig()>& config,
                        const config::SceneInfo& scene);
    graph::ResourceId bound_resource(const config::BuiltGraph& built,
                                     const std::string& name) const;
    vk::Context& ctx_;
    vk::ShaderCompiler& shaders_;
    config::GraphConfig config_;
    config::SceneInfo scene_;
    graph::CompileOptions options_;
    std::optional<EmbedOptions> embed_; // the GPU path
    // The plan resource record() binds a host image name to (the host phase may have moved
    // an output onto a copy of it).
    std::string host_resource(const std::string& name) const;
    // The plan's host entry of EmbedOptions::images[i] (make_executor appends them after
    // options_.host, in order).
    const graph::HostBoundary& host_boundary(size_t i) const;
    // Every binding has an image, every image a binding, each described in full (HostImage's
    // format, extent and usage are required) and matching host_requirements; else one
    // ag::Error (Config) naming the binding as the host named it and the field.
    void check_host_images(const std::map<std::string, graph::HostImage>& images) const;
    config::BuiltGraph built_;
    std::unique_ptr<graph::Executor> executor_;
    uint32_t frames_ = 0; // frames run by this executor (a reload starts history afresh)
    double time_s_ = 0;   // the sum of dt_s over those frames
    std::optional<std::array<float, 16>> prev_view_; // the last frame's view_from_world
    // The G-buffer's object transforms for this frame (scene/objects.h), or empty when the
    // graph draws no scene; the poses are kept for the next frame's previous ones.
    std::vector<uint8_t> object_constants(const std::vector<scene::Mat4>& poses);
    std::optional<std::vector<scene::Mat4>> prev_objects_;
};

// Plan only (no device): what `afterglow plan` prints.
graph::Plan plan_for(const config::GraphConfig& config, const config::SceneInfo& scene,
                     const graph::CompileOptions& options = {},
                     std::vector<std::string>* notes = nullptr);

} // namespace ag
