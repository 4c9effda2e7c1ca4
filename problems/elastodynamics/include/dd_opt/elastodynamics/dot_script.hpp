#pragma once
/// @file
/// Importer for the original DOT code's text scripts (`key values…` per line, any order).
/// The keys, defaults and the bugs fixed on import are listed in docs/scene-format.md.

#include "dd_opt/elastodynamics/scene.hpp"

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace dd_opt::elastodynamics {

/// Maps an original `timeStepper` name to ours: DOT→dot, Newton→pn, LBFGS→lbfgs-pd, LBFGSH→lbfgs-h,
/// LBFGSHI→lbfgs-hi, LBFGSJH→lbfgs-jh, GSDD→gsdd, ADMM→admm-pd, ADMMDD→admm-dd, and the misspelt
/// ADMMPD→admm-pd (the original does not know ADMMPD and silently runs Newton). Returns an
/// empty view for an unknown name. Each maps to one of methods() (scene.hpp).
std::string_view method_from_dot_stepper(std::string_view stepper);
/// The `timeStepper` names method_from_dot_stepper knows (ADMMPD included).
std::vector<std::string_view> dot_stepper_names();

/// Reads an original script into a validated Scene.
///
/// `shape input <path>`: the mesh is looked up by its file name in `mesh_dir` (the scripts name
/// paths inside the original repository); a missing mesh is an error naming both the script's path
/// and the directory. Every error is a SceneError whose message starts with `script:line:`.
/// Deviations from the original that do not stop the import (missing `energy`, `timeStepper` or
/// `script`; `ADMMPD`; a subdomain count below 2 turned into 4, …) are appended to `warnings`
/// (if given), each as `script:line: message` (`script: message` when no line is involved).
Scene import_dot_script(const std::filesystem::path& script, const std::filesystem::path& mesh_dir,
                        std::vector<std::string>* warnings = nullptr);

/// Same from text; `source` names the script in messages and gives the scene's name (its stem).
Scene import_dot_script_text(std::string_view text, std::string_view source,
                             const std::filesystem::path& mesh_dir, std::vector<std::string>* warnings = nullptr);

}  // namespace dd_opt::elastodynamics
