// `shbake render`: its options, its checks and its run (progress bar, summary, report), for the command line.
#pragma once

#include <atomic>
#include <string>

#include <CLI/CLI.hpp>

#include "light_options.h"
#include "run_render.h"

namespace shbake {

/// What the render command line holds besides the job itself.
struct RenderCli {
  RenderJob job;
  std::string camera, size = "256x256", tone = "aces", light_paths = "sobol";
  std::string report_path;
  LightCli lights;
  bool no_preview = false, quiet = false;
  CLI::Option* paths_opt = nullptr;
  CLI::Option* preview_opt = nullptr;
};

/// Registers the render's options on `app`, bound to the job's fields (whose defaults are the job's).
void add_render_options(CLI::App& app, RenderCli& o);

/// Checks what CLI11 cannot and completes the job: 0, or 2 with a message for a bad argument.
int finish_render_job(RenderCli& o);

/// Runs a parsed render: 0 done, 1 a bad input or a failure, 130 interrupted (nothing written).
/// `interrupted` is polled between windows of batches (the caller's Ctrl-C handler sets it).
int run_render_command(const RenderCli& o, const std::atomic<bool>& interrupted);

}  // namespace shbake
