// File I/O: EXR read/write and channel mapping, PNG, atomic output, the procedural frame.
#include "engine/base/error.h"
#include "engine/io/atomic_file.h"
#include "engine/io/exr.h"
#include "engine/io/png.h"
#include "engine/scene/test_frame.h"
#include "support/input_error.h"
#include "support/scratch_dir.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

class IoFiles : public ag::test::ScratchDir {};
using ag::test::error_of;

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

std::vector<char> read_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::vector<char>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

ag::Image random_image(uint32_t w, uint32_t h, uint32_t c, unsigned seed, float lo, float hi) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> dist(lo, hi);
    ag::Image img(w, h, c);
    for (float& v : img.data)
        v = dist(rng);
    return img;
}

// A small frame of named constant-ish channels: value = base + pixel index.
std::map<std::string, std::vector<float>> ramp_channels(const std::vector<std::string>& names,
                                                        size_t n) {
    std::map<std::string, std::vector<float>> ch;
    float base = 0.0f;
    for (const auto& name : names) {
        base += 1.0f;
        auto& v = ch[name];
        for (size_t i = 0; i < n; ++i)
            v.push_back(base + float(i) / 100.0f);
    }
    return ch;
}

ag::ExrFrame frame_of(uint32_t w, uint32_t h,
                      const std::map<std::string, std::vector<float>>& channels) {
    ag::ExrFrame f;
    f.width = w;
    f.height = h;
    f.channels = channels;
    for (const auto& [name, v] : channels)
        f.channel_names.push_back(name);
    return f;
}

// ---- EXR round trips ------------------------------------------------------------------

TEST_F(IoFiles, ExrFloatRoundTripIsExact) {
    const std::vector<std::string> expected_names[5] = {
        {}, {"Y"}, {}, {"B", "G", "R"}, {"A", "B", "G", "R"}};
    for (auto [w, h] : {std::pair{1u, 1u}, std::pair{3u, 7u}, std::pair{7u, 3u}}) {
        for (uint32_t c : {1u, 3u, 4u}) {
            SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c));
            const ag::Image img = random_image(w, h, c, w * 100 + c, -1000.0f, 1000.0f);
            const std::string path = file("float.exr");
            ag::write_exr(path, img, /*half=*/false);
            const ag::ExrFrame f = ag::read_exr(path);
            ASSERT_EQ(f.width, w);
            ASSERT_EQ(f.height, h);
            ASSERT_EQ(f.channel_names, expected_names[c]);
            const char* order[4] = {"R", "G", "B", "A"};
            for (uint32_t ch = 0; ch < c; ++ch) {
                const auto& v = f.channels.at(c == 1 ? "Y" : order[ch]);
                ASSERT_EQ(v.size(), size_t(w) * h);
                for (size_t i = 0; i < v.size(); ++i)
                    ASSERT_EQ(v[i], img.data[i * c + ch]);
            }
        }
    }
}

TEST_F(IoFiles, ExrHalfRoundTripIsWithinHalfPrecision) {
    for (auto [w, h] : {std::pair{1u, 1u}, std::pair{3u, 7u}}) {
        // Normal half range only: below 2^-14 half is subnormal and relative error grows.
        ag::Image img = random_image(w, h, 4, w + 7, 0.001f, 60000.0f);
        img.data[0] = 0.0f;
        if (img.data.size() > 1) img.data[1] = -3.14159f;
        const std::string path = file("half.exr");
        ag::write_exr(path, img); // half by default
        const ag::ExrFrame f = ag::read_exr(path);
        ASSERT_EQ(f.width, w);
        ASSERT_EQ(f.height, h);
        const char* order[4] = {"R", "G", "B", "A"};
        for (uint32_t ch = 0; ch < 4; ++ch) {
            const auto& v = f.channels.at(order[ch]);
            for (size_t i = 0; i < v.size(); ++i) {
                const float want = img.data[i * 4 + ch];
                ASSERT_LE(std::fabs(v[i] - want), std::ldexp(std::fabs(want), -11))
                    << "channel " << order[ch] << " pixel " << i;
            }
        }
    }
}

TEST_F(IoFiles, ExrDataWindowIsHonoured) {
    // Pixel (0,0) of the frame is the data window's top-left, wherever that lies.
    const std::string path = file("window.exr");
    Imf::Header hdr(64, 64);
    hdr.dataWindow() = Imath::Box2i({-2, 10}, {0, 13}); // 3 x 4
    hdr.channels().insert("R", Imf::Channel(Imf::FLOAT));
    std::vector<float> px(12);
    for (size_t i = 0; i < px.size(); ++i)
        px[i] = float(i);
    {
        Imf::OutputFile out(path.c_str(), hdr);
        Imf::FrameBuffer fb;
        fb.insert("R", Imf::Slice::Make(Imf::FLOAT, px.data(), hdr.dataWindow()));
        out.setFrameBuffer(fb);
        out.writePixels(4);
    }
    const ag::ExrFrame f = ag::read_exr(path);
    EXPECT_EQ(f.width, 3u);
    EXPECT_EQ(f.height, 4u);
    EXPECT_EQ(f.channels.at("R"), px);
}

