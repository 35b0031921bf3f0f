#include "engine/pipeline.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/base/scene_slots.h"
#include "engine/frame_jitter.h"
#include "engine/graph/host_targets.h"
#include "engine/graph/lut_probe.h"
#include "engine/graph/verifier.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/objects.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace ag {

namespace {

std::string known_scene_slots() {
    std::string known;
    for (const SceneSlot& s : kSceneSlots)
        known += (known.empty() ? "" : ", ") + std::string(s.name);
    return known;
}

} // namespace

const Image* FrameInputs::slot(const std::string& name) const {
    if (name == "color") return &color;
    if (name == "depth" && depth) return &*depth;
    if (name == "normal" && normal) return &*normal;
    auto it = slots.find(name);
    return it == slots.end() ? nullptr : &it->second;
}

graph::Plan plan_for(const config::GraphConfig& config, const config::SceneInfo& scene,
                     const graph::CompileOptions& options, std::vector<std::string>* notes) {
    config::BuiltGraph built = config::build_graph(config, scene);
    if (notes) *notes = built.notes;
    return graph::compile(built.graph, options);
}

Pipeline::Pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders, config::GraphConfig config,
                   const config::SceneInfo& scene, const graph::CompileOptions& options)
    : ctx_(ctx), shaders_(shaders), config_(std::move(config)), scene_(scene), options_(options) {
    executor_ = make_executor(config_, scene_, built_);
}

Pipeline::Pipeline(vk::Context& ctx, vk::ShaderCompiler& shaders, config::GraphConfig config,
                   const config::SceneInfo& scene, const EmbedOptions& embed,
                   const graph::CompileOptions& options)
    : ctx_(ctx), shaders_(shaders), config_(std::move(config)), scene_(scene), options_(options),
      embed_(embed) {
    if (embed.frames_in_flight < 1 || embed.frames_in_flight > 3)
        fail_config("frames_in_flight must be 1..3, got " + std::to_string(embed.frames_in_flight));
    executor_ = make_executor(config_, scene_, built_);
}

graph::ResourceId Pipeline::bound_resource(const config::BuiltGraph& built,
                                           const std::string& name) const {
    for (auto& [n, id] : built.outputs)
        if (n == name) return id;
    const graph::ResourceId r = built.graph.find_resource(name);
    if (r != graph::kNoResource && built.graph.resource(r).imported && name.rfind("scene.", 0) == 0)
        return r;
    std::string known;
    for (auto& [n, id] : built.outputs)
        known += " " + n;
    for (const std::string& slot : scene_.slots)
        known += " " + config::scene_resource(slot);
    fail_config("host image '" + name +
                "': not an output or scene input of the graph (have:" + known + ")");
}

std::unique_ptr<graph::Executor> Pipeline::make_executor(const config::GraphConfig& config,
                                                         const config::SceneInfo& scene,
                                                         config::BuiltGraph& built) const {
    config::BuiltGraph next = config::build_graph(config, scene);
    graph::CompileOptions options = options_;
    // The colour-LUT bake is taken only where it measures within a code on this device; an
    // embedded graph stays exact (the probe would run submits of its own on the host's
    // queue and memory, which the host did not ask for).
    if (options.lut_bake && !options.lut_bake_measure && !embed_)
        options.lut_bake_measure = graph::lut_bake_measure(ctx_, shaders_);
    graph::ExecutorOptions exec;
    if (embed_) {
        exec.frames_in_flight = embed_->frames_in_flight;
        for (const HostBinding& b : embed_->images)
            options.host.push_back({bound_resource(next, b.name), b.before, b.after, b.format});
    }
    auto executor = std::make_unique<graph::Executor>(ctx_, shaders_,
                                                      graph::compile(next.graph, options), exec);
    upload_constants(*executor, next);
    if (embed_) executor->seal_for_recording();
    built = std::move(next);
    return executor;
}

// Node-supplied data stays in the executor's staging memory and is copied every frame.
void Pipeline::upload_constants(graph::Executor& executor, const config::BuiltGraph& built) {
    for (const nodes::ConstantData& c : built.constants) {
        if (c.bytes.empty())
            executor.upload(c.resource, c.image);
        else
            executor.upload_buffer(c.resource, c.bytes.data(), c.bytes.size());
    }
}

