// The dering command (shdering, shbake dering): its options, its run over one baked file and its printed summary.
//
// The core (sh_dering.h) never prints; this is the command around it, which checks the paths,
// deringes every point of IN, writes OUT atomically and prints what changed (stdout) or what went
// wrong (stderr). Exit status: 0 done, 1 a file could not be read, deringed or written, 2 bad
// arguments (what CLI11 returns for its own parse errors is CLI11's).
#pragma once

#include <string>

#include "sh_dering.h"

namespace CLI {
class App;
}

namespace shbake {

/// What the command's options fill in.
struct DeringCommandOptions {
  std::string in_path, out_path;  // a .ply (vertices) or .vdb (probes), and an output of the same kind
  DeringParams params;
  bool quiet = false;
  /// The name every message starts with ("shdering: 3 points, ..."); "shbake dering" for the subcommand.
  std::string program = "shdering";
};

/// What the command does, for a --help text ("shdering: " in front of it is shdering's).
inline constexpr const char* kDeringCommandDescription =
    "makes the SH radiance of every point of a baked .ply or .vdb non-negative, with the smallest\n"
    "L2 change of its coefficients (Sloan 2017; docs/DERINGING.md). Writes OUT atomically.";

/// Adds the command's arguments to `app` (shdering's App, or a subcommand of shbake's), bound to
/// `options`, which must outlive the parse: IN and OUT (positional, required),
/// --directions-per-coefficient, --threads and --quiet/-q.
void add_dering_options(CLI::App& app, DeringCommandOptions& options);

/// Runs the command on parsed options: checks that IN is a .ply or .vdb and OUT of its kind (else
/// exit 2), deringes, writes OUT and prints the summary unless quiet (exit 0), or prints
/// "<program>: error: <what>" on stderr and returns 1, leaving no OUT behind.
int run_dering_command(const DeringCommandOptions& options);

/// The whole shdering program: parses argv (--help and usage errors as CLI11 handles them), then
/// run_dering_command.
int dering_main(int argc, char** argv);

}  // namespace shbake