TEST_F(IoFiles, ExrUintAndSubsampledChannelsBecomeFullResolutionFloat) {
    const std::string path = file("sub.exr");
    Imf::Header hdr(8, 8);
    hdr.dataWindow() = Imath::Box2i({2, 4}, {5, 7}); // 4 x 4, origin divisible by 2
    hdr.channels().insert("id", Imf::Channel(Imf::UINT));
    hdr.channels().insert("c", Imf::Channel(Imf::FLOAT, 2, 2));
    std::vector<unsigned> ids(16);
    for (size_t i = 0; i < ids.size(); ++i)
        ids[i] = unsigned(i * 1000);
    const std::vector<float> sub = {1.0f, 2.0f, 3.0f, 4.0f}; // 2 x 2 samples
    {
        Imf::OutputFile out(path.c_str(), hdr);
        Imf::FrameBuffer fb;
        fb.insert("id", Imf::Slice::Make(Imf::UINT, ids.data(), hdr.dataWindow()));
        fb.insert("c", Imf::Slice::Make(Imf::FLOAT, sub.data(), hdr.dataWindow(), 0, 0, 2, 2));
        out.setFrameBuffer(fb);
        out.writePixels(4);
    }
    const ag::ExrFrame f = ag::read_exr(path);
    ASSERT_EQ(f.width, 4u);
    ASSERT_EQ(f.height, 4u);
    for (size_t i = 0; i < ids.size(); ++i)
        EXPECT_EQ(f.channels.at("id")[i], float(ids[i]));
    const std::vector<float> expanded = {1, 1, 2, 2, 1, 1, 2, 2, 3, 3, 4, 4, 3, 3, 4, 4};
    EXPECT_EQ(f.channels.at("c"), expanded);
}

TEST_F(IoFiles, ExrMultiPartReadsPartZero) {
    const std::string path = file("multi.exr");
    std::vector<Imf::Header> headers(2, Imf::Header(2, 2));
    std::vector<float> values[2] = {std::vector<float>(4, 1.5f), std::vector<float>(4, 7.0f)};
    for (int p = 0; p < 2; ++p) {
        headers[size_t(p)].setName(p == 0 ? "beauty" : "extra");
        headers[size_t(p)].setType(Imf::SCANLINEIMAGE);
        headers[size_t(p)].channels().insert("Y", Imf::Channel(Imf::FLOAT));
    }
    {
        Imf::MultiPartOutputFile out(path.c_str(), headers.data(), 2);
        for (int p = 0; p < 2; ++p) {
            Imf::OutputPart part(out, p);
            Imf::FrameBuffer fb;
            fb.insert("Y", Imf::Slice::Make(Imf::FLOAT, values[p].data(),
                                            headers[size_t(p)].dataWindow()));
            part.setFrameBuffer(fb);
            part.writePixels(2);
        }
    }
    const ag::ExrFrame f = ag::read_exr(path);
    EXPECT_EQ(f.channels.at("Y"), values[0]);
}

// ---- channel mapping ----------------------------------------------------------------

TEST_F(IoFiles, MapsPlainRgbaAndZ) {
    const std::string path = file("plain.exr");
    ag::write_exr_channels(path, 3, 2, ramp_channels({"R", "G", "B", "A", "Z"}, 6), false);
    const ag::SceneFrame s = ag::map_exr_channels(ag::read_exr(path), path);
    EXPECT_EQ(s.mapping, "color=R,G,B,A depth=Z (plain)");
    ASSERT_EQ(s.color.channels, 4u);
    ASSERT_EQ(s.color.width, 3u);
    ASSERT_EQ(s.color.height, 2u);
    // Bases: R=1 G=2 B=3 A=4 Z=5, plus pixel index / 100.
    EXPECT_FLOAT_EQ(s.color.at(1, 1)[0], 1.04f);
    EXPECT_FLOAT_EQ(s.color.at(1, 1)[1], 2.04f);
    EXPECT_FLOAT_EQ(s.color.at(1, 1)[2], 3.04f);
    EXPECT_FLOAT_EQ(s.color.at(1, 1)[3], 4.04f);
    ASSERT_TRUE(s.depth.has_value());
    EXPECT_EQ(s.depth->channels, 1u);
    EXPECT_FLOAT_EQ(s.depth->at(2, 0)[0], 5.02f);
    EXPECT_FALSE(s.normal.has_value());
}