nodes::FrameConstants Pipeline::frame_constants(const FrameValues& v) const {
    if (!(v.dt_s >= 0.0f) || !std::isfinite(v.dt_s))
        fail_input("frame time dt_s must be finite and >= 0, got " + std::to_string(v.dt_s));
    // The host's, else the sequence's where the graph wants it (engine/frame_jitter.h).
    const std::array<float, 2> jitter = frame_jitter(config_, scene_, v.jitter_px, frames_);
    for (float j : jitter)
        if (!std::isfinite(j) || std::fabs(j) > 1.0f)
            fail_input("jitter_px must be finite and within one pixel, got " + std::to_string(j));
    nodes::FrameConstants c{};
    c.dt_s = v.dt_s;
    c.frame_index = frames_;
    c.history_valid = frames_ > 0 ? 1u : 0u;
    c.shot_frame = v.shot_frame;
    c.time_s = float(time_s_);
    c.jitter_px[0] = jitter[0];
    c.jitter_px[1] = jitter[1];
    const scene::Mat4 identity = scene::identity();
    std::copy(identity.begin(), identity.end(), c.view_from_world);
    std::copy(identity.begin(), identity.end(), c.clip_from_view);
    const std::optional<scene::Mat4> world_from_camera =
        v.camera_pose   ? v.camera_pose
        : scene_.camera ? std::optional(scene_.camera->world_from_camera)
                        : std::nullopt;
    if (world_from_camera) {
        const std::optional<scene::Mat4> view = scene::invert(*world_from_camera);
        if (!view) fail_input("camera pose: the matrix is singular or not finite");
        std::copy(view->begin(), view->end(), c.view_from_world);
    }
    if (scene_.camera) { // the G-buffer's projection (passes/gbuffer.cpp), the same way
        const scene::Mat4 proj = scene::clip_from_view(
            *scene_.camera, scene::aspect_for(*scene_.camera, scene_.width, scene_.height));
        std::copy(proj.begin(), proj.end(), c.clip_from_view);
    }
    const float* prev = prev_view_ ? prev_view_->data() : c.view_from_world;
    std::copy(prev, prev + 16, c.prev_view_from_world);
    return c;
}

std::vector<uint8_t> Pipeline::object_constants(const std::vector<scene::Mat4>& poses) {
    const graph::ResourceId r = built_.graph.find_resource(scene::kObjectsResource);
    if (r == graph::kNoResource) return {};
    const size_t count = built_.graph.resource(r).buffer_bytes / scene::kObjectBytes;
    std::vector<uint8_t> bytes =
        scene::object_bytes(count, poses, prev_objects_ ? &*prev_objects_ : nullptr);
    prev_objects_ = poses;
    return bytes;
}

void Pipeline::advance(const std::optional<nodes::FrameConstants>& ran) {
    ++frames_;
    if (!ran) return;
    time_s_ += ran->dt_s;
    prev_view_.emplace();
    std::copy(ran->view_from_world, ran->view_from_world + 16, prev_view_->begin());
}

void Pipeline::record(VkCommandBuffer cmd, uint64_t frame,
                      const std::map<std::string, graph::HostImage>& images, float dt_s,
                      uint32_t shot_frame, const std::optional<scene::Mat4>& camera_pose) {
    record(cmd, frame, images, FrameValues{dt_s, shot_frame, camera_pose});
}

void Pipeline::record(VkCommandBuffer cmd, uint64_t frame,
                      const std::map<std::string, graph::HostImage>& images,
                      const FrameValues& values) {
    if (!embed_) fail_runtime("record: this pipeline was built for the CPU path (run)");
    check_host_images(images);
    graph::RecordInputs in;
    for (auto& [name, image] : images)
        in.images[host_resource(name)] = image;
    std::optional<nodes::FrameConstants> c;
    if (built_.graph.find_resource(nodes::kFrameConstants) != graph::kNoResource) {
        c = frame_constants(values);
        auto& bytes = in.buffers[nodes::kFrameConstants];
        bytes.resize(sizeof *c);
        std::memcpy(bytes.data(), &*c, sizeof *c);
    }
    if (std::vector<uint8_t> objects = object_constants(values.object_poses); !objects.empty())
        in.buffers[scene::kObjectsResource] = std::move(objects);
    executor_->record(cmd, frame, in);
    advance(c);
}

