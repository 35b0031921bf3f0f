#pragma once
// The shipped graph configs (engine/shipped), parsed: the engine layer's side of them.
#include "engine/config/config.h"

#include <string>

namespace ag::shipped {

// A shipped graph config by file name ("default.json"), parsed; its path in messages is
// "afterglow:graph-configs/<name>". Throws ag::Error (Config) when no config has that name.
config::GraphConfig load_config(const std::string& name);

} // namespace ag::shipped
