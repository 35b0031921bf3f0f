#include "engine/scene/camera_file.h"

#include "engine/base/json_messages.h"
#include "engine/base/error.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/json_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace ag::scene {

namespace {

using config::number_text;
using config::type_of;
using nlohmann::json;

// A camera file is a few hundred bytes.
constexpr size_t kMaxBytes = 64 * 1024;

// Camera files may be written by hand: a pose a little off orthonormal (rounded digits) is
// fine, a scaled or sheared one is a mistake worth reporting.
constexpr double kRigidTolerance = 1e-3;

// yfov and the focal length + sensor pair must agree to this (relative), when both are given.
constexpr double kFovAgreement = 0.01;

struct Ctx {
    std::string path;
    [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
        fail_input(path + ": " + pointer + ": " + what);
    }
};

// A number > lo (or >= lo when inclusive) and < hi.
double number(const Ctx& c, const json& obj, const char* key, double lo, double hi,
              const std::string& expected) {
    const std::string ptr = std::string("/") + key;
    const json& v = obj.at(key);
    if (!v.is_number()) c.fail(ptr, "expected " + expected + ", got " + type_of(v));
    const double d = v.get<double>();
    if (!std::isfinite(d) || !(d > lo) || !(d < hi))
        c.fail(ptr, number_text(d) + " is out of range: expected " + expected);
    return d;
}

Mat4 pose(const Ctx& c, const json& v) {
    if (!v.is_array()) c.fail("/matrix", "expected an array of 16 numbers, got " + type_of(v));
    if (v.size() != 16)
        c.fail("/matrix",
               "expected 16 numbers (column-major 4x4), got " + std::to_string(v.size()));
    Mat4 m{};
    for (size_t i = 0; i < 16; ++i) {
        if (!v[i].is_number())
            c.fail("/matrix/" + std::to_string(i), "expected a number, got " + type_of(v[i]));
        const double d = v[i].get<double>();
        if (!std::isfinite(d) || std::fabs(d) > 1e9)
            c.fail("/matrix/" + std::to_string(i), number_text(d) + " is not a usable number");
        m[i] = float(d);
    }
    for (int col = 0; col < 4; ++col) {
        const float want = col == 3 ? 1.0f : 0.0f;
        if (std::fabs(element(m, 3, col) - want) > 1e-6f)
            c.fail("/matrix/" + std::to_string(col * 4 + 3),
                   "the last row must be 0 0 0 1 (elements 3, 7, 11, 15: column-major), got " +
                       number_text(element(m, 3, col)));
    }
    // Columns 0..2 are the camera's axes in world space: orthonormal and right-handed.
    double worst = 0;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            double d = 0;
            for (int r = 0; r < 3; ++r)
                d += double(element(m, r, a)) * element(m, r, b);
            worst = std::max(worst, std::fabs(d - (a == b ? 1.0 : 0.0)));
        }
    const Vec3 x{m[0], m[1], m[2]}, y{m[4], m[5], m[6]}, z{m[8], m[9], m[10]};
    if (worst > kRigidTolerance || dot(cross(x, y), z) < 0)
        c.fail("/matrix", "the upper 3x3 must be a rotation (orthonormal, right-handed columns; "
                          "no scale or mirror): the pose is world-from-camera, camera looking "
                          "down -Z with +Y up");
    return m;
}

} // namespace