std::vector<graph::PassTiming> Pipeline::frame_timings(uint64_t frame) const {
    return executor_->frame_timings(frame);
}

std::string Pipeline::host_resource(const std::string& name) const {
    const graph::ResourceId r = bound_resource(built_, name); // throws for an unknown name
    for (size_t i = 0; embed_ && i < embed_->images.size(); ++i)
        if (embed_->images[i].name == name)
            return executor_->plan().graph.resource(host_boundary(i).resource).name;
    return built_.graph.resource(r).name;
}

const graph::HostBoundary& Pipeline::host_boundary(size_t i) const {
    const std::vector<graph::HostBoundary>& host = executor_->plan().host;
    if (!embed_ || options_.host.size() + i >= host.size())
        fail_runtime("host binding " + std::to_string(i) + " has no entry in the plan");
    return host[options_.host.size() + i];
}

HostRequirements Pipeline::host_requirements(const std::string& name) const {
    if (!embed_) fail_config("host_requirements: this pipeline was built for the CPU path (run)");
    std::string bound;
    for (size_t i = 0; i < embed_->images.size(); ++i) {
        const HostBinding& b = embed_->images[i];
        bound += (bound.empty() ? "" : ", ") + b.name;
        if (b.name != name) continue;
        const graph::Plan& plan = executor_->plan();
        const graph::HostBoundary& h = host_boundary(i);
        const graph::Resource& res = plan.graph.resource(h.resource);
        HostRequirements req;
        req.name = name;
        req.format = host_format(name);
        // An input is read in its graph format; an output may be written in any host format.
        req.formats = res.imported ? std::vector<VkFormat>{graph::vk_format(res.image.format)}
                                   : graph::host_output_formats();
        req.extent = {plan.resources[h.resource].extent.width,
                      plan.resources[h.resource].extent.height};
        req.usage = graph::host_usage(plan, h);
        req.before = b.before;
        req.after = b.after;
        return req;
    }
    fail_config("host image '" + config::echo(name) +
                "': not bound in EmbedOptions::images (bound: " + config::echo(bound) + ")");
}

void Pipeline::check_host_images(const std::map<std::string, graph::HostImage>& images) const {
    for (auto& [name, image] : images) {
        bound_resource(built_, name); // an unknown name: the graph's names in the message
        host_requirements(name);      // a known one the pipeline was not built to bind
    }
    for (const HostBinding& b : embed_->images) {
        const HostRequirements req = host_requirements(b.name);
        if (req.usage == 0) continue; // culled: nothing reads or writes it
        const std::string what = "record: host image '" + config::echo(b.name) + "'";
        auto it = images.find(b.name);
        if (it == images.end() || !it->second.image || !it->second.view)
            fail_config("record: no host image given for '" + config::echo(b.name) +
                        "' (or no view); EmbedOptions::images binds it");
        const graph::HostImage& img = it->second;
        const auto size = [](VkExtent2D e) {
            return std::to_string(e.width) + "x" + std::to_string(e.height);
        };
        // Vulkan cannot be asked how an image was made: each field is the host's statement,
        // so one left at its default is an error, not a field taken on trust.
        const auto unset = [&](const char* field, const std::string& needed) {
            fail_config(what + ": HostImage::" + field + " is not set; host_requirements(\"" +
                        config::echo(b.name) + "\") needs " + needed);
        };
        if (img.format == VK_FORMAT_UNDEFINED) unset("format", graph::vk_format_name(req.format));
        if (img.extent.width == 0 || img.extent.height == 0) unset("extent", size(req.extent));
        if (img.usage == 0) unset("usage", "at least " + graph::image_usage_names(req.usage));
        if (img.format != req.format)
            fail_config(what + ": format " + graph::vk_format_name(img.format) + ", expected " +
                        graph::vk_format_name(req.format));
        if (img.extent.width != req.extent.width || img.extent.height != req.extent.height)
            fail_config(what + ": size " + size(img.extent) + ", expected " + size(req.extent));
        if ((img.usage & req.usage) != req.usage)
            fail_config(what + ": usage " + graph::image_usage_names(img.usage) + " lacks " +
                        graph::image_usage_names(req.usage & ~img.usage) +
                        " (needed: " + graph::image_usage_names(req.usage) + ")");
        if (img.after && img.after->layout == VK_IMAGE_LAYOUT_UNDEFINED)
            fail_config(what + ": its `after` layout is UNDEFINED (a state an image can be "
                               "left in has a layout)");
    }
}

