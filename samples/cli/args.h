#pragma once
// Command-line parsing for the afterglow CLI: each command declares its own flags and
// options, so an unknown option is caught against that command's list and `--help` prints
// that command's usage.
#include <map>
#include <string>
#include <vector>

namespace ag::cli {

struct CommandSpec {
    std::string name;
    std::string usage;                 // the usage lines, then a description of the options
    std::vector<std::string> flags;    // take no value
    std::vector<std::string> options;  // take one value
    std::vector<std::string> repeated; // options that may be given more than once
};

// Every command (lut has its own parser, lut_commands.h; it is listed here for help text).
const std::vector<CommandSpec>& command_specs();
const CommandSpec* find_command(const std::string& name);
// The overview: every command's usage lines, the defaults and the exit codes.
std::string global_usage();

struct Args {
    std::string command;
    std::map<std::string, std::string> values;                // flags hold "1"
    std::map<std::string, std::vector<std::string>> repeated; // in the order given
    std::vector<std::string> sets;                            // --set, in order
    std::vector<std::string> positional;
    bool has(const std::string& k) const { return values.count(k) > 0 || repeated.count(k) > 0; }
    std::string get(const std::string& k, const std::string& d = "") const {
        auto it = values.find(k);
        return it == values.end() ? d : it->second;
    }
    std::vector<std::string> all(const std::string& k) const {
        auto it = repeated.find(k);
        return it == repeated.end() ? std::vector<std::string>{} : it->second;
    }
};

// argv[1] is the command. Throws ag::Error (Config) for an unknown command or option, a
// missing value, or a single-valued option given twice.
Args parse_args(int argc, char** argv);

} // namespace ag::cli
