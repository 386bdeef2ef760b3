// Fuzzes the fit-JSON reader of `swimfit plan/simulate --fit FILE`:
// ParseFitModel (io/fit_json.hpp) on the bytes as they are.
//
// Expected rejection: Error(kSpec, path, line) with a line in the text.
// Oracle: the reader accepts exactly when the text is JSON with a "model"
// object whose a, b and E0 are numbers within their documented ranges
// (core/limits.hpp), and then returns those three values (checked with a
// parse of our own, by nlohmann::json; a number too large for a double,
// which nlohmann reports as out_of_range, is not JSON the reader can use).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "fuzz_support.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/io/fit_json.hpp"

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
  const swimfit::Range ranges[3] = {swimfit::kDragRange, swimfit::kForceRange,
                                    swimfit::kEnergyRange};
  for (int i = 0; i < 3; ++i) {
    const auto it = model->find(keys[i]);
    if (it == model->end() || !it->is_number()) return std::nullopt;
    v[i] = it->get<double>();
    if (!ranges[i].Contains(v[i])) return std::nullopt;
  }
  swimfit::ModelParameters p;
  p.a = v[0];
  p.b = v[1];
  p.E0 = v[2];
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = "fuzz/fit.json";
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<swimfit::ModelParameters> loaded;
  try {
    loaded = swimfit::ParseFitModel(text, path);
  } catch (const swimfit::Error& e) {
    swimfit::fuzz::CheckInputError(e, swimfit::ErrorKind::kSpec, path,
                                   swimfit::fuzz::LineBound(text), "ParseFitModel");
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("ParseFitModel", e);
  }
  const auto expected = Expected(text);
  if (expected.has_value() != loaded.has_value()) {
    Finding("ParseFitModel %s a fit JSON that the oracle %s", loaded ? "accepted" : "rejected",
            expected ? "accepts" : "rejects");
  }
  if (loaded) {
    const auto& m = *loaded;
    if (m.a != expected->a || m.b != expected->b || m.E0 != expected->E0) {
      Finding("ParseFitModel read a=%.17g b=%.17g E0=%.17g, the oracle a=%.17g b=%.17g E0=%.17g",
              m.a, m.b, m.E0, expected->a, expected->b, expected->E0);
    }
  }
  return 0;
}
