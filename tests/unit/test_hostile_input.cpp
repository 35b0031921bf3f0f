// Hostile input that no single loader owns (issue 15): command-line values, capped reads,
// the device-size check and the CLI's behaviour on them.
#include "engine/config/cli_values.h"
#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/graph/device_fit.h"
#include "engine/io/exr.h"
#include "engine/io/read_capped.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <string>

using namespace ag;

namespace {

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

std::string config_error(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config) << e.what();
        return e.what();
    }
    ADD_FAILURE() << "no error";
    return {};
}

// sscanf's %lu read "-18446744073709551615" as 1 and rendered a 1x64 image.
TEST(CliValues, SizeTakesDigitsOnly) {
    uint32_t w = 0, h = 0;
    config::parse_size_value("960x540", w, h);
    EXPECT_EQ(w, 960u);
    EXPECT_EQ(h, 540u);
    config::parse_size_value("16384x1", w, h);
    EXPECT_EQ(w, 16384u);
    for (const char* bad :
         {"-18446744073709551615x64", "18446744073709551617x64", "+5x5", " 5x5", "5x5 ", "5X5",
          "0x5", "5x0", "16385x1", "5x", "x5", "5", "", "5x5x5", "4294967297x1"})
        EXPECT_TRUE(contains(config_error([&] { config::parse_size_value(bad, w, h); }),
                             "expected WxH with each side 1..16384"))
            << bad;
}

TEST(CliValues, ExtensionsIgnoreCase) {
    EXPECT_EQ(config::lower_extension("out/A.PNG"), ".png");
    EXPECT_EQ(config::lower_extension("a.Exr"), ".exr");
    EXPECT_EQ(config::lower_extension("noext"), "");
}

class Hostile : public test::ScratchDir {};

TEST_F(Hostile, CappedReadsRefuseBigFilesFromTheirSize) {
    const std::string path = write("big.json", std::string(2000, ' '));
    try {
        read_file_capped(path, 1000, "graph config", ErrorKind::Config);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_EQ(std::string(e.what()),
                  path + ": larger than the 1000 bytes a graph config may have (2000 bytes)");
    }
    EXPECT_EQ(read_file_capped(path, 2000, "x", ErrorKind::Config).size(), 2000u);
    try {
        read_file_capped("/dev/zero", 1 << 20, "camera file", ErrorKind::InputData);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::InputData);
        EXPECT_TRUE(contains(e.what(), "/dev/zero: larger than the 1 MiB a camera file may have"))
            << e.what();
    }
}