TEST_F(IoFiles, MapsPlainRgbWithoutAlphaAndWithNormals) {
    const ag::ExrFrame f = frame_of(2, 2, ramp_channels({"R", "G", "B", "N.X", "N.Y", "N.Z"}, 4));
    const ag::SceneFrame s = ag::map_exr_channels(f, "x.exr");
    for (size_t i = 0; i < 4; ++i)
        EXPECT_EQ(s.color.data[i * 4 + 3], 1.0f);
    EXPECT_FALSE(s.depth.has_value());
    ASSERT_TRUE(s.normal.has_value());
    EXPECT_EQ(s.normal->channels, 4u);
    EXPECT_FALSE(s.normals_world_space);
    EXPECT_EQ(s.normal->at(1, 0)[0], f.channels.at("N.X")[1]);
    EXPECT_EQ(s.normal->at(1, 0)[2], f.channels.at("N.Z")[1]);
    EXPECT_EQ(s.normal->at(1, 0)[3], 0.0f);
    EXPECT_TRUE(contains(s.mapping, "(alpha=1)")) << s.mapping;
    EXPECT_TRUE(contains(s.mapping, "normal=N.X,N.Y,N.Z")) << s.mapping;
}

TEST_F(IoFiles, MapsBlenderMultilayer) {
    const std::string path = file("blender.exr");
    auto ch = ramp_channels({"ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B",
                             "ViewLayer.Combined.A", "ViewLayer.Normal.X", "ViewLayer.Normal.Y",
                             "ViewLayer.Normal.Z"},
                            6);
    ch["ViewLayer.Depth.Z"] = {1.5f, 2.5f, 1e10f, 1e10f, 3.0f, 4.0f}; // 1e10 = sky
    ag::write_exr_channels(path, 2, 3, ch, /*half=*/false);           // half cannot hold 1e10
    const ag::SceneFrame s = ag::map_exr_channels(ag::read_exr(path), path);
    EXPECT_TRUE(contains(s.mapping, "Blender")) << s.mapping;
    EXPECT_TRUE(contains(s.mapping, "'ViewLayer'")) << s.mapping;
    EXPECT_TRUE(contains(s.mapping, "depth=ViewLayer.Depth.Z")) << s.mapping;
    EXPECT_EQ(s.color.at(1, 2)[0], ch["ViewLayer.Combined.R"][5]);
    EXPECT_EQ(s.color.at(1, 2)[3], ch["ViewLayer.Combined.A"][5]);
    ASSERT_TRUE(s.depth.has_value());
    EXPECT_EQ(s.depth->data, ch["ViewLayer.Depth.Z"]);
    EXPECT_EQ(s.depth->at(0, 1)[0], 1e10f);
    ASSERT_TRUE(s.normal.has_value());
    EXPECT_TRUE(s.normals_world_space);
    EXPECT_EQ(s.normal->at(0, 2)[1], ch["ViewLayer.Normal.Y"][4]);
}

TEST_F(IoFiles, BlenderUsesTheFirstLayerAndSaysSo) {
    const ag::ExrFrame f = frame_of(
        1, 1,
        ramp_channels({"View Layer.Combined.R", "View Layer.Combined.G", "View Layer.Combined.B",
                       "Another.Combined.R", "Another.Combined.G", "Another.Combined.B"},
                      1));
    const ag::SceneFrame s = ag::map_exr_channels(f, "x.exr");
    EXPECT_TRUE(contains(s.mapping, "color=Another.Combined.R")) << s.mapping;
    EXPECT_TRUE(contains(s.mapping, "first of 2")) << s.mapping;
    EXPECT_TRUE(contains(s.mapping, "View Layer")) << s.mapping;
    EXPECT_EQ(s.color.data[3], 1.0f);
    EXPECT_FALSE(s.depth.has_value());
}

TEST_F(IoFiles, MapsNukeDepth) {
    // Nuke writes its rgba layer either as R,G,B,A or as rgba.red/...; depth is depth.Z.
    const ag::SceneFrame plain = ag::map_exr_channels(
        frame_of(2, 1, ramp_channels({"R", "G", "B", "A", "depth.Z"}, 2)), "nuke1.exr");
    ASSERT_TRUE(plain.depth.has_value());
    EXPECT_TRUE(contains(plain.mapping, "depth=depth.Z")) << plain.mapping;

    const auto ch =
        ramp_channels({"rgba.red", "rgba.green", "rgba.blue", "rgba.alpha", "depth.Z"}, 2);
    const ag::SceneFrame s = ag::map_exr_channels(frame_of(2, 1, ch), "nuke2.exr");
    EXPECT_EQ(s.mapping, "color=rgba.red,rgba.green,rgba.blue,rgba.alpha depth=depth.Z (Nuke)");
    EXPECT_EQ(s.color.at(1, 0)[1], ch.at("rgba.green")[1]);
    EXPECT_EQ(s.depth->at(1, 0)[0], ch.at("depth.Z")[1]);
}

