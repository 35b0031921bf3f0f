#pragma once
// The CLI's commands: each takes the parsed arguments and returns the exit code, or throws
// ag::Error (whose kind is the exit code: 2 config/arguments, 3 input data, 4 runtime).
#include "samples/cli/args.h"

namespace ag::cli {

int cmd_run(const Args& a);      // run_command.cpp
int cmd_plan(const Args& a);     // inspect_commands.cpp
int cmd_passes(const Args& a);   // inspect_commands.cpp
int cmd_schema(const Args& a);   // inspect_commands.cpp
int cmd_validate(const Args& a); // inspect_commands.cpp
int cmd_compare(const Args& a);  // compare_command.cpp
extern const char* const kCompareUsage;

} // namespace ag::cli
