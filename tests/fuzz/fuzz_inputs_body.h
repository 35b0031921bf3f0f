#pragma once
// The bodies of the input-file fuzz targets (tests/fuzz/fuzz_<kind>.cpp), shared with the
// gtest that replays their seeds and regressions on every build (InputFuzz.*).
//
// For any bytes, each loader must either return a value or throw ag::Error of kind
// InputData (bad input data, exit 3) with a message that names the file; anything else (a
// crash, a sanitizer report, another exception, a message without the file) is a bug.
#include "engine/base/error.h"
#include "engine/io/cube.h"
#include "engine/io/exr.h"
#include "engine/scene/camera_file.h"
#include "engine/scene/gltf.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace ag::fuzz {

struct InputFuzzFailure : std::logic_error {
    using std::logic_error::logic_error;
};

inline void expect_input_error_only(const std::string& name, const std::function<void()>& load) {
    try {
        load();
    } catch (const Error& e) {
        const std::string what = e.what();
        if (e.kind() != ErrorKind::InputData)
            throw InputFuzzFailure("not an input-data error: " + what);
        if (what.find(name) == std::string::npos)
            throw InputFuzzFailure("the message does not name the file: " + what);
    }
}

// The readers that take a path get the bytes through a file of their own (per process, so
// parallel fuzzing jobs do not share it).
inline std::string scratch_file(const uint8_t* data, size_t size, const char* ext) {
    const std::string path = "/tmp/ag-fuzz-" + std::to_string(::getpid()) + ext;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot write " + path);
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    return path;
}

inline void check_exr_bytes(const uint8_t* data, size_t size) {
    const std::string path = scratch_file(data, size, ".exr");
    expect_input_error_only(path, [&] {
        const ExrFrame f = read_exr(path);
        map_exr_channels(f, path);
    });
    std::remove(path.c_str());
}

inline void check_cube_bytes(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    expect_input_error_only("fuzz.cube", [&] { parse_cube(text, "fuzz.cube"); });
}

inline void check_camera_bytes(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    expect_input_error_only("fuzz-camera.json",
                            [&] { scene::parse_camera_json(text, "fuzz-camera.json", 1.5f); });
}

inline void check_gltf_bytes(const uint8_t* data, size_t size) {
    // Bytes that begin like the GLB magic go to a .glb, the rest to a .gltf.
    const bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l';
    const std::string path = scratch_file(data, size, glb ? ".glb" : ".gltf");
    expect_input_error_only(path, [&] { scene::load_gltf(path); });
    std::remove(path.c_str());
}

} // namespace ag::fuzz