TEST_F(IoFiles, MapsSingleYAsGrey) {
    const std::string path = file("grey.exr");
    ag::write_exr(path, ag::Image(2, 2, 1, 0.25f), false);
    const ag::SceneFrame s = ag::map_exr_channels(ag::read_exr(path), path);
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(s.color.data[i * 4 + 0], 0.25f);
        EXPECT_EQ(s.color.data[i * 4 + 1], 0.25f);
        EXPECT_EQ(s.color.data[i * 4 + 2], 0.25f);
        EXPECT_EQ(s.color.data[i * 4 + 3], 1.0f);
    }
    EXPECT_TRUE(contains(s.mapping, "grey")) << s.mapping;
}

TEST_F(IoFiles, OverridesWinOverDetectedMappings) {
    const auto ch =
        ramp_channels({"R", "G", "B", "Z", "diffuse.r", "diffuse.g", "diffuse.b", "dist"}, 2);
    ag::ChannelOverrides ov;
    ov.color = {"diffuse.r", "diffuse.g", "diffuse.b"};
    ov.depth = "dist";
    const ag::SceneFrame s = ag::map_exr_channels(frame_of(2, 1, ch), "o.exr", ov);
    EXPECT_EQ(s.color.at(1, 0)[0], ch.at("diffuse.r")[1]);
    EXPECT_EQ(s.color.at(1, 0)[2], ch.at("diffuse.b")[1]);
    EXPECT_EQ(s.color.at(1, 0)[3], 1.0f);
    EXPECT_EQ(s.depth->data, ch.at("dist"));
    EXPECT_TRUE(contains(s.mapping, "--channels for color, depth")) << s.mapping;

    // Only depth overridden: colour still comes from the detected plain mapping.
    ag::ChannelOverrides depth_only;
    depth_only.depth = "dist";
    const ag::SceneFrame d = ag::map_exr_channels(frame_of(2, 1, ch), "o.exr", depth_only);
    EXPECT_EQ(d.color.at(0, 0)[0], ch.at("R")[0]);
    EXPECT_EQ(d.depth->data, ch.at("dist"));
    EXPECT_TRUE(contains(d.mapping, "plain; --channels for depth")) << d.mapping;
}

TEST_F(IoFiles, OverrideNamingAMissingChannelIsAnInputError) {
    const std::string path = file("override.exr");
    ag::write_exr_channels(path, 1, 1, ramp_channels({"R", "G", "B"}, 1), true);
    const ag::ExrFrame f = ag::read_exr(path);
    ag::ChannelOverrides ov;
    ov.color = {"R", "G", "Blue"};
    const std::string msg =
        error_of([&] { ag::map_exr_channels(f, path, ov); }, ag::ErrorKind::InputData);
    EXPECT_TRUE(contains(msg, path)) << msg;
    EXPECT_TRUE(contains(msg, "'Blue'")) << msg;
    EXPECT_TRUE(contains(msg, "B, G, R")) << msg; // the channels the file does have

    ag::ChannelOverrides depth;
    depth.depth = "Z";
    EXPECT_TRUE(contains(
        error_of([&] { ag::map_exr_channels(f, path, depth); }, ag::ErrorKind::InputData), "'Z'"));

    ag::ChannelOverrides two;
    two.color = {"R", "G"};
    error_of([&] { ag::map_exr_channels(f, path, two); }, ag::ErrorKind::Config);
}

TEST_F(IoFiles, NoColourChannelsIsAnInputErrorListingChannels) {
    const ag::ExrFrame f = frame_of(1, 1, ramp_channels({"foo", "bar.Z"}, 1));
    const std::string msg =
        error_of([&] { ag::map_exr_channels(f, "odd.exr"); }, ag::ErrorKind::InputData);
    EXPECT_TRUE(contains(msg, "odd.exr: no colour channels found")) << msg;
    EXPECT_TRUE(contains(msg, "bar.Z, foo")) << msg;
    EXPECT_TRUE(contains(msg, "--channels")) << msg;
}

// ---- corrupt and hostile EXR files ----------------------------------------------------

void expect_bad_exr(const std::string& path) {
    const std::string msg = error_of([&] { ag::read_exr(path); }, ag::ErrorKind::InputData);
    EXPECT_TRUE(contains(msg, path + ": ")) << msg;
}

TEST_F(IoFiles, CorruptExrFilesAreInputErrors) {
    const std::string missing = file("missing.exr");
    expect_bad_exr(missing);
    expect_bad_exr(dir_.string()); // a directory

    const std::string empty = file("empty.exr");
    write_bytes(empty, {});
    expect_bad_exr(empty);

    std::mt19937 rng(42);
    std::vector<char> noise(4096);
    for (char& c : noise)
        c = char(rng());
    const std::string random = file("random.exr");
    write_bytes(random, noise);
    expect_bad_exr(random);

    // Noise that gets past the magic number and version check.
    const std::string magic = file("magic.exr");
    noise[0] = 0x76, noise[1] = 0x2f, noise[2] = 0x31, noise[3] = 0x01;
    noise[4] = 2, noise[5] = noise[6] = noise[7] = 0;
    write_bytes(magic, noise);
    expect_bad_exr(magic);
}

