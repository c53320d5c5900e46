#pragma once
// The files of an earlier scan or dry run that gantryd reads back: a reference scan's report.json (QC),
// a scan's plan.json (resume) and a dry-run folder's run.json. Each is an input like any other: a
// malformed file is refused with an InputError naming the file, the field and what was expected.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gantry::daemon {

// The material spec (`material.spec`) of a simulated scan's report, whose truth can then be shown
// beside a QC verdict; nullopt for a scan of a real part (no `seeds.simulation`).
std::optional<std::string> simulated_material_spec(const nlohmann::json& report, const std::string& where);

// Refuses to resume a scan whose saved plan (`poses`) is not the one the gantry and model plan now.
void require_same_poses(const nlohmann::json& saved_plan, const nlohmann::json& planned_poses, const std::string& where);

// The file names an earlier dry run listed in its run.json (`files`): plain names only, no folders.
std::vector<std::string> earlier_run_files(const nlohmann::json& run_marker, const std::string& where);

}  // namespace gantry::daemon