// The check that runs before the executor creates anything, against limits given here
// (lavapipe's own are exercised by the CLI test below).
TEST(DeviceFit, NamesTheImageAndTheBytes) {
    graph::Plan plan;
    const graph::ResourceId id =
        plan.graph.create_image("bloom.mip0", {graph::Format::RGBA32F, {}, 1});
    graph::Physical p;
    p.format = graph::Format::RGBA32F;
    p.extent = {16384, 16384};
    p.bytes = uint64_t(16384) * 16384 * 16;
    p.residents = {id};
    plan.physicals.push_back(p);
    graph::DeviceLimits l;
    l.device_name = "testdev";
    l.max_image_dimension = 16384;
    l.max_allocation = uint64_t(1) << 40;
    l.device_local_heap = uint64_t(2) << 30;
    l.max_resource_size[graph::Format::RGBA32F] = uint64_t(1) << 31;
    auto message = [&] {
        try {
            graph::check_fits_device(plan, l);
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Runtime);
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_EQ(message(), "testdev: image 'bloom.mip0' (16384x16384 rgba32f, 4294967296 bytes (4096 "
                         "MiB)) is over the device's largest image of this format, 2147483648 "
                         "bytes (2048 MiB); use a smaller --size");
    l.max_resource_size.clear();
    EXPECT_TRUE(contains(message(), "over the device's memory heap")) << message();
    l.max_image_dimension = 8192;
    EXPECT_TRUE(contains(message(), "larger than the 8192 pixels per side")) << message();
    l.max_image_dimension = 16384;
    l.device_local_heap = uint64_t(6) << 30;
    EXPECT_EQ(message(), "");
    plan.physicals.push_back(p);
    EXPECT_TRUE(contains(message(), "need 8589934592 bytes (8192 MiB) together")) << message();
}

// ---- the CLI, as a user would meet these ------------------------------------------------

TEST_F(Hostile, CliRefusesBadSizesAndEndlessConfigs) {
    auto r = test::run_cli(
        {"run", "--test-frame", "--size", "-18446744073709551615x64", "--output", file("x.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_TRUE(contains(r.out, "expected WxH")) << r.out;
    EXPECT_TRUE(listing().empty());
    r = test::run_cli({"validate", "/dev/zero"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_TRUE(contains(r.out, "larger than the 64 MiB a graph config may have")) << r.out;
    r = test::run_cli({"run", "--scene", "/dev/zero", "--output", file("x.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_TRUE(contains(r.out, "larger than the 1 GiB a glTF scene may have")) << r.out;
}

// `.PNG` was refused while `.png` worked.
TEST_F(Hostile, CliTakesUpperCaseExtensions) {
    const auto r =
        test::run_cli({"run", "--test-frame", "--size", "16x16", "--output", file("OUT.PNG")});
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(listing(), std::vector<std::string>{"OUT.PNG"});
}

// 16384^2 on lavapipe asked for a 4 GiB image from a 2 GiB heap and ended in a bare
// "vkBindImageMemory failed"; now one message names the image and its bytes, before any
// object exists. (The tests run on lavapipe, whose heap is smaller; the demo scene is
// drawn on the device, so no 4 GiB CPU frame is made first.)
TEST_F(Hostile, CliSaysWhichImageTheDeviceCannotHold) {
    const auto r = test::run_cli({"run", "--size", "16384x16384", "--output", file("big.png")});
    EXPECT_EQ(r.status, 4) << r.out;
    EXPECT_TRUE(contains(r.out, "image '")) << r.out;
    EXPECT_TRUE(contains(r.out, " bytes (")) << r.out;
    EXPECT_FALSE(contains(r.out, "vkBindImageMemory")) << r.out;
    EXPECT_TRUE(listing().empty());
}

} // namespace

// Reading for a mapping allocates and decodes only the channels the mapping uses (issue 15):
// a frame of R, G, B, Z and twelve other AOVs gives back R, G, B, Z, the same scene frame
// as a full read, and an override naming one AOV reads that one instead. Before this, every
// channel was read (and counted against the size limits).
TEST_F(Hostile, ExrReadForAMappingDecodesOnlyItsChannels) {
    const uint32_t w = 8, h = 4;
    std::map<std::string, std::vector<float>> ch;
    for (const char* c : {"R", "G", "B", "Z"})
        ch[c] = std::vector<float>(size_t(w) * h, 0.25f);
    for (int i = 0; i < 12; ++i)
        ch["aov" + std::to_string(i) + ".Y"] = std::vector<float>(size_t(w) * h, float(i));
    const std::string path = file("many.exr");
    write_exr_channels(path, w, h, ch, false);
    const ExrFrame full = read_exr(path);
    EXPECT_EQ(full.channel_names.size(), 16u);
    const ExrFrame only = read_exr(path, ChannelOverrides{});
    EXPECT_EQ(only.channel_names, (std::vector<std::string>{"B", "G", "R", "Z"}));
    EXPECT_EQ(only.channels.size(), 4u);
    const SceneFrame a = map_exr_channels(full, path), b = map_exr_channels(only, path);
    EXPECT_EQ(a.color.data, b.color.data);
    ASSERT_TRUE(a.depth && b.depth);
    EXPECT_EQ(a.depth->data, b.depth->data);
    EXPECT_EQ(a.mapping, b.mapping);
    ChannelOverrides ov;
    ov.depth = "aov7.Y";
    const ExrFrame seven = read_exr(path, ov);
    EXPECT_EQ(seven.channel_names, (std::vector<std::string>{"B", "G", "R", "aov7.Y"}));
    EXPECT_EQ(map_exr_channels(seven, path, ov).depth->data[0], 7.0f);
    // A mapping error comes before any pixel is read, and lists every channel of the file.
    ov.depth = "nope";
    try {
        read_exr(path, ov);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'nope'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("aov11.Y"), std::string::npos) << e.what();
    }
}
