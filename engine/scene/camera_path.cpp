#include "engine/scene/camera_path.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/base/json_messages.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/json_file.h"

#include <cmath>

namespace ag::scene {

namespace {

using config::number_text;
using config::type_of;
using nlohmann::json;

// 100,000 keys of ~60 bytes each.
constexpr size_t kMaxBytes = 8 * 1024 * 1024;

struct Reader {
    std::string path;
    [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
        fail_input(config::echo(path) + ": " + pointer + ": " + what);
    }
    double number(const json& v, const std::string& ptr) const {
        if (!v.is_number()) fail(ptr, "expected a number, got " + type_of(v));
        const double d = v.get<double>();
        if (!std::isfinite(d) || std::fabs(d) > 1e9)
            fail(ptr, number_text(d) + " is not a usable number");
        return d;
    }
    std::array<double, 4> numbers(const json& v, const std::string& ptr, size_t n) const {
        if (!v.is_array() || v.size() != n)
            fail(ptr, "expected an array of " + std::to_string(n) + " numbers, got " +
                          (v.is_array() ? std::to_string(v.size()) + " elements" : type_of(v)));
        std::array<double, 4> out{0, 0, 0, 0};
        for (size_t i = 0; i < n; ++i)
            out[i] = number(v[i], ptr + "/" + std::to_string(i));
        return out;
    }
};

// The rotation of an orthonormal world-from-camera matrix as a unit quaternion (x, y, z, w)
// (Shepperd 1978: the largest of the four squares first, for precision).
std::array<double, 4> quaternion_of(const Mat4& m) {
    auto e = [&](int r, int c) { return double(element(m, r, c)); };
    const double tr = e(0, 0) + e(1, 1) + e(2, 2);
    std::array<double, 4> q{};
    if (tr > 0) {
        const double s = 2 * std::sqrt(1 + tr);
        q = {(e(2, 1) - e(1, 2)) / s, (e(0, 2) - e(2, 0)) / s, (e(1, 0) - e(0, 1)) / s, s / 4};
    } else if (e(0, 0) > e(1, 1) && e(0, 0) > e(2, 2)) {
        const double s = 2 * std::sqrt(1 + e(0, 0) - e(1, 1) - e(2, 2));
        q = {s / 4, (e(0, 1) + e(1, 0)) / s, (e(0, 2) + e(2, 0)) / s, (e(2, 1) - e(1, 2)) / s};
    } else if (e(1, 1) > e(2, 2)) {
        const double s = 2 * std::sqrt(1 + e(1, 1) - e(0, 0) - e(2, 2));
        q = {(e(0, 1) + e(1, 0)) / s, s / 4, (e(1, 2) + e(2, 1)) / s, (e(0, 2) - e(2, 0)) / s};
    } else {
        const double s = 2 * std::sqrt(1 + e(2, 2) - e(0, 0) - e(1, 1));
        q = {(e(0, 2) + e(2, 0)) / s, (e(1, 2) + e(2, 1)) / s, s / 4, (e(1, 0) - e(0, 1)) / s};
    }
    return q;
}

} // namespace

Animation parse_camera_path(const std::string& text, const std::string& path, double fps) {
    const Reader r{path};
    const json j = parse_json_text(text, path, kMaxBytes, "camera path");
    if (!j.is_object()) r.fail("/", "expected an object, got " + type_of(j));
    double per_unit = 1; // seconds per unit of "time"
    for (const auto& item : j.items()) {
        const std::string& key = item.key();
        const json& v = item.value();
        if (key == "$schema") {
            if (!v.is_string()) r.fail("/$schema", "expected a string, got " + type_of(v));
        } else if (key == "times") {
            if (v != "seconds" && v != "frames")
                r.fail("/times",
                       "expected \"seconds\" or \"frames\", got " +
                           (v.is_string() ? config::echo(v.get<std::string>()) : type_of(v)));
            if (v == "frames") per_unit = 1 / fps;
        } else if (key != "keys") {
            r.fail("/" + config::echo(key), "unknown key (known: times, keys, $schema)");
        }
    }
    if (!j.contains("keys")) r.fail("/keys", "missing (the path's keyframes)");
    const json& keys = j["keys"];
    if (!keys.is_array() || keys.empty())
        r.fail("/keys", "expected a non-empty array of keyframes, got " +
                            (keys.is_array() ? std::string("an empty one") : type_of(keys)));
    if (keys.size() > kMaxCameraPathKeys)
        r.fail("/keys", std::to_string(keys.size()) + " keyframes, more than the limit of " +
                            std::to_string(kMaxCameraPathKeys));
    Channel move, turn;
    move.path = TrsPath::Translation;
    turn.path = TrsPath::Rotation;
    for (size_t i = 0; i < keys.size(); ++i) {
        const std::string p = "/keys/" + std::to_string(i);
        const json& k = keys[i];
        if (!k.is_object()) r.fail(p, "expected a keyframe object, got " + type_of(k));
        for (const auto& item : k.items())
            if (const std::string& key = item.key();
                key != "time" && key != "position" && key != "rotation" && key != "look_at")
                r.fail(p + "/" + config::echo(key),
                       "unknown key (known: time, position, rotation, look_at)");
        if (!k.contains("time")) r.fail(p + "/time", "missing");
        if (!k.contains("position")) r.fail(p + "/position", "missing");
        if (k.contains("rotation") == k.contains("look_at"))
            r.fail(p, "give exactly one of rotation (a quaternion) and look_at (a point)");
        const double written = r.number(k["time"], p + "/time"), t = written * per_unit;
        if (t < 0) r.fail(p + "/time", number_text(written) + " must be >= 0");
        if (i > 0 && !(t > move.times.back()))
            r.fail(p + "/time",
                   number_text(written) + " is not after the previous key's: times must increase");
        const std::array<double, 4> pos = r.numbers(k["position"], p + "/position", 3);
        std::array<double, 4> q{};
        if (k.contains("rotation")) {
            q = r.numbers(k["rotation"], p + "/rotation", 4);
            if (!(std::hypot(q[0], q[1], q[2]) + std::fabs(q[3]) > 1e-6))
                r.fail(p + "/rotation", "a zero quaternion is not a rotation");
        } else {
            const std::array<double, 4> at = r.numbers(k["look_at"], p + "/look_at", 3);
            const Vec3 eye{float(pos[0]), float(pos[1]), float(pos[2])};
            const Vec3 target{float(at[0]), float(at[1]), float(at[2])};
            const Vec3 d = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
            const float l = length(d);
            if (!(l > 1e-6f) || std::fabs(d[1]) / l > 0.9999f)
                r.fail(p + "/look_at", "the point must differ from the position and not lie "
                                       "straight above or below it (+Y is up)");
            q = quaternion_of(look_at(eye, target));
        }
        move.times.push_back(t);
        turn.times.push_back(t);
        move.values.insert(move.values.end(), pos.begin(), pos.begin() + 3);
        turn.values.insert(turn.values.end(), q.begin(), q.end());
    }
    Animation a;
    a.name = path;
    a.nodes.push_back(AnimNode{});
    a.camera_node = 0;
    a.channels = {std::move(move), std::move(turn)};
    return a;
}

Animation load_camera_path(const std::string& path, double fps) {
    return parse_camera_path(read_small_file(path, kMaxBytes, "camera path"), path, fps);
}

} // namespace ag::scene
