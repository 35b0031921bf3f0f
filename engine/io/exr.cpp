#include "engine/io/exr.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/io/atomic_file.h"
#include "engine/io/exr_header.h"
#include "engine/io/exr_layers.h"
#include "engine/io/image_limits.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStandardAttributes.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace ag {

namespace {

constexpr int64_t kMaxSide = 16384;
constexpr int64_t kMaxPixels = int64_t(1) << 28;

// ---- reading ------------------------------------------------------------------------

// Repeats each sample of a subsampled channel over the pixels it covers. The samples were
// read straight into their own full-resolution positions (see read_exr's strides), and a
// sample is never overwritten, so any visiting order works.
void expand_subsampled(std::vector<float>& v, const Imath::Box2i& dw, int64_t w, int xs, int ys) {
    const auto floor_mod = [](int64_t a, int64_t m) { return ((a % m) + m) % m; };
    for (int64_t y = dw.min.y; y <= dw.max.y; ++y) {
        const int64_t sy = y - floor_mod(y, ys);
        for (int64_t x = dw.min.x; x <= dw.max.x; ++x) {
            const int64_t sx = x - floor_mod(x, xs);
            v[size_t((y - dw.min.y) * w + (x - dw.min.x))] =
                v[size_t((sy - dw.min.y) * w + (sx - dw.min.x))];
        }
    }
}

// `ov` given: only the channels map_exr_channels would read with those overrides are
// allocated and decoded (the others stay out of the frame and of the size claim).
ExrFrame read_exr_unchecked(const std::string& path, const ChannelOverrides* ov) {
    // InputFile opens part 0 of a multi-part file, which is what we want: the engine takes
    // one frame, and renderers put the beauty pass first.
    Imf::InputFile file(path.c_str());
    const Imf::Header& hdr = file.header();
    const Imath::Box2i dw = hdr.dataWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1;
    const int64_t h = int64_t(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0) fail_input(path + ": the data window is empty");
    if (w > kMaxSide || h > kMaxSide || w * h > kMaxPixels)
        fail_input(path + ": image size " + std::to_string(w) + "x" + std::to_string(h) +
                   " is beyond the limit of " + std::to_string(kMaxSide) + " per side");
    // A file whose chunk table has holes is truncated or damaged; refuse it rather than
    // hand back the fill value where pixels are missing.
    if (!file.isComplete()) fail_input(path + ": the file is incomplete (truncated?)");
    std::optional<std::set<std::string>> wanted;
    if (ov) {
        std::vector<std::string> names;
        for (auto it = hdr.channels().begin(); it != hdr.channels().end(); ++it)
            names.push_back(it.name());
        wanted = exr_channels_mapped(names, path, *ov);
        // Motion vectors (exr_layers.h) are read beside the scene mapping's channels.
        if (const auto m = find_motion_channels(names, ov->motion)) wanted->insert({m->x, m->y});
    }
    const auto read = [&](const char* name) { return !wanted || wanted->count(name) != 0; };
    // Before any pixel buffer exists: the header's claim against the stated limit and the
    // file's size (image_limits.h); every channel read counts.
    {
        uint64_t n = 0;
        for (auto it = hdr.channels().begin(); it != hdr.channels().end(); ++it)
            n += read(it.name()) ? 1 : 0;
        std::error_code ec;
        const uintmax_t file_bytes = std::filesystem::file_size(path, ec);
        check_claimed_size(path, "the header", uint64_t(w), uint64_t(h), n,
                           ec ? 0 : uint64_t(file_bytes));
    }

    ExrFrame f;
    f.width = uint32_t(w);
    f.height = uint32_t(h);
    Imf::FrameBuffer fb;
    struct Subsampled {
        std::vector<float>* data;
        int xs, ys;
    };
    std::vector<Subsampled> subsampled;
    for (auto it = hdr.channels().begin(); it != hdr.channels().end(); ++it) {
        if (!read(it.name())) continue;
        const Imf::Channel& c = it.channel();
        if (c.type != Imf::HALF && c.type != Imf::FLOAT && c.type != Imf::UINT)
            fail_input(path + ": channel " + config::echo(it.name()) +
                       " has an unknown pixel type");
        if (c.xSampling < 1 || c.ySampling < 1)
            fail_input(path + ": channel " + config::echo(it.name()) +
                       " has an invalid sampling rate");
        std::vector<float>& buf = f.channels[it.name()];
        buf.assign(size_t(w * h), 0.0f);
        // Strides scaled by the sampling put sample (x, y) at its own full-resolution index,
        // so subsampled channels need no second buffer.
        fb.insert(it.name(),
                  Imf::Slice::Make(Imf::FLOAT, buf.data(), dw, sizeof(float) * size_t(c.xSampling),
                                   sizeof(float) * size_t(w) * size_t(c.ySampling), c.xSampling,
                                   c.ySampling, 0.0));
        if (c.xSampling != 1 || c.ySampling != 1)
            subsampled.push_back({&buf, c.xSampling, c.ySampling});
        f.channel_names.push_back(it.name());
    }
    if (f.channel_names.empty()) fail_input(path + ": the file has no channels");
    file.setFrameBuffer(fb);
    // Throws on missing or undecodable chunks (e.g. a truncated file), never returns them
    // silently.
    file.readPixels(dw.min.y, dw.max.y);
    for (const Subsampled& s : subsampled)
        expand_subsampled(*s.data, dw, w, s.xs, s.ys);
    return f;
}

// OpenEXR's messages repeat the path; keep what they say after it, under our own wording.
std::string describe_read_error(const std::string& path, const std::string& what) {
    const std::pair<std::string, const char*> known[] = {
        {"Error reading pixel data from image file \"" + path + "\". ",
         "truncated or damaged pixel data: "},
        {"Cannot read image file \"" + path + "\". ", "not a readable EXR: "},
    };
    for (const auto& [prefix, wording] : known)
        if (what.rfind(prefix, 0) == 0) return wording + what.substr(prefix.size());
    return "cannot read EXR: " + what;
}

// ---- writing ------------------------------------------------------------------------

// Collects the encoded file in memory, so the bytes reach the disk through the checked,
// atomic writer (OpenEXR's own file stream cannot report a failed final flush).
class MemoryOStream : public Imf::OStream {
  public:
    MemoryOStream() : Imf::OStream("memory") {}
    void write(const char c[], int n) override {
        if (n < 0) throw std::invalid_argument("negative write size");
        if (pos_ + size_t(n) > bytes_.size()) bytes_.resize(pos_ + size_t(n));
        std::memcpy(bytes_.data() + pos_, c, size_t(n));
        pos_ += size_t(n);
    }
    uint64_t tellp() override { return pos_; }
    void seekp(uint64_t pos) override { pos_ = size_t(pos); }
    const std::vector<char>& bytes() const { return bytes_; }

