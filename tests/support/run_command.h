#pragma once
// Runs a program as a user would (through the shell), for the CLI tests: the exit code and
// everything it printed, stdout and stderr together.
#include <cstdio>
#include <string>
#include <vector>

#include <sys/wait.h>

namespace ag::test {

struct CommandResult {
    int status = -1; // exit code; -1 if the process died of a signal
    std::string out; // stdout and stderr together
};

inline CommandResult run_command(const std::string& command) {
    CommandResult r;
    FILE* f = ::popen((command + " 2>&1").c_str(), "r");
    if (!f) return r;
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;)
        r.out.append(buf, n);
    const int st = ::pclose(f);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

// Single-quoted for the shell, whatever the argument holds.
inline std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char c : s)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// The afterglow CLI (AG_CLI_PATH, set by the test build) with these arguments.
inline CommandResult run_cli(const std::vector<std::string>& args) {
    std::string cmd = shell_quote(AG_CLI_PATH);
    for (const std::string& a : args)
        cmd += " " + shell_quote(a);
    return run_command(cmd);
}

} // namespace ag::test