TEST_F(IoFiles, TruncatedExrIsAnInputErrorNotPartialData) {
    const std::string good = file("good.exr");
    // Noise does not compress, so half the bytes really is about half the pixel data.
    ag::write_exr(good, random_image(64, 64, 4, 3, 0.0f, 1.0f), false);
    const std::vector<char> bytes = read_bytes(good);
    ASSERT_GT(bytes.size(), 64u * 64u * 8u);
    for (size_t cut : {bytes.size() / 2, bytes.size() - 1, size_t(100), size_t(8)}) {
        SCOPED_TRACE("cut at " + std::to_string(cut));
        const std::string path = file("cut.exr");
        write_bytes(path, std::vector<char>(bytes.begin(), bytes.begin() + std::ptrdiff_t(cut)));
        expect_bad_exr(path);
    }
}

// Rewrites the dataWindow attribute of a file written by write_exr.
void patch_data_window(std::vector<char>& bytes, int32_t xmin, int32_t ymin, int32_t xmax,
                       int32_t ymax) {
    const char key[] = "dataWindow\0box2i\0";
    const auto it = std::search(bytes.begin(), bytes.end(), key, key + sizeof(key) - 1);
    ASSERT_NE(it, bytes.end());
    const size_t at = size_t(it - bytes.begin()) + sizeof(key) - 1 + 4; // skip the size
    const int32_t box[4] = {xmin, ymin, xmax, ymax}; // little-endian, like the format
    std::memcpy(bytes.data() + at, box, sizeof(box));
}

TEST_F(IoFiles, AbsurdOrEmptyExrSizesAreInputErrors) {
    const std::string good = file("good.exr");
    ag::write_exr(good, ag::Image(4, 4, 3, 0.5f));
    const std::vector<char> bytes = read_bytes(good);
    const int32_t cases[][4] = {
        {0, 0, 100000, 3},               // far too wide
        {0, 0, 3, 2000000000},           // far too tall
        {0, 0, 16383, 16384},            // one line over 16384
        {5, 0, 4, 3},                    // empty (max < min)
        {-2147483647, 0, 2147483647, 3}, // overflowing width
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(std::to_string(c[0]) + "," + std::to_string(c[1]) + " - " +
                     std::to_string(c[2]) + "," + std::to_string(c[3]));
        std::vector<char> b = bytes;
        patch_data_window(b, c[0], c[1], c[2], c[3]);
        const std::string path = file("size.exr");
        write_bytes(path, b);
        expect_bad_exr(path);
    }
}

TEST_F(IoFiles, MutatedExrNeverEscapesAsAnotherError) {
    // A small deterministic fuzz: damaged bytes anywhere must give a clean result or an
    // InputData error, never another exception (and never a crash).
    const std::string good = file("good.exr");
    ag::write_exr(good, random_image(16, 16, 4, 9, 0.0f, 4.0f));
    const std::vector<char> bytes = read_bytes(good);
    std::mt19937 rng(1234);
    const std::string path = file("mutant.exr");
    for (int round = 0; round < 300; ++round) {
        std::vector<char> b = bytes;
        const int flips = 1 + int(rng() % 4);
        for (int i = 0; i < flips; ++i)
            b[rng() % b.size()] = char(rng());
        write_bytes(path, b);
        try {
            const ag::ExrFrame f = ag::read_exr(path);
            ASSERT_GT(f.width, 0u);
            for (const auto& [name, v] : f.channels)
                ASSERT_EQ(v.size(), size_t(f.width) * f.height);
        } catch (const ag::Error& e) {
            ASSERT_EQ(int(e.kind()), int(ag::ErrorKind::InputData)) << e.what();
            ASSERT_TRUE(contains(e.what(), path)) << e.what();
        }
    }
}

TEST_F(IoFiles, ExrWriteFailureIsARuntimeErrorAndLeavesNothing) {
    const std::string path = file("no-such-dir/out.exr");
    const std::string msg =
        error_of([&] { ag::write_exr(path, ag::Image(2, 2, 4, 1.0f)); }, ag::ErrorKind::Runtime);
    EXPECT_TRUE(contains(msg, path)) << msg;
    EXPECT_TRUE(listing().empty());
    error_of([&] { ag::write_exr(file("two.exr"), ag::Image(2, 2, 2)); }, ag::ErrorKind::Runtime);
    EXPECT_TRUE(listing().empty());
}

// ---- PNG ----------------------------------------------------------------------------

float quantised(float v) {
    if (std::isnan(v)) return 0.0f;
    return float(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)) / 255.0f;
}