  private:
    std::vector<char> bytes_;
    size_t pos_ = 0;
};

// ---- channel mapping ----------------------------------------------------------------

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
    std::string s;
    for (size_t i = 0; i < v.size(); ++i)
        s += (i ? sep : "") + v[i];
    return s;
}

std::string available(const ExrFrame& f) {
    std::vector<std::string> names;
    for (const auto& [name, data] : f.channels)
        names.push_back(config::echo(name, 60)); // names come from the file
    return names.empty() ? std::string("(none)") : config::echo(join(names), 2000);
}

bool ends_with(std::string_view s, std::string_view suffix) {
    return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// One way of naming channels. Colour decides whether it fits; depth and normals are
// taken from it when present.
struct Scheme {
    std::string description;
    std::vector<std::string> color; // R, G, B and, when the file has it, A
    std::vector<std::string> depth_candidates;
    std::vector<std::array<std::string, 3>> normal_candidates;
    bool normals_world_space = false;
};

const std::vector<std::array<std::string, 3>>& generic_normals() {
    static const std::vector<std::array<std::string, 3>> n = {
        {"N.X", "N.Y", "N.Z"},
        {"N.x", "N.y", "N.z"},
        {"normal.X", "normal.Y", "normal.Z"},
        {"normal.x", "normal.y", "normal.z"},
        {"Normal.X", "Normal.Y", "Normal.Z"},
        {"normals.X", "normals.Y", "normals.Z"},
    };
    return n;
}

std::optional<Scheme> detect_scheme(const ExrFrame& f) {
    const auto has = [&](const std::string& n) { return f.channels.count(n) != 0; };
    const auto rgb_a = [&](std::vector<std::string> rgb, const std::string& a) {
        if (has(a)) rgb.push_back(a);
        return rgb;
    };

    if (has("R") && has("G") && has("B"))
        return Scheme{"plain", rgb_a({"R", "G", "B"}, "A"), {"Z", "depth.Z"}, generic_normals()};

    // Blender multilayer: layer names may contain dots, so split at the known suffix.
    std::vector<std::string> layers;
    for (const auto& [name, data] : f.channels) {
        if (!ends_with(name, ".Combined.R")) continue;
        const std::string layer = name.substr(0, name.size() - std::strlen(".Combined.R"));
        if (has(layer + ".Combined.G") && has(layer + ".Combined.B")) layers.push_back(layer);
    }
    if (!layers.empty()) {
        const std::string& l = layers.front();
        std::string d = "Blender multilayer, layer '" + l + "'";
        if (layers.size() > 1)
            d += ", the first of " + std::to_string(layers.size()) + ": " + join(layers);
        return Scheme{
            d,
            rgb_a({l + ".Combined.R", l + ".Combined.G", l + ".Combined.B"}, l + ".Combined.A"),
            {l + ".Depth.Z"},
            {{l + ".Normal.X", l + ".Normal.Y", l + ".Normal.Z"}},
            true};
    }

    if (has("rgba.red") && has("rgba.green") && has("rgba.blue"))
        return Scheme{"Nuke",
                      rgb_a({"rgba.red", "rgba.green", "rgba.blue"}, "rgba.alpha"),
                      {"depth.Z", "Z"},
                      generic_normals()};

    if (has("Y")) return Scheme{"grey Y", rgb_a({"Y", "Y", "Y"}, "A"), {"Z", "depth.Z"}, {}};
    return std::nullopt;
}

} // namespace

