// The camera description file (DESIGN.md "A camera file"): every key, the focal length +
// sensor alternative to yfov, and each kind of bad input naming the file and JSON pointer.
#include "engine/base/error.h"
#include "engine/scene/camera_file.h"
#include "engine/scene/camera_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace ag;
using namespace ag::scene;

namespace {

const std::string kPath = "shots/cam-01.json"; // distinctive, so "names the file" is real

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

std::string error_of(const std::string& text, float image_aspect = 0) {
    try {
        parse_camera_json(text, kPath, image_aspect);
    } catch (const Error& e) {
        EXPECT_EQ(int(e.kind()), int(ErrorKind::InputData)) << e.what();
        const std::string msg = e.what();
        EXPECT_TRUE(contains(msg, kPath)) << msg;
        return msg;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected ag::Error, got: " << e.what();
        return e.what();
    }
    ADD_FAILURE() << "expected ag::Error for: " << text;
    return {};
}

TEST(CameraFile, EveryKey) {
    // A camera 2 m up at z = 6, turned 90 degrees left about +Y (looking down world -X).
    const Camera c = parse_camera_json(R"({
        "$schema": "schema/camera.schema.json",
        // comments are allowed, as in graph configs
        "yfov": 0.5632, "znear": 0.1, "zfar": 250, "aspectRatio": 1.7778,
        "matrix": [0, 0, -1, 0,  0, 1, 0, 0,  1, 0, 0, 0,  0, 2, 6, 1],
        "focal_length_mm": 35, "sensor_width_mm": 36, "f_stop": 2.8, "focus_distance_m": 4.5
    })",
                                       kPath);
    EXPECT_FLOAT_EQ(c.yfov, 0.5632f); // = 35 mm on 36 mm at 16:9, to 1%
    EXPECT_FLOAT_EQ(c.znear, 0.1f);
    ASSERT_TRUE(c.zfar.has_value());
    EXPECT_FLOAT_EQ(*c.zfar, 250.0f);
    EXPECT_FLOAT_EQ(c.aspect, 1.7778f);
    EXPECT_FLOAT_EQ(*c.focal_length_mm, 35.0f);
    EXPECT_FLOAT_EQ(*c.sensor_width_mm, 36.0f);
    EXPECT_FLOAT_EQ(*c.f_stop, 2.8f);
    EXPECT_FLOAT_EQ(*c.focus_distance_m, 4.5f);
    // Column-major: the fourth column is the position; a point at world -X is ahead.
    EXPECT_FLOAT_EQ(c.world_from_camera[13], 2.0f);
    EXPECT_FLOAT_EQ(c.world_from_camera[14], 6.0f);
    const Projected p = project(c, 160, 90, {-10, 2, 6});
    EXPECT_NEAR(p.depth_m, 10.0f, 1e-4f);
    EXPECT_NEAR(p.x_px, 80.0f, 1e-3f);
}

TEST(CameraFile, MinimalFileHasDefaults) {
    const Camera c = parse_camera_json(R"({"yfov": 1.0, "znear": 0.05})", kPath);
    EXPECT_FALSE(c.zfar.has_value()) << "no zfar: infinite";
    EXPECT_EQ(c.aspect, 0.0f) << "no aspectRatio: from the image";
    EXPECT_EQ(c.world_from_camera, identity());
    EXPECT_FALSE(c.f_stop.has_value());
}

TEST(CameraFile, FocalLengthAndSensorWidthInsteadOfYfov) {
    // 50 mm on a 36 mm wide sensor at 3:2: sensor height 24 mm, yfov = 2 atan(12/50).
    const double want = 2 * std::atan(12.0 / 50.0);
    Camera c = parse_camera_json(
        R"({"focal_length_mm": 50, "sensor_width_mm": 36, "aspectRatio": 1.5, "znear": 0.1})",
        kPath);
    // fp32 of the fp64 value: 2^-24 relative; 1e-6 absolute.
    EXPECT_NEAR(c.yfov, want, 1e-6);
    // Without aspectRatio, the image's aspect (given by the caller) is used...
    c = parse_camera_json(R"({"focal_length_mm": 50, "sensor_width_mm": 36, "znear": 0.1})", kPath,
                          1.5f);
    EXPECT_NEAR(c.yfov, want, 1e-6);
    EXPECT_EQ(c.aspect, 0.0f);
    // ...and with neither, it is an error that says what to add.
    const std::string msg = error_of(R"({"focal_length_mm": 50, "sensor_width_mm": 36,
                                         "znear": 0.1})");
    EXPECT_TRUE(contains(msg, "/focal_length_mm")) << msg;
    EXPECT_TRUE(contains(msg, "aspectRatio")) << msg;
    // Both given and agreeing is fine; disagreeing is an error.
    EXPECT_NO_THROW(parse_camera_json(R"({"yfov": 0.47109, "focal_length_mm": 50,
        "sensor_width_mm": 36, "aspectRatio": 1.5, "znear": 0.1})",
                                      kPath));
    EXPECT_TRUE(contains(error_of(R"({"yfov": 0.8, "focal_length_mm": 50,
        "sensor_width_mm": 36, "aspectRatio": 1.5, "znear": 0.1})"),
                         "/yfov: 0.8 disagrees"));
}

