#include "engine/config/shipped_config.h"

#include "engine/base/error.h"
#include "engine/shipped/shipped.h"

namespace ag::shipped {

config::GraphConfig load_config(const std::string& name) {
    const auto text = config_text(name);
    if (!text) {
        std::string names;
        for (const File& f : configs())
            names += std::string(names.empty() ? "" : ", ") + f.name;
        fail_config("no shipped graph config '" + name + "' (shipped: " + names + ")");
    }
    return config::parse(std::string(*text), "afterglow:graph-configs/" + name);
}

} // namespace ag::shipped