namespace {

ExrFrame read_exr_checked(const std::string& path, const ChannelOverrides* ov) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail_input(path + ": file not found");
    if (!std::filesystem::is_regular_file(path, ec)) fail_input(path + ": not a regular file");
    const uintmax_t file_bytes = std::filesystem::file_size(path, ec);
    if (!ec) check_exr_header_sizes(path, uint64_t(file_bytes));
    // OpenEXR checks these limits while parsing the header, before it sizes any table from
    // it; a corrupt header can otherwise claim billions of lines. Process-wide, and matching
    // the limit read_exr enforces anyway.
    static std::once_flag limits_set;
    std::call_once(limits_set, [] {
        Imf::Header::setMaxImageSize(int(kMaxSide), int(kMaxSide));
        Imf::Header::setMaxTileSize(int(kMaxSide), int(kMaxSide));
    });
    try {
        return read_exr_unchecked(path, ov);
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) { // Iex::BaseExc, std::bad_alloc, ...
        fail_input(path + ": " + describe_read_error(path, e.what()));
    } catch (...) {
        fail_input(path + ": cannot read EXR: unknown error");
    }
}

} // namespace

ExrFrame read_exr(const std::string& path) {
    return read_exr_checked(path, nullptr);
}

ExrFrame read_exr(const std::string& path, const ChannelOverrides& ov) {
    return read_exr_checked(path, &ov);
}

