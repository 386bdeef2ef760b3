// Fuzzes the fit-JSON reader of `swimfit plan/simulate --fit FILE`:
// LoadModel() with only fit_path set (src/cli/model_source.cpp; the parser
// itself, ReadFitJson, is file-local there).
//
// Expected rejection: InputError(kSpec, path, line) with a line in the file.
// Oracle: the reader accepts exactly when the text is JSON with a "model"
// object whose a, b and E0 are numbers, finite and positive, and then returns
// those three values (checked with a parse of our own, by nlohmann::json; a
// number too large for a double, which nlohmann reports as out_of_range, is
// not JSON the reader can use: it must reject it as well).
//
// Known finding: ReadFitJson catches only nlohmann's parse_error, so such a
// number escapes as json::out_of_range (the CLI: "internal error", exit 1).
// With SWIMFIT_FUZZ_KNOWN=fit-json-out-of-range in the environment that
// exception counts as a rejection, to fuzz on past it.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "fuzz_support.hpp"
#include "model_source.hpp"
#include "swimfit/io/error.hpp"

namespace {

using swimfit::fuzz::Finding;

// a, b, E0 as the reader should find them, or nullopt if it should reject.
std::optional<swimfit::ModelParameters> Expected(const std::string& text) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error&) {
    return std::nullopt;
  } catch (const nlohmann::json::out_of_range&) {
    return std::nullopt;
  }
  if (!doc.is_object()) return std::nullopt;
  const auto model = doc.find("model");
  if (model == doc.end() || !model->is_object()) return std::nullopt;
  double v[3];
  const char* keys[3] = {"a", "b", "E0"};
  for (int i = 0; i < 3; ++i) {
    const auto it = model->find(keys[i]);
    if (it == model->end() || !it->is_number()) return std::nullopt;
    v[i] = it->get<double>();
    if (!(std::isfinite(v[i]) && v[i] > 0.0)) return std::nullopt;
  }
  swimfit::ModelParameters p;
  p.a = v[0];
  p.b = v[1];
  p.E0 = v[2];
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto& scratch = swimfit::fuzz::Scratch::Get("fit_json");
  const std::string path = scratch.Write("fit.json", data, size);
  const std::string text(reinterpret_cast<const char*>(data), size);
  swimfit::cli::ModelSource source;
  source.fit_path = path;
  std::optional<swimfit::cli::LoadedModel> loaded;
  const int fd = swimfit::fuzz::LowestFreeFd();
  try {
    loaded = swimfit::cli::LoadModel(source);
  } catch (const swimfit::InputError& e) {
    swimfit::fuzz::CheckInputError(e, swimfit::InputKind::kSpec, path,
                                   swimfit::fuzz::LineBound(text), "LoadModel(--fit)");
  } catch (const nlohmann::json::out_of_range& e) {
    if (!swimfit::fuzz::Known("fit-json-out-of-range")) {
      swimfit::fuzz::UnexpectedException("LoadModel(--fit)", e);
    }
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("LoadModel(--fit)", e);
  }
  if (swimfit::fuzz::LowestFreeFd() != fd) Finding("LoadModel(--fit) leaked file descriptor %d", fd);
  const auto expected = Expected(text);
  if (expected.has_value() != loaded.has_value()) {
    Finding("LoadModel(--fit) %s a fit JSON that the oracle %s", loaded ? "accepted" : "rejected",
            expected ? "accepts" : "rejects");
  }
  if (loaded) {
    const auto& m = loaded->model;
    if (m.a != expected->a || m.b != expected->b || m.E0 != expected->E0) {
      Finding("LoadModel(--fit) read a=%.17g b=%.17g E0=%.17g, the oracle a=%.17g b=%.17g "
              "E0=%.17g",
              m.a, m.b, m.E0, expected->a, expected->b, expected->E0);
    }
    if (loaded->description != path || loaded->inputs.size() != 1 || loaded->inputs[0] != path) {
      Finding("LoadModel(--fit): description '%s', %zu inputs", loaded->description.c_str(),
              loaded->inputs.size());
    }
  }
  return 0;
}
