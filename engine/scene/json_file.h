#pragma once
// Small JSON files written by hand (the camera file, the camera path): read with a cap on
// their size, repeated keys refused, comments allowed, and syntax errors as
// "<path>:<line>:<col>: JSON syntax error: ..." (ag::Error, InputData).
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

namespace ag::scene {

// `what` names the kind of file in messages ("camera file").
nlohmann::json parse_json_text(const std::string& text, const std::string& path, size_t max_bytes,
                               const std::string& what);
// The file's text, at most max_bytes + 1 of it (so an endless stream still ends).
std::string read_small_file(const std::string& path, size_t max_bytes, const std::string& what);

} // namespace ag::scene
