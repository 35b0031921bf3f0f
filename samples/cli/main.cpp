// afterglow: the command-line front end. See DESIGN.md "The CLI" for the contract:
// exit 0 done, 2 bad config or arguments, 3 bad input data, 4 no device or runtime failure.
// One file per idea: args (parsing, usage), scene_input (what a command runs on),
// run_command, inspect_commands (plan, passes, schema, validate), lut_commands.
#include "engine/config/cli_values.h"
#include "engine/base/error.h"
#include "samples/cli/args.h"
#include "samples/cli/commands.h"
#include "samples/cli/lut_commands.h"

#include <iostream>
#include <string>

using namespace ag;

int main(int argc, char** argv) {
    try {
        if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "help")) {
            std::cout << cli::global_usage();
            return 0;
        }
        if (argc >= 2 && std::string(argv[1]) == "lut") {
            for (int i = 2; i < argc; ++i)
                if (std::string(argv[i]) == "--help") {
                    std::cout << cli::find_command("lut")->usage;
                    return 0;
                }
            return cli::lut_command(argc, argv);
        }
        const cli::Args a = cli::parse_args(argc, argv);
        if (a.has("--help")) {
            std::cout << cli::find_command(a.command)->usage;
            return 0;
        }
        if (a.command == "run") return cli::cmd_run(a);
        if (a.command == "plan") return cli::cmd_plan(a);
        if (a.command == "passes") return cli::cmd_passes(a);
        if (a.command == "validate") return cli::cmd_validate(a);
        if (a.command == "compare") return cli::cmd_compare(a);
        return cli::cmd_schema(a);
    } catch (const Error& e) {
        std::cerr << "afterglow: error: " << config::printable_message(e.what()) << "\n";
        return e.exit_code();
    } catch (const std::exception& e) {
        std::cerr << "afterglow: internal error: " << config::printable_message(e.what()) << "\n";
        return 4;
    }
}
