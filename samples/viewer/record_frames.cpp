#include "samples/viewer/record_frames.h"

#include "samples/viewer/image_barrier.h"

#include "engine/base/error.h"
#include "engine/vk/check.h"

#include <algorithm>
#include <cstring>

namespace viewer {

RecordedFrames::RecordedFrames(Presenter& presenter, GraphSession& session)
    : presenter_(presenter), session_(session) {
    if (!session_.is_scene()) upload_inputs();
}

RecordedFrames::~RecordedFrames() {
    presenter_.wait_idle();
    destroy(out_main_);
    destroy(out_b_);
    for (auto& [name, t] : in_)
        destroy(t);
    for (auto& [name, t] : probe_images_)
        destroy(t);
    auto free_staging = [&](Staging& st) {
        if (st.buffer) vkDestroyBuffer(presenter_.device(), st.buffer, nullptr);
        if (st.memory) vkFreeMemory(presenter_.device(), st.memory, nullptr);
    };
    for (Staging& st : staging_)
        free_staging(st);
    for (ProbeSlot& ps : probe_slots_)
        free_staging(ps.buffer);
    for (OutputSlot& os : output_slots_)
        free_staging(os.buffer);
    for (Staging& st : shown_staging_)
        free_staging(st);
    destroy(shown_);
}

void RecordedFrames::make(Target& t, uint32_t w, uint32_t h, VkFormat format,
                          VkImageUsageFlags usage) {
    const VkDevice dev = presenter_.device();
    VkImageCreateInfo ii{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    ii.imageType = VK_IMAGE_TYPE_2D;
    ii.format = format;
    ii.extent = {w, h, 1};
    ii.mipLevels = ii.arrayLayers = 1;
    ii.samples = VK_SAMPLE_COUNT_1_BIT;
    ii.tiling = VK_IMAGE_TILING_OPTIMAL;
    ii.usage = usage | VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    t.usage = ii.usage;
    ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VK_CHECK(vkCreateImage(dev, &ii, nullptr, &t.image));
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(dev, t.image, &req);
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex =
        presenter_.memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    VK_CHECK(vkAllocateMemory(dev, &ai, nullptr, &t.memory));
    VK_CHECK(vkBindImageMemory(dev, t.image, t.memory, 0));
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = t.image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VK_CHECK(vkCreateImageView(dev, &vi, nullptr, &t.view));
    t.width = w;
    t.height = h;
    t.format = format;
}

void RecordedFrames::destroy(Target& t) {
    const VkDevice dev = presenter_.device();
    if (t.view) vkDestroyImageView(dev, t.view, nullptr);
    if (t.image) vkDestroyImage(dev, t.image, nullptr);
    if (t.memory) vkFreeMemory(dev, t.memory, nullptr);
    t = Target{};
}

std::vector<float> RecordedFrames::texels(const ag::FrameInputs& f, const std::string& slot,
                                          VkFormat format) {
    const ag::Image& img = slot == "color" ? f.color : slot == "depth" ? *f.depth : *f.normal;
    const uint32_t channels = format == VK_FORMAT_R32_SFLOAT            ? 1
                              : format == VK_FORMAT_R32G32B32A32_SFLOAT ? 4
                                                                        : 0;
    if (!channels)
        ag::fail_runtime("afterglow-view: scene." + slot + " in format " + std::to_string(format) +
                         " cannot be uploaded (only r32f and rgba32f)");
    std::vector<float> out(img.pixel_count() * channels, 1.0f);
    for (size_t i = 0; i < img.pixel_count(); ++i)
        for (uint32_t c = 0; c < std::min(channels, img.channels); ++c)
            out[i * channels + c] = img.data[i * img.channels + c];
    return out;
}

// The EXR's colour (and depth / normal) into device-local images in the graph's formats,
// once, through one staging buffer; left in GENERAL, as the bindings say.
void RecordedFrames::upload_inputs() {
    const ag::FrameInputs& f = session_.source().frame;
    const ag::Pipeline& p = session_.pipeline();
    Staging st;
    for (const std::string& slot : session_.source().slots) {
        const std::string name = "scene." + slot;
        const VkFormat format = p.host_format(name);
        const std::vector<float> data = texels(f, slot, format);
        presenter_.ensure_buffer(st.buffer, st.memory, st.map, st.size, data.size() * sizeof(float),
                                 VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
        std::memcpy(st.map, data.data(), data.size() * sizeof(float));
        const ag::Image& img = f.color;
        Target& t = in_[name];
        make(t, img.width, img.height, format, VK_IMAGE_USAGE_TRANSFER_DST_BIT);
        presenter_.submit_once([&](VkCommandBuffer cmd) {
            image_barrier(cmd, t.image, VK_PIPELINE_STAGE_2_NONE, 0, VK_PIPELINE_STAGE_2_COPY_BIT,
                          VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                          VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
            VkBufferImageCopy region{};
            region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
            region.imageExtent = {img.width, img.height, 1};
            vkCmdCopyBufferToImage(cmd, st.buffer, t.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                                   &region);
            image_barrier(cmd, t.image, VK_PIPELINE_STAGE_2_COPY_BIT,
                          VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                          VK_ACCESS_2_SHADER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                          VK_IMAGE_LAYOUT_GENERAL);
        });
    }
    // submit_once waited for the queue: the staging buffer is free.
    if (st.buffer) vkDestroyBuffer(presenter_.device(), st.buffer, nullptr);
    if (st.memory) vkFreeMemory(presenter_.device(), st.memory, nullptr);
}

void RecordedFrames::set_input(const ag::FrameInputs& frame) {
    pending_ = &frame;
}

// A sequence's new frame, in the frame's own command buffer. The staging buffer is this
// frame slot's: the frame that used it last has finished (the presenter waited on its
// fence). The images stay in GENERAL: first a barrier after every earlier frame's compute
// reads (write-after-read), then the copy, then a barrier that leaves them as the host
// bindings' "before" state says (compute reads in GENERAL).
void RecordedFrames::record_input_copies(VkCommandBuffer cmd) {
    const ag::FrameInputs& f = *pending_;
    pending_ = nullptr;
    const ag::Pipeline& p = session_.pipeline();
    std::vector<std::vector<float>> data;
    VkDeviceSize total = 0;
    for (const auto& [name, t] : in_) {
        data.push_back(texels(f, name.substr(6), p.host_format(name)));
        total += data.back().size() * sizeof(float);
    }
    Staging& st = staging_[presenter_.frame_slot()];
    presenter_.ensure_buffer(st.buffer, st.memory, st.map, st.size, total,
                             VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    VkDeviceSize offset = 0;
    size_t i = 0;
    for (const auto& [name, t] : in_) {
        const std::vector<float>& d = data[i++];
        std::memcpy(static_cast<char*>(st.map) + offset, d.data(), d.size() * sizeof(float));
        image_barrier(cmd, t.image, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_NONE,
                      VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL);
        VkBufferImageCopy region{};
        region.bufferOffset = offset;
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageExtent = {t.width, t.height, 1};
        vkCmdCopyBufferToImage(cmd, st.buffer, t.image, VK_IMAGE_LAYOUT_GENERAL, 1, &region);
        image_barrier(cmd, t.image, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_READ_BIT,
                      VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_GENERAL);
        offset += d.size() * sizeof(float);
    }
}

// The copies' writes visible to the host once the frame's fence has been waited on.
static void host_read_barrier(VkCommandBuffer cmd) {
    memory_barrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

void RecordedFrames::ensure(Target& t, uint32_t w, uint32_t h, VkFormat format,
                            VkImageUsageFlags usage) {
    if (t.width == w && t.height == h && t.format == format && (t.usage & usage) == usage) return;
    // Only after a rebuild, which already waited for the device (the first frame has
    // nothing to destroy: no wait).
    if (t.image) presenter_.wait_idle();
    destroy(t);
    make(t, w, h, format, usage);
}

// One texel of each tap's image into this frame slot's buffer, after the graph (which left
// them in TRANSFER_SRC_OPTIMAL for the copy stage); read after this slot's next fence wait.
void RecordedFrames::record_probe_copies(VkCommandBuffer cmd, uint32_t slot,
                                         std::array<uint32_t, 2> pixel) {
    ProbeSlot& ps = probe_slots_[slot];
    const std::vector<ProbeTap>& taps = session_.probe_taps();
    if (taps.empty() || pixel[0] >= session_.width() || pixel[1] >= session_.height()) return;
    presenter_.ensure_buffer(ps.buffer.buffer, ps.buffer.memory, ps.buffer.map, ps.buffer.size,
                             16 * taps.size(), VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    ps.pixel = pixel;
    const ag::Pipeline& p = session_.pipeline();
    for (size_t i = 0; i < taps.size(); ++i) {
        ProbeSample sample;
        sample.tap = taps[i];
        sample.format = p.host_format(taps[i].output);
        ps.copied.push_back(sample);
        if (!probe_texel_bytes(sample.format)) continue; // shown as its format, no value
        const VkImage image = taps[i].output == session_.output_name()
                                  ? out_main_.image
                                  : probe_images_.at(taps[i].output).image;
        VkBufferImageCopy region{};
        region.bufferOffset = 16 * i;
        region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        region.imageOffset = {int32_t(pixel[0]), int32_t(pixel[1]), 0};
        region.imageExtent = {1, 1, 1};
        vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, ps.buffer.buffer,
                               1, &region);
    }
    host_read_barrier(cmd);
}

// The graph's output into this slot's buffer, after the graph (TRANSFER_SRC_OPTIMAL, all
// transfer stages: the blit reads it too).
void RecordedFrames::record_output_copy(VkCommandBuffer cmd, uint32_t slot) {
    OutputSlot& os = output_slots_[slot];
    os.format = out_main_.format;
    os.width = out_main_.width;
    os.height = out_main_.height;
    const uint32_t bytes = probe_texel_bytes(os.format);
    if (!bytes) return; // a format the probe cannot decode: no error view
    presenter_.ensure_buffer(os.buffer.buffer, os.buffer.memory, os.buffer.map, os.buffer.size,
                             VkDeviceSize(bytes) * os.width * os.height,
                             VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {os.width, os.height, 1};
    vkCmdCopyImageToBuffer(cmd, out_main_.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                           os.buffer.buffer, 1, &region);
    host_read_barrier(cmd);
    os.copied = true;
}

bool RecordedFrames::take_output(ag::Image& out) {
    if (!output_) return false;
    out = std::move(*output_);
    output_.reset();
    return true;
}

void RecordedFrames::show_image(std::vector<uint8_t> rgba, uint32_t width, uint32_t height) {
    shown_pending_ = std::move(rgba);
    shown_width_ = width;
    shown_height_ = height;
}

// The image shown instead of the frame, from this slot's staging buffer (free: its frame
// finished): after the earlier frames' blits read it, before this frame's blit.
void RecordedFrames::record_image_upload(VkCommandBuffer cmd) {
    Staging& st = shown_staging_[presenter_.frame_slot()];
    presenter_.ensure_buffer(st.buffer, st.memory, st.map, st.size, shown_pending_.size(),
                             VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
    std::memcpy(st.map, shown_pending_.data(), shown_pending_.size());
    const bool fresh = shown_.width != shown_width_ || shown_.height != shown_height_;
    ensure(shown_, shown_width_, shown_height_, VK_FORMAT_R8G8B8A8_UNORM,
           VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT);
    image_barrier(cmd, shown_.image, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_NONE,
                  VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                  fresh ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {shown_width_, shown_height_, 1};
    vkCmdCopyBufferToImage(cmd, st.buffer, shown_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                           &region);
    image_barrier(cmd, shown_.image, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                  VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_READ_BIT,
                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    shown_pending_.clear();
}

// The slot's frame has finished (its fence was waited on): decode what it copied.
void RecordedFrames::collect_probe(uint32_t slot) {
    OutputSlot& os = output_slots_[slot];
    if (os.copied) {
        os.copied = false;
        const uint32_t bytes = probe_texel_bytes(os.format);
        ag::Image img(os.width, os.height, 4);
        const auto* src = static_cast<const uint8_t*>(os.buffer.map);
        for (size_t i = 0; i < img.pixel_count(); ++i) {
            const std::array<float, 4> v = decode_texel(os.format, src + i * bytes);
            std::copy(v.begin(), v.end(), &img.data[i * 4]);
        }
        output_ = std::move(img);
    }
    ProbeSlot& ps = probe_slots_[slot];
    if (ps.copied.empty()) return;
    const auto* bytes = static_cast<const uint8_t*>(ps.buffer.map);
    for (size_t i = 0; i < ps.copied.size(); ++i)
        ps.copied[i].rgba = decode_texel(ps.copied[i].format, bytes + 16 * i);
    probe_samples_ = std::move(ps.copied);
    probe_pixel_ = ps.pixel;
    ps.copied.clear();
}

void RecordedFrames::collect_all_probes() {
    collect_probe(last_slot_);
    if (scopes_) scopes_->collect(last_slot_);
}

const ScopeCounts& RecordedFrames::scope_counts() const {
    static const ScopeCounts none;
    return scopes_ ? scopes_->latest() : none;
}

Blit RecordedFrames::record_one(VkCommandBuffer cmd, ag::Pipeline& p, Target& out,
                                const FrameValues& values) {
    const std::string& name = session_.output_name();
    const VkFormat format = p.host_format(name);
    const uint32_t w = session_.width(), h = session_.height();
    if (out.format != format) {
        VkFormatProperties fp;
        vkGetPhysicalDeviceFormatProperties(presenter_.physical_device(), format, &fp);
        if (!(fp.optimalTilingFeatures & VK_FORMAT_FEATURE_BLIT_SRC_BIT))
            ag::fail_runtime("afterglow-view: the graph's output format " + std::to_string(format) +
                             " cannot be blitted on this device");
    }
    // The copy to the swapchain reads it; the graph may write it by a copy too.
    ensure(out, w, h, format, p.host_requirements(name).usage | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
    std::map<std::string, ag::graph::HostImage> images = {{name, described(out)}};
    if (&p == &session_.pipeline())
        for (const ProbeTap& t : session_.probe_taps())
            if (t.output != name) {
                Target& pt = probe_images_[t.output];
                ensure(pt, w, h, p.host_format(t.output),
                       p.host_requirements(t.output).usage | VK_IMAGE_USAGE_TRANSFER_SRC_BIT);
                images[t.output] = described(pt);
            }
    const uint64_t n = session_.next_frame(p);
    // Frame n - 2 used the slot frame n takes; the presenter has waited for its fence.
    if (&p == &session_.pipeline() && n >= 2) {
        std::vector<ag::graph::PassTiming> t = p.frame_timings(n - 2);
        if (!t.empty()) session_.set_timings(std::move(t));
    }
    for (const auto& [slot, t] : in_)
        images[slot] = described(t);
    p.record(cmd, n, images, values.dt_s, values.shot_frame, session_.camera_pose());
    ++recorded_;
    return {out.image, w, h, 0, UINT32_MAX};
}

std::vector<Blit> RecordedFrames::record(VkCommandBuffer cmd, ag::Pipeline* main, ag::Pipeline* b,
                                         float divider, const FrameValues& values) {
    std::vector<Blit> blits;
    const uint32_t slot = presenter_.frame_slot();
    collect_probe(slot); // the frame this slot held has finished
    if (scopes_) scopes_->collect(slot);
    last_slot_ = slot;
    if (pending_) record_input_copies(cmd);
    if (main) blits.push_back(record_one(cmd, *main, out_main_, values));
    if (main == &session_.pipeline() && values.probe) record_probe_copies(cmd, slot, *values.probe);
    if (main == &session_.pipeline() && values.copy_output) record_output_copy(cmd, slot);
    if (main == &session_.pipeline() && values.scopes) {
        if (!scopes_) scopes_ = std::make_unique<Scopes>(presenter_);
        scopes_->record(cmd, slot, out_main_.image, out_main_.view, out_main_.width,
                        out_main_.height, values.scopes);
    }
    if (!shown_pending_.empty()) record_image_upload(cmd);
    // The error view's image in place of the graph's (same size: the graph's).
    if (main && values.show_image && shown_.image && !blits.empty() &&
        shown_.width == blits.front().width && shown_.height == blits.front().height)
        blits.front().image = shown_.image;
    if (b) {
        Blit left = record_one(cmd, *b, out_b_, values);
        if (main) {
            const uint32_t cut =
                uint32_t(std::clamp(divider, 0.0f, 1.0f) * float(presenter_.width()));
            left.x_end = cut;
            blits.front().x_begin = cut;
        }
        blits.push_back(left);
    }
    return blits;
}

} // namespace viewer