TEST_F(IoFiles, PngRoundTripEqualsQuantisedValues) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    const std::vector<float> specials = {nan,  -0.5f, 0.0f, 0.5f, 1.0f / 255.0f, 0.998f,
                                         1.0f, 7.0f,  inf,  -inf, 0.25f,         0.0019f};
    for (uint32_t c : {1u, 3u, 4u}) {
        SCOPED_TRACE("channels " + std::to_string(c));
        ag::Image img = random_image(5, 3, c, c, -0.2f, 1.2f);
        for (size_t i = 0; i < specials.size() && i < img.data.size(); ++i)
            img.data[i] = specials[i];
        const std::string path = file("rt.png");
        ag::write_png(path, img);
        const ag::Image back = ag::read_png(path);
        ASSERT_EQ(back.width, 5u);
        ASSERT_EQ(back.height, 3u);
        ASSERT_EQ(back.channels, 4u);
        for (uint32_t y = 0; y < 3; ++y)
            for (uint32_t x = 0; x < 5; ++x)
                for (uint32_t k = 0; k < 4; ++k) {
                    // Grey expands to RGB; a missing alpha reads back as 1.
                    const float want =
                        k == 3 && c != 4 ? 1.0f : quantised(img.at(x, y)[c == 1 ? 0 : k]);
                    ASSERT_EQ(back.at(x, y)[k], want) << x << "," << y << " ch " << k;
                }
    }
    EXPECT_EQ(listing(), std::vector<std::string>{"rt.png"}); // no temporary left behind
}

TEST_F(IoFiles, PngNanBecomesZero) {
    ag::Image img(1, 1, 4, std::numeric_limits<float>::quiet_NaN());
    ag::write_png(file("nan.png"), img);
    const ag::Image back = ag::read_png(file("nan.png"));
    for (float v : back.data)
        EXPECT_EQ(v, 0.0f);
}

TEST_F(IoFiles, BadPngInputIsAnInputError) {
    const std::string missing = file("missing.png");
    EXPECT_TRUE(
        contains(error_of([&] { ag::read_png(missing); }, ag::ErrorKind::InputData), missing));
    const std::string junk = file("junk.png");
    write_bytes(junk, std::vector<char>(100, 'x'));
    EXPECT_TRUE(
        contains(error_of([&] { ag::read_png(junk); }, ag::ErrorKind::InputData), junk + ": "));
    // A valid PNG cut short.
    const std::string cut = file("cut.png");
    ag::write_png(cut, random_image(32, 32, 3, 5, 0.0f, 1.0f));
    std::vector<char> bytes = read_bytes(cut);
    bytes.resize(bytes.size() / 2);
    write_bytes(cut, bytes);
    EXPECT_TRUE(contains(error_of([&] { ag::read_png(cut); }, ag::ErrorKind::InputData), cut));
}

TEST_F(IoFiles, PngWriteFailureIsARuntimeError) {
    const std::string path = file("missing-dir/x.png");
    EXPECT_TRUE(contains(
        error_of([&] { ag::write_png(path, ag::Image(1, 1, 3)); }, ag::ErrorKind::Runtime), path));
    EXPECT_TRUE(listing().empty());
}

// ---- header claims (issue 15) -----------------------------------------------------

namespace {

// A scanline EXR header claiming w x h with `channels` half channels, ZIP (16 lines per
// chunk), and an offset table whose every entry points at one tiny chunk: complete by
// OpenEXR's test, a few KB on disk, and gigabytes once decoded.
std::vector<uint8_t> forged_exr(int32_t w, int32_t h, int channels) {
    std::vector<uint8_t> b = {0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0};
    auto i32 = [&](int32_t v) {
        for (int k = 0; k < 4; ++k)
            b.push_back(uint8_t(uint32_t(v) >> (8 * k)));
    };
    auto text = [&](const std::string& t) {
        b.insert(b.end(), t.begin(), t.end());
        b.push_back(0);
    };
    auto attr = [&](const std::string& name, const std::string& type, int32_t size) {
        text(name);
        text(type);
        i32(size);
    };
    std::vector<std::string> names;
    for (int c = 0; c < channels; ++c)
        names.push_back("c" + std::string(c < 10 ? "0" : "") + std::to_string(c));
    int32_t list = 1;
    for (const auto& n : names)
        list += int32_t(n.size()) + 1 + 16;
    attr("channels", "chlist", list);
    for (const auto& n : names) {
        text(n);
        i32(1); // HALF
        i32(0); // pLinear + reserved
        i32(1);
        i32(1);
    }
    b.push_back(0);
    attr("compression", "compression", 1);
    b.push_back(3); // ZIP
    for (const char* win : {"dataWindow", "displayWindow"}) {
        attr(win, "box2i", 16);
        i32(0), i32(0), i32(w - 1), i32(h - 1);
    }
    attr("lineOrder", "lineOrder", 1);
    b.push_back(0);
    attr("pixelAspectRatio", "float", 4);
    i32(0x3f800000);
    attr("screenWindowCenter", "v2f", 8);
    i32(0), i32(0);
    attr("screenWindowWidth", "float", 4);
    i32(0x3f800000);
    b.push_back(0);
    const size_t chunks = size_t(h + 15) / 16;
    const uint64_t chunk_at = b.size() + chunks * 8;
    for (size_t c = 0; c < chunks; ++c)
        for (int k = 0; k < 8; ++k)
            b.push_back(uint8_t(chunk_at >> (8 * k)));
    i32(0); // y
    i32(8); // bytes
    for (int k = 0; k < 8; ++k)
        b.push_back(0);
    return b;
}

// IHDR only: what stbi_info needs to report a size.
std::vector<uint8_t> forged_png(uint32_t w, uint32_t h) {
    std::vector<uint8_t> b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n',
                              0,    0,   0,   13,  'I',  'H',  'D',  'R'};
    for (uint32_t v : {w, h})
        for (int k = 3; k >= 0; --k)
            b.push_back(uint8_t(v >> (8 * k)));
    for (uint8_t v : {8, 6, 0, 0, 0, 0, 0, 0, 0})
        b.push_back(v);
    return b;
}

} // namespace

