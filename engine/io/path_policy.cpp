#include "engine/io/path_policy.h"

#include <algorithm>
#include <cstdlib>

namespace ag {

bool outside_paths_allowed() {
    const char* e = std::getenv("AFTERGLOW_ALLOW_OUTSIDE_PATHS");
    return e && std::string(e) == "1";
}

std::string path_policy_violation(const std::filesystem::path& dir, const std::string& name,
                                  const std::string& owner) {
    namespace fs = std::filesystem;
    if (outside_paths_allowed()) return {};
    const fs::path p(name);
    if (p.is_absolute() || p.has_root_name() || p.has_root_directory())
        return " is an absolute path";
    if (const fs::path n = p.lexically_normal(); !n.empty() && *n.begin() == "..")
        return " climbs out of the " + owner + "'s directory";
    // weakly_canonical resolves every symlink of the part that exists, so a link anywhere
    // on the way counts where it points. Where it cannot (a folder that may not be read),
    // the lexical checks above stand and opening the file will say what is wrong.
    std::error_code ec;
    const fs::path base = fs::weakly_canonical(fs::absolute(dir.empty() ? "." : dir, ec), ec);
    if (ec) return {};
    const fs::path target = fs::weakly_canonical(base / p, ec);
    if (ec) return {};
    const auto [b, t] = std::mismatch(base.begin(), base.end(), target.begin(), target.end());
    if (b != base.end())
        return " resolves through a symlink to a file outside the " + owner + "'s directory";
    return {};
}

} // namespace ag
