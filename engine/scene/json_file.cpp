#include "engine/scene/json_file.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/base/json_depth.h"
#include "engine/base/json_messages.h"

#include <filesystem>
#include <fstream>

namespace ag::scene {

nlohmann::json parse_json_text(const std::string& text, const std::string& path, size_t max_bytes,
                               const std::string& what) {
    using nlohmann::json;
    // The cap keeps a hostile file (a megabyte of '[') away from the parser's recursion.
    if (text.size() > max_bytes)
        fail_input(path + ": too large for a " + what + " (more than " + std::to_string(max_bytes) +
                   " bytes)");
    // nlohmann keeps the last of a repeated key silently (json_depth.h); configs and glTF
    // files refuse them too.
    if (const config::DuplicateKey d = config::first_duplicate_key(text); d.at != std::string::npos)
        fail_input(config::echo(path) + ":" + config::duplicate_key_message(text, d));
    try {
        return json::parse(text, nullptr, true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
        // e.byte is one past the last character read: the position of the error.
        std::string msg = e.what();
        const size_t colon = msg.find(": ", msg.find("parse error"));
        if (colon != std::string::npos) msg = msg.substr(colon + 2);
        fail_input(path + ":" + config::line_column(text, e.byte ? e.byte - 1 : 0) +
                   ": JSON syntax error: " + msg);
    } catch (const json::exception& e) {
        // Number overflow (1e999) has no position; the message says which literal.
        std::string msg = e.what();
        const size_t bracket = msg.find("] ");
        if (bracket != std::string::npos) msg = msg.substr(bracket + 2);
        fail_input(path + ": JSON error: " + msg);
    }
}

std::string read_small_file(const std::string& path, size_t max_bytes, const std::string& what) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        fail_input(path + ": is a directory, not a " + what);
    std::ifstream in(path, std::ios::binary);
    if (!in) fail_input(path + ": cannot open " + what);
    // Read one byte past the cap, so an endless stream (/dev/zero) still ends.
    std::string text(max_bytes + 1, '\0');
    in.read(text.data(), std::streamsize(text.size()));
    if (in.bad()) fail_input(path + ": cannot read " + what);
    text.resize(size_t(in.gcount()));
    return text;
}

} // namespace ag::scene