namespace {

// map_exr_channels, recording in `used` (when given) the name of every channel it reads.
// The channels of each slot: named by the overrides, else found by the detected scheme.
struct ChannelChoice {
    std::vector<std::string> color, normal;
    std::string depth;                   // empty: no depth
    bool world = false;                  // the normals are world space (Blender's Normal pass)
    std::vector<std::string> overridden; // the slots --channels named
};

ChannelChoice choose_channels(const ExrFrame& f, const ChannelOverrides& ov,
                              const std::optional<Scheme>& scheme) {
    const auto has = [&](const std::string& name) { return f.channels.count(name) != 0; };
    ChannelChoice c{ov.color, ov.normal, ov.depth};
    if (c.color.empty())
        c.color = scheme->color;
    else
        c.overridden.push_back("color");

    if (!c.depth.empty())
        c.overridden.push_back("depth");
    else if (scheme)
        for (const std::string& name : scheme->depth_candidates)
            if (has(name)) {
                c.depth = name;
                break;
            }

    if (!c.normal.empty()) {
        c.overridden.push_back("normal");
        // Blender's Normal pass is world space wherever the user points at it.
        c.world = ends_with(c.normal[0], ".Normal.X") && ends_with(c.normal[1], ".Normal.Y") &&
                  ends_with(c.normal[2], ".Normal.Z");
    } else if (scheme) {
        for (const auto& names : scheme->normal_candidates)
            if (has(names[0]) && has(names[1]) && has(names[2])) {
                c.normal.assign(names.begin(), names.end());
                c.world = scheme->normals_world_space;
                break;
            }
    }
    return c;
}

SceneFrame map_channels(const ExrFrame& f, const std::string& path, const ChannelOverrides& ov,
                        std::set<std::string>* used) {
    if (f.width == 0 || f.height == 0) fail_input(path + ": the image is empty");
    if (!ov.color.empty() && ov.color.size() != 3 && ov.color.size() != 4)
        fail_config("--channels: colour takes 3 or 4 channel names, got " +
                    std::to_string(ov.color.size()));
    if (!ov.normal.empty() && ov.normal.size() != 3)
        fail_config("--channels: normal takes 3 channel names, got " +
                    std::to_string(ov.normal.size()));

    const size_t n = size_t(f.width) * f.height;
    const auto channel = [&](const std::string& name) -> const std::vector<float>& {
        if (used) used->insert(name);
        const auto it = f.channels.find(name);
        if (it == f.channels.end())
            fail_input(path + ": channel '" + config::echo(name) +
                       "' (named with --channels) is not in the " +
                       "file; channels are: " + available(f));
        if (it->second.size() != n)
            fail_input(path + ": channel '" + config::echo(name) + "' holds " +
                       std::to_string(it->second.size()) + " values, expected " +
                       std::to_string(n));
        return it->second;
    };

    const std::optional<Scheme> scheme = detect_scheme(f);
    if (ov.color.empty() && !scheme)
        fail_input(path + ": no colour channels found; channels are: " + available(f) +
                   "; name them with --channels");

    const ChannelChoice chosen = choose_channels(f, ov, scheme);
    const std::vector<std::string>& color_names = chosen.color;
    const std::string& depth_name = chosen.depth;
    const std::vector<std::string>& normal_names = chosen.normal;
    const bool world = chosen.world;
    const std::vector<std::string>& overridden = chosen.overridden;

    SceneFrame s;
    s.color = Image(f.width, f.height, 4);
    const std::vector<float>* src[4] = {
        &channel(color_names[0]), &channel(color_names[1]), &channel(color_names[2]),
        color_names.size() == 4 ? &channel(color_names[3]) : nullptr};
    for (size_t i = 0; i < n; ++i)
        for (size_t c = 0; c < 4; ++c)
            s.color.data[i * 4 + c] = src[c] ? (*src[c])[i] : 1.0f;
    s.mapping = "color=" + join(color_names, ",") + (color_names.size() == 3 ? " (alpha=1)" : "");

    if (!depth_name.empty()) {
        s.depth = Image(f.width, f.height, 1);
        s.depth->data = channel(depth_name);
        s.mapping += " depth=" + depth_name;
    }
    if (!normal_names.empty()) {
        s.normal = Image(f.width, f.height, 4, 0.0f);
        for (size_t c = 0; c < 3; ++c) {
            const std::vector<float>& v = channel(normal_names[c]);
            for (size_t i = 0; i < n; ++i)
                s.normal->data[i * 4 + c] = v[i];
        }
        s.normals_world_space = world;
        s.mapping += " normal=" + join(normal_names, ",") + (world ? " (world space)" : "");
    }

    // Name the scheme only if some slot in use came from it.
    const bool scheme_used =
        ov.color.empty() || (ov.depth.empty() && s.depth) || (ov.normal.empty() && s.normal);
    std::string source = scheme_used ? scheme->description : "";
    if (!overridden.empty())
        source += (source.empty() ? "" : "; ") + std::string("--channels for ") + join(overridden);
    s.mapping += " (" + source + ")";
    // Printed on success: channel and layer names come from the file (an ESC in a layer
    // name reached the terminal raw).
    s.mapping = config::echo(s.mapping, 2000);
    return s;
}

} // namespace

