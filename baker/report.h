// The JSON report of a bake (--report): what was baked, how, how long it took and how far it is from the answer.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "run_bake.h"
#include "run_render.h"

namespace shbake {

/// The report of a finished bake; every key, its unit and its definition: docs/REPORT.md.
nlohmann::json bake_report(const BakeJob& job, const BakeOutcome& outcome);

/// The report of a finished `shbake render` (docs/REPORT.md).
nlohmann::json render_report(const RenderJob& job, const RenderOutcome& outcome);

/// Writes the report atomically (a temporary file renamed into place).
void write_bake_report(const std::string& path, const nlohmann::json& report);

}  // namespace shbake