TEST(CameraFile, BadInputNamesTheFileAndPointer) {
    struct Case {
        const char* text;
        const char* expect;
    };
    const Case cases[] = {
        {R"({"yfov": 1, "znear": 0.1, "fov": 1})", ": /fov: unknown key 'fov'"},
        {R"({"znear": 0.1})", ": /yfov: missing"},
        {R"({"yfov": 1})", ": /znear: missing"},
        {R"({"yfov": "wide", "znear": 0.1})", ": /yfov: expected a number in (0, pi)"},
        {R"({"yfov": 0, "znear": 0.1})", ": /yfov: 0 is out of range"},
        {R"({"yfov": 3.2, "znear": 0.1})", ": /yfov: 3.2 is out of range"},
        {R"({"yfov": 1, "znear": -1})", ": /znear: -1 is out of range"},
        {R"({"yfov": 1, "znear": 1, "zfar": 0.5})", ": /zfar: 0.5 is out of range"},
        {R"({"yfov": 1, "znear": 0.1, "aspectRatio": 0})", ": /aspectRatio: 0 is out of range"},
        {R"({"yfov": 1, "znear": 0.1, "f_stop": -2})", ": /f_stop: -2 is out of range"},
        {R"({"yfov": 1, "znear": 0.1, "focus_distance_m": null})",
         ": /focus_distance_m: expected a number"},
        {R"({"yfov": 1, "znear": 0.1, "matrix": [1, 0, 0]})", ": /matrix: expected 16 numbers"},
        {R"({"yfov": 1, "znear": 0.1, "matrix": {}})", ": /matrix: expected an array"},
        {R"({"yfov": 1, "znear": 0.1, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,"x",1]})",
         ": /matrix/14: expected a number"},
        {R"({"yfov": 1, "znear": 0.1, "matrix": [2,0,0,0, 0,2,0,0, 0,0,2,0, 0,0,0,1]})",
         ": /matrix: the upper 3x3 must be a rotation"},
        {R"({"yfov": 1, "znear": 0.1, "matrix": [-1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})",
         ": /matrix: the upper 3x3 must be a rotation"},
        {R"({"yfov": 1, "znear": 0.1, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0.5, 0,0,0,1]})",
         ": /matrix/11: the last row must be 0 0 0 1"},
        {R"([1, 2])", ": /: expected an object"},
        {R"({"yfov": 1, "znear": 1e999})", ": JSON error"},
        {"{\"yfov\": 1,\n \"znear\": }", ":2:11: JSON syntax error"},
        {"", ":1:1: JSON syntax error"},
    };
    for (const Case& c : cases) {
        const std::string msg = error_of(c.text);
        EXPECT_TRUE(contains(msg, kPath + c.expect)) << "input: " << c.text << "\nmessage: " << msg;
    }
}

TEST(CameraFile, FilesOnDisk) {
    const fs::path dir =
        fs::temp_directory_path() / ("afterglow-test-camera-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string good = (dir / "cam.json").string();
    std::ofstream(good) << R"({"yfov": 0.5, "znear": 0.2, "f_stop": 4})";
    EXPECT_FLOAT_EQ(load_camera_file(good).yfov, 0.5f);

    auto message = [](const std::string& path) {
        try {
            load_camera_file(path);
        } catch (const Error& e) {
            EXPECT_EQ(int(e.kind()), int(ErrorKind::InputData));
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const std::string missing = (dir / "missing.json").string();
    EXPECT_TRUE(contains(message(missing), missing + ": cannot open"));
    EXPECT_TRUE(contains(message(dir.string()), "is a directory"));
    const std::string big = (dir / "big.json").string();
    std::ofstream(big) << "{\"yfov\": 1, \"znear\": 1, \"x\": \"" << std::string(70000, 'a')
                       << "\"}";
    EXPECT_TRUE(contains(message(big), "too large"));
    fs::remove_all(dir);
}

} // namespace