SceneFrame map_exr_channels(const ExrFrame& f, const std::string& path,
                            const ChannelOverrides& ov) {
    return map_channels(f, path, ov, nullptr);
}

std::set<std::string> exr_channels_mapped(const std::vector<std::string>& names,
                                          const std::string& path, const ChannelOverrides& ov) {
    // The mapping decides from names alone: run it on a 1x1 frame of those names.
    ExrFrame probe;
    probe.width = probe.height = 1;
    probe.channel_names = names;
    for (const std::string& n : names)
        probe.channels[n] = {0.0f};
    std::set<std::string> used;
    map_channels(probe, path, ov, &used);
    return used;
}

void write_exr_channels(const std::string& path, uint32_t w, uint32_t h,
                        const std::map<std::string, std::vector<float>>& channels, bool use_half,
                        const ColourEncoding* colour) {
    if (w == 0 || h == 0) fail_runtime(path + ": cannot write an empty image as EXR");
    if (w > uint32_t(INT32_MAX) || h > uint32_t(INT32_MAX))
        fail_runtime(path + ": image too large for EXR output");
    if (channels.empty()) fail_runtime(path + ": cannot write an EXR without channels");
    const size_t n = size_t(w) * h;
    for (const auto& [name, data] : channels)
        if (data.size() != n)
            fail_runtime(path + ": channel '" + name + "' holds " + std::to_string(data.size()) +
                         " values, expected " + std::to_string(n));

    MemoryOStream stream;
    try {
        Imf::Header hdr{int(w), int(h)};
        hdr.compression() = Imf::ZIP_COMPRESSION;
        if (colour) {
            const Chromaticities c = chromaticities(colour->primaries);
            auto xy = [&](int i) { return Imath::V2f(float(c.xy[i][0]), float(c.xy[i][1])); };
            Imf::addChromaticities(hdr, Imf::Chromaticities(xy(0), xy(1), xy(2), xy(3)));
            if (colour->transfer == Transfer::Linear && colour->white_nits > 0)
                Imf::addWhiteLuminance(hdr, float(colour->white_nits));
        }
        Imf::FrameBuffer fb;
        std::vector<std::vector<Imath::half>> halves;
        halves.reserve(channels.size());
        for (const auto& [name, data] : channels) {
            hdr.channels().insert(name, Imf::Channel(use_half ? Imf::HALF : Imf::FLOAT));
            if (use_half) {
                // Out-of-range values become infinity: half's largest finite value is 65504.
                halves.emplace_back(data.begin(), data.end());
                fb.insert(name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves.back().data()),
                                           sizeof(Imath::half), sizeof(Imath::half) * w));
            } else {
                // OpenEXR's Slice is not const-correct; OutputFile only reads from it.
                fb.insert(name, Imf::Slice(Imf::FLOAT,
                                           reinterpret_cast<char*>(const_cast<float*>(data.data())),
                                           sizeof(float), sizeof(float) * w));
            }
        }
        // The OutputFile writes its chunk table when destroyed, so it must be gone before
        // the bytes are used.
        Imf::OutputFile out(stream, hdr);
        out.setFrameBuffer(fb);
        out.writePixels(int(h));
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        fail_runtime(path + ": cannot write EXR: " + e.what());
    }
    write_file_atomic(path, stream.bytes().data(), stream.bytes().size());
}

void write_exr(const std::string& path, const Image& img, bool use_half,
               const ColourEncoding* colour) {
    static const std::vector<std::string> names[5] = {
        {}, {"Y"}, {}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    if (img.channels > 4 || names[img.channels].empty())
        fail_runtime(path + ": an EXR image needs 1, 3 or 4 channels, the image has " +
                     std::to_string(img.channels));
    if (img.data.size() != img.pixel_count() * img.channels)
        fail_runtime(path + ": image data size does not match its dimensions");
    std::map<std::string, std::vector<float>> channels;
    for (uint32_t c = 0; c < img.channels; ++c) {
        std::vector<float>& v = channels[names[img.channels][c]];
        v.resize(img.pixel_count());
        for (size_t i = 0; i < v.size(); ++i)
            v[i] = img.data[i * img.channels + c];
    }
    write_exr_channels(path, img.width, img.height, channels, use_half, colour);
}

} // namespace ag