VkFormat Pipeline::host_format(const std::string& name) const {
    const graph::ResourceId r = bound_resource(built_, name);
    if (embed_)
        for (const HostBinding& b : embed_->images)
            if (b.name == name && b.format != VK_FORMAT_UNDEFINED) return b.format;
    return graph::vk_format(built_.graph.resource(r).image.format);
}

std::string Pipeline::resize(uint32_t width, uint32_t height) {
    config::SceneInfo scene = scene_;
    scene.width = width;
    scene.height = height;
    return replace([&] { return config_; }, scene);
}

std::string Pipeline::replace(const std::function<config::GraphConfig()>& config,
                              const config::SceneInfo& scene) {
    try {
        config::GraphConfig next = config();
        config::BuiltGraph built;
        auto executor = make_executor(next, scene, built);
        config_ = std::move(next);
        scene_ = scene;
        built_ = std::move(built);
        executor_ = std::move(executor);
        frames_ = 0;
        time_s_ = 0;
        prev_view_.reset();
        prev_objects_.reset();
        return "";
    } catch (const Error& e) {
        return e.what();
    }
}

void Pipeline::run(const FrameInputs& frame) {
    auto upload = [&](const std::string& slot, const Image& img) {
        // Only imported slots take pixels: a rendered scene makes its own.
        const graph::ResourceId r = built_.graph.find_resource(config::scene_resource(slot));
        if (r == graph::kNoResource || !built_.graph.resource(r).imported) return;
        if (img.width != scene_.width || img.height != scene_.height)
            fail_input("scene " + slot + " is " + std::to_string(img.width) + "x" +
                       std::to_string(img.height) + ", the pipeline was built for " +
                       std::to_string(scene_.width) + "x" + std::to_string(scene_.height));
        executor_->upload(config::scene_resource(slot), img);
    };
    for (auto& [name, img] : frame.slots)
        if (!find_scene_slot(name))
            fail_config("FrameInputs: no scene slot '" + name + "' (have: " + known_scene_slots() +
                        ")");
    for (const SceneSlot& s : kSceneSlots)
        if (const Image* img = frame.slot(std::string(s.name))) upload(std::string(s.name), *img);
    // Checked (and so able to fail) only where a pass reads them, as before the channel grew.
    std::optional<nodes::FrameConstants> c;
    if (built_.graph.find_resource(nodes::kFrameConstants) != graph::kNoResource) {
        c = frame_constants({frame.dt_s, frame.shot_frame, frame.camera_pose, frame.jitter_px});
        executor_->upload_buffer(nodes::kFrameConstants, &*c, sizeof *c);
    }
    if (const std::vector<uint8_t> objects = object_constants(frame.object_poses); !objects.empty())
        executor_->upload_buffer(scene::kObjectsResource, objects.data(), objects.size());
    executor_->run();
    advance(c);
}

Image Pipeline::output(const std::string& name) const {
    for (auto& [n, id] : built_.outputs)
        if (n == name) return executor_->download(built_.graph.resource(id).name);
    fail_config("the graph has no output '" + name + "'");
}

std::string Pipeline::reload(const std::string& path) {
    return replace([&] { return config::load_file(path, config::registry_of(config_)); }, scene_);
}

} // namespace ag