// Before: a 67 KB file claiming 16384^2 x 64 channels made the reader allocate ~19 GB.
TEST_F(IoFiles, ExrHeaderClaimOverTheLimitIsRefusedBeforeAllocating) {
    const std::string path = write("huge.exr", forged_exr(16384, 16384, 64));
    const std::string msg = error_of([&] { ag::read_exr(path); }, ag::ErrorKind::InputData);
    EXPECT_TRUE(contains(msg, path + ": the header claims 16384x16384 with 64 channels")) << msg;
    EXPECT_TRUE(contains(msg, "over the limit of 4 GiB per image")) << msg;
}

// Under the limit but far more than a file of its size can hold (512 MiB decoded from a
// 5 KB file): before, the reader allocated all of it, then failed in readPixels.
TEST_F(IoFiles, ExrHeaderClaimBeyondTheFileSizeIsRefusedBeforeAllocating) {
    const std::vector<uint8_t> bytes = forged_exr(8192, 8192, 2);
    const std::string path = write("forged.exr", bytes);
    const std::string msg = error_of([&] { ag::read_exr(path); }, ag::ErrorKind::InputData);
    EXPECT_TRUE(contains(msg, "claims 8192x8192 with 2 channels (536870912 bytes decoded)")) << msg;
    EXPECT_TRUE(
        contains(msg, "more than a file of " + std::to_string(bytes.size()) + " bytes can hold"))
        << msg;
}

TEST_F(IoFiles, PngHeaderClaimsAreCheckedBeforeDecoding) {
    const std::string big = write("big.png", forged_png(16384, 16384));
    EXPECT_TRUE(contains(error_of([&] { ag::read_png(big); }, ag::ErrorKind::InputData),
                         "claims 16384x16384 pixels, over the limit of 67108864 (8192 x 8192)"));
    const std::string dense = write("dense.png", forged_png(8192, 8192));
    EXPECT_TRUE(contains(error_of([&] { ag::read_png(dense); }, ag::ErrorKind::InputData),
                         "bytes can hold"));
}

// ---- atomic output ----------------------------------------------------------------

namespace {
void put(int fd, const std::string& s) {
    ASSERT_EQ(::write(fd, s.data(), s.size()), ssize_t(s.size()));
}
} // namespace

TEST_F(IoFiles, AtomicWriteThatThrowsLeavesNoFileAndNoTemp) {
    const std::string path = file("out.bin");
    EXPECT_THROW(ag::write_file_atomic(path,
                                       [&](int fd) {
                                           put(fd, "half a file");
                                           // The temporary file sits beside the target.
                                           EXPECT_EQ(listing().size(), 1u);
                                           throw std::runtime_error("writer failed");
                                       }),
                 std::runtime_error);
    EXPECT_TRUE(listing().empty());

    // An existing file survives a failed rewrite untouched.
    write_bytes(path, {'o', 'l', 'd'});
    EXPECT_THROW(ag::write_file_atomic(path,
                                       [&](int fd) {
                                           put(fd, "new");
                                           ag::fail_runtime("disk full");
                                       }),
                 ag::Error);
    EXPECT_EQ(read_bytes(path), (std::vector<char>{'o', 'l', 'd'}));
    EXPECT_EQ(listing(), std::vector<std::string>{"out.bin"});
}

TEST_F(IoFiles, AtomicWriteReplacesTheTargetWhole) {
    const std::string path = file("out.bin");
    write_bytes(path, {'o', 'l', 'd'});
    ag::write_file_atomic(path, [&](int fd) {
        put(fd, "new contents");
        EXPECT_EQ(read_bytes(path), (std::vector<char>{'o', 'l', 'd'})); // not yet replaced
    });
    const std::vector<char> got = read_bytes(path);
    EXPECT_EQ(std::string(got.begin(), got.end()), "new contents");
    EXPECT_EQ(listing(), std::vector<std::string>{"out.bin"});

    const char bytes[] = {1, 2, 3};
    ag::write_file_atomic(path, bytes, sizeof(bytes));
    EXPECT_EQ(read_bytes(path), (std::vector<char>{1, 2, 3}));
}