Camera parse_camera_json(const std::string& text, const std::string& path, float image_aspect) {
    const Ctx c{path};
    const json j = parse_json_text(text, path, kMaxBytes, "camera file");
    if (!j.is_object()) c.fail("/", "expected an object, got " + type_of(j));

    static const char* const kKeys[] = {"$schema",         "yfov",
                                        "znear",           "zfar",
                                        "aspectRatio",     "matrix",
                                        "focal_length_mm", "sensor_width_mm",
                                        "f_stop",          "focus_distance_m"};
    for (auto& [k, v] : j.items()) {
        bool known = false;
        for (const char* name : kKeys)
            known = known || k == name;
        if (!known) {
            std::string all;
            for (const char* name : kKeys)
                all += (all.empty() ? "" : ", ") + std::string(name);
            std::string ptr = "/";
            for (char ch : k)
                ptr += ch == '~' ? "~0" : ch == '/' ? "~1" : std::string(1, ch);
            c.fail(ptr, "unknown key '" + (k.size() > 60 ? k.substr(0, 57) + "..." : k) +
                            "' (valid: " + all + ")");
        }
    }
    if (j.contains("$schema") && !j["$schema"].is_string())
        c.fail("/$schema", "expected a string, got " + type_of(j["$schema"]));

    Camera cam;
    const double kMax = 1e9; // metres or millimetres: anything beyond is a typo
    if (!j.contains("znear")) c.fail("/znear", "missing (expected a number > 0, metres)");
    cam.znear = float(number(c, j, "znear", 0, kMax, "a number > 0 (metres)"));
    if (j.contains("zfar")) {
        const double zfar = number(c, j, "zfar", cam.znear, std::numeric_limits<double>::infinity(),
                                   "a number > znear (metres), or no zfar");
        if (std::isfinite(float(zfar))) cam.zfar = float(zfar);
    }
    if (j.contains("aspectRatio"))
        cam.aspect = float(number(c, j, "aspectRatio", 0, 1e6, "a number > 0 (width / height)"));
    if (j.contains("matrix")) cam.world_from_camera = pose(c, j["matrix"]);
    if (j.contains("focal_length_mm"))
        cam.focal_length_mm = float(number(c, j, "focal_length_mm", 0, kMax, "a number > 0 (mm)"));
    if (j.contains("sensor_width_mm"))
        cam.sensor_width_mm = float(number(c, j, "sensor_width_mm", 0, kMax, "a number > 0 (mm)"));
    if (j.contains("f_stop")) cam.f_stop = float(number(c, j, "f_stop", 0, kMax, "a number > 0"));
    if (j.contains("focus_distance_m"))
        cam.focus_distance_m =
            float(number(c, j, "focus_distance_m", 0, kMax, "a number > 0 (metres)"));

    const bool lens_fov = cam.focal_length_mm && cam.sensor_width_mm;
    const double aspect = cam.aspect > 0 ? cam.aspect : image_aspect > 0 ? image_aspect : 0.0;
    // The vertical field of view the lens pair gives at the known aspect (0 if unknown).
    double lens_yfov = 0;
    if (lens_fov && aspect > 0)
        lens_yfov = 2.0 * std::atan(0.5 * *cam.sensor_width_mm / aspect / *cam.focal_length_mm);

    if (j.contains("yfov")) {
        const double yfov =
            number(c, j, "yfov", 0, std::numbers::pi, "a number in (0, pi) (radians)");
        cam.yfov = float(yfov);
        if (lens_yfov > 0 && std::fabs(lens_yfov - yfov) > kFovAgreement * yfov)
            c.fail("/yfov", number_text(yfov) + " disagrees with focal_length_mm " +
                                number_text(*cam.focal_length_mm) + " and sensor_width_mm " +
                                number_text(*cam.sensor_width_mm) + " at aspect " +
                                number_text(aspect) + ", which give yfov " +
                                number_text(lens_yfov) + "; give one or make them agree");
    } else if (lens_fov) {
        if (aspect <= 0)
            c.fail("/focal_length_mm",
                   "deriving yfov from focal_length_mm and sensor_width_mm needs the aspect "
                   "(sensor height = sensor_width_mm / aspect): give aspectRatio, or yfov");
        cam.yfov = float(lens_yfov);
    } else {
        c.fail("/yfov", "missing: give yfov (radians, vertical), or focal_length_mm and "
                        "sensor_width_mm");
    }
    return cam;
}

Camera load_camera_file(const std::string& path, float image_aspect) {
    return parse_camera_json(read_small_file(path, kMaxBytes, "camera file"), path, image_aspect);
}

} // namespace ag::scene
