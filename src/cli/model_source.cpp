#include "model_source.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/input_file.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"

namespace fs = std::filesystem;

namespace swimfit::cli {
namespace {

// model.a, model.b, model.E0 of a `swimfit fit --json` document.
ModelParameters ReadFitJson(const std::string& path) {
  const std::string text = ReadInputFile(path, InputKind::kSpec);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // The line of the byte where parsing stopped.
    int line = 1;
    for (std::size_t i = 0; i < text.size() && i + 1 < e.byte; ++i) line += text[i] == '\n';
    throw InputError(InputKind::kSpec, path, line,
                     std::string("not JSON (as written by swimfit fit --json): ") + e.what());
  }
  ModelParameters p;
  const auto model = doc.find("model");
  if (model == doc.end() || !model->is_object()) {
    throw InputError(InputKind::kSpec, path, 0,
                     "no \"model\" object: give the JSON that `swimfit fit --json` writes");
  }
  auto get = [&](const char* key) {
    const auto it = model->find(key);
    if (it == model->end() || !it->is_number()) {
      throw InputError(InputKind::kSpec, path, 0,
                       fmt::format("model.{} is missing or not a number", key));
    }
    return it->get<double>();
  };
  p.a = get("a");
  p.b = get("b");
  p.E0 = get("E0");
  CheckModelParameters(p, InputKind::kSpec, path, "model.");
  return p;
}

}  // namespace

void AddModelOptions(CLI::App* cmd, ModelSource& source) {
  cmd->add_option("--spec", source.spec_path, "fit spec (fits/*.toml): calibrate, then use it");
  cmd->add_option("--fit", source.fit_path, "the JSON `swimfit fit --json` wrote");
  cmd->add_option("--a", source.a, "drag coefficient a (1/m), with --b and --E0");
  cmd->add_option("--b", source.b, "maximal propulsive force b (N/kg)");
  cmd->add_option("--E0", source.E0, "anaerobic energy store E0 (J/kg)");
}

LoadedModel LoadModel(const ModelSource& s) {
  const bool explicit_values = s.a || s.b || s.E0;
  const int sources = !s.spec_path.empty() + !s.fit_path.empty() + explicit_values;
  if (sources != 1) {
    throw InputError(InputKind::kUsage, "", 0,
                     sources == 0 ? "give the model: --spec FILE.toml, --fit FILE.json, or --a "
                                    "--b --E0"
                                  : "give the model one way only: --spec, --fit, or --a --b --E0");
  }
  LoadedModel out;
  if (!s.spec_path.empty()) {
    const FitSpec spec = ReadSpec(s.spec_path);
    FitSpec quick = spec;
    // The plan needs a, b and E0 only: skip the grid, reference and plans.
    quick.grid_step.reset();
    quick.reference_E0.reset();
    quick.plan_times.clear();
    const FitResult fit = Calibrate(quick, ReadRecords(spec.records_path));
    out.model = fit.model;
    out.description = s.spec_path + " (calibrated on " + spec.records_path + ")";
    out.inputs = {spec.path, spec.records_path};
  } else if (!s.fit_path.empty()) {
    out.model = ReadFitJson(s.fit_path);
    out.description = s.fit_path;
    out.inputs = {s.fit_path};
  } else {
    if (!s.b || !s.E0) {
      throw InputError(InputKind::kUsage, "", 0,
                       "--b and --E0 are both needed (--a defaults to 0.32)");
    }
    out.model = ModelParameters{s.a.value_or(0.32), *s.b, *s.E0};
    CheckModelParameters(out.model, InputKind::kUsage, "", "--");
    out.description = "given on the command line";
  }
  return out;
}

void RequireInRange(const Range& range, double value, std::string_view option) {
  const std::string reason = OutOfRange(range, value, option);
  if (!reason.empty()) throw InputError(InputKind::kUsage, "", 0, reason);
}

double ParseTimeOption(const std::string& text, const std::string& option) {
  try {
    return ParseTime(text);
  } catch (const std::invalid_argument& e) {
    throw InputError(InputKind::kUsage, "", 0, option + ": " + e.what());
  }
}

}  // namespace swimfit::cli
