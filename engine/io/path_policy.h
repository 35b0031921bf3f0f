#pragma once
// The path policy for files that other files name (a config's LUT, a glTF file's buffers
// and images; docs/graph-format.md, docs/scene-input.md): relative to the naming file and
// inside its directory, so a file from elsewhere cannot make afterglow read /etc/passwd or
// ../../secret (and quote it in a parse error). AFTERGLOW_ALLOW_OUTSIDE_PATHS=1 lifts it
// for files one trusts.
#include <filesystem>
#include <string>

namespace ag {

// AFTERGLOW_ALLOW_OUTSIDE_PATHS=1 in the environment.
bool outside_paths_allowed();

// Why `name`, as written in a file in directory `dir` ("" for the current one), breaks the
// policy: " is an absolute path", " climbs out of the <owner>'s directory", or, symlinks
// resolved (a link inside the directory to /etc/passwd is outside), " resolves through a
// symlink to a file outside the <owner>'s directory". Empty when it keeps to the policy or
// the policy is lifted. Says nothing about whether the file exists.
std::string path_policy_violation(const std::filesystem::path& dir, const std::string& name,
                                  const std::string& owner);

} // namespace ag