// Before: the temporary name was OUT.tmp-PID-N, so names over ~244 bytes failed with
// "File name too long" although the file system takes 255.
TEST_F(IoFiles, AtomicWriteTakesAnyValidNameLength) {
    const std::string path = file(std::string(251, 'n') + ".bin");
    const char bytes[] = {7};
    ag::write_file_atomic(path, bytes, sizeof(bytes));
    EXPECT_EQ(read_bytes(path), (std::vector<char>{7}));
    EXPECT_EQ(listing().size(), 1u);
}

// The temporary file is new (O_EXCL) and short: whatever else is in the directory, even
// a symlink to a file outside it, is never opened.
TEST_F(IoFiles, AtomicWriteNeverWritesThroughALink) {
    const std::string victim = file("victim.txt");
    write_bytes(victim, {'v'});
    // A symlink given as the output is replaced by a plain file; its target is untouched.
    const std::string link = file("link.bin");
    fs::create_symlink(victim, link);
    const char bytes[] = {1, 2};
    ag::write_file_atomic(link, bytes, sizeof(bytes));
    EXPECT_FALSE(fs::is_symlink(link));
    EXPECT_EQ(read_bytes(link), (std::vector<char>{1, 2}));
    EXPECT_EQ(read_bytes(victim), (std::vector<char>{'v'}));
    ag::write_file_atomic(file("out.bin"), [&](int fd) {
        put(fd, "x");
        for (const std::string& n : listing())
            if (n != "victim.txt" && n != "link.bin") {
                EXPECT_LE(n.size(), 12u) << n;
            }
    });
}

// A device or FIFO as the output would be replaced by the rename (as root, /dev/null
// itself): refused before anything is written.
TEST_F(IoFiles, AtomicWriteRefusesADeviceOrFifoOutput) {
    const std::string fifo = file("pipe");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const char bytes[] = {1};
    const std::string msg = error_of([&] { ag::write_file_atomic(fifo, bytes, sizeof(bytes)); },
                                     ag::ErrorKind::Runtime);
    EXPECT_TRUE(contains(msg, "not a regular file")) << msg;
    EXPECT_TRUE(fs::is_fifo(fifo));
    EXPECT_EQ(listing(), std::vector<std::string>{"pipe"});
}

TEST_F(IoFiles, AtomicRenameFailureIsARuntimeErrorNamingThePath) {
    const std::string target = file("a-directory");
    fs::create_directories(fs::path(target) / "child");
    const std::string msg =
        error_of([&] { ag::write_file_atomic(target, [](int fd) { put(fd, "x"); }); },
                 ag::ErrorKind::Runtime);
    EXPECT_TRUE(contains(msg, target)) << msg;
    EXPECT_EQ(listing(), std::vector<std::string>{"a-directory"});
}

// ---- procedural test frame ----------------------------------------------------------

TEST(IoTestFrame, IsFiniteHdrAndDeterministic) {
    const ag::Image a = ag::make_test_frame(192, 108);
    ASSERT_EQ(a.channels, 4u);
    ASSERT_EQ(a.data.size(), 192u * 108u * 4u);
    float max_rgb = 0.0f;
    for (size_t i = 0; i < a.pixel_count(); ++i) {
        for (size_t c = 0; c < 4; ++c) {
            ASSERT_TRUE(std::isfinite(a.data[i * 4 + c]));
            ASSERT_GE(a.data[i * 4 + c], 0.0f);
        }
        EXPECT_EQ(a.data[i * 4 + 3], 1.0f);
        max_rgb = std::max({max_rgb, a.data[i * 4], a.data[i * 4 + 1], a.data[i * 4 + 2]});
    }
    EXPECT_GE(max_rgb, 5.0f); // emitters for bloom and flares
    EXPECT_LE(max_rgb, 50.0f);
    EXPECT_EQ(ag::make_test_frame(192, 108).data, a.data);
}

TEST(IoTestFrame, WorksForTinyAndOddSizes) {
    for (auto [w, h] : {std::pair{1u, 1u}, std::pair{1u, 9u}, std::pair{9u, 1u}, std::pair{3u, 7u},
                        std::pair{101u, 57u}}) {
        const ag::Image img = ag::make_test_frame(w, h);
        ASSERT_EQ(img.width, w);
        ASSERT_EQ(img.height, h);
        ASSERT_EQ(img.data.size(), size_t(w) * h * 4);
        for (float v : img.data)
            ASSERT_TRUE(std::isfinite(v));
    }
    // Features sit at fractions of the size, so even a small frame has its emitters.
    const ag::Image small = ag::make_test_frame(33, 19);
    EXPECT_GT(*std::max_element(small.data.begin(), small.data.end()), 1.0f);
    EXPECT_TRUE(ag::make_test_frame(0, 0).data.empty());
}

} // namespace
