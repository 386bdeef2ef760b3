// `swimfit predict`: race times from a swimmer's records by the rules of
// thumb (calibration/baselines.hpp), each fitted to all the records given.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "model_source.hpp"
#include "swimfit/calibration/baselines.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/json.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/records.hpp"

namespace swimfit::cli {
namespace {

struct PredictCommandOptions {
  std::string records_path;
  std::string method;  // empty: all three
  std::vector<double> distances{50, 100, 200, 400, 800, 1500};
  double drag = 0.32;
  bool json = false;
};

const char* const kMethods[] = {"riegel", "critical-speed", "energy-balance"};

// Predicted time (s) at `d` by the named rule, with the rule's parameters.
struct MethodFit {
  std::string method;
  nlohmann::json parameters;
  std::string summary;  // the parameters in words
  std::vector<double> times;
};

MethodFit FitMethod(const std::string& method, const std::vector<Record>& records,
                    const std::vector<double>& distances, double drag) {
  MethodFit out;
  out.method = method;
  std::function<double(double)> predict;
  if (method == "riegel") {
    const RiegelFit f = FitRiegel(records);
    out.parameters = {{"c", f.c}, {"k", f.k}};
    out.summary = fmt::format("T = {:.4g} * D^{:.4f}", f.c, f.k);
    predict = [f](double d) { return f.Predict(d); };
  } else if (method == "critical-speed") {
    const CriticalSpeedFit f = FitCriticalSpeed(records);
    out.parameters = {{"critical_speed", f.critical_speed},
                      {"critical_speed_pace_per_100", 100.0 / f.critical_speed},
                      {"d_prime", f.d_prime}};
    out.summary = fmt::format("CS = {:.4f} m/s ({} per 100 m), D' = {:.2f} m", f.critical_speed,
                              FormatRaceTime(100.0 / f.critical_speed), f.d_prime);
    predict = [f](double d) { return f.Predict(d); };
  } else {
    const EnergyBalanceFit f = FitEnergyBalance(records, drag);
    out.parameters = {{"a", f.a}, {"sigma", f.sigma}, {"E0", f.E0}, {"t0", f.t0}};
    out.summary = fmt::format("a = {:g} /m, sigma = {:.4f} W/kg, E0 = {:.2f} J/kg, t0 = {:.3f} s",
                              f.a, f.sigma, f.E0, f.t0);
    predict = [f](double d) { return f.Predict(d); };
  }
  for (double d : distances) out.times.push_back(predict(d));
  return out;
}

int RunPredict(const PredictCommandOptions& o) {
  std::vector<std::string> methods;
  if (o.method.empty()) {
    methods.assign(std::begin(kMethods), std::end(kMethods));
  } else if (std::find(std::begin(kMethods), std::end(kMethods), o.method) != std::end(kMethods)) {
    methods.push_back(o.method);
  } else {
    throw Error(ErrorKind::kUsage, "", 0,
                "unknown --method '" + ToPrintableLine(o.method) +
                    "': want riegel, critical-speed or energy-balance");
  }
  RequireInRange(kDragRange, o.drag, "--drag");
  for (double d : o.distances) RequireInRange(kDistanceRange, d, "--distances");
  const RecordSet records = ReadRecords(o.records_path);
  for (const auto& r : records.records) {
    if (r.set != records.records.front().set) {
      throw Error(ErrorKind::kRecords, records.path, r.line,
                  "the file holds more than one record set; predict takes one");
    }
  }
  std::vector<MethodFit> fits;
  for (const auto& m : methods) {
    try {
      fits.push_back(FitMethod(m, records.records, o.distances, o.drag));
    } catch (const std::invalid_argument& e) {
      throw Error(ErrorKind::kRecords, records.path, 0, m + ": " + e.what());
    }
  }

  std::string out;
  if (o.json) {
    nlohmann::json doc;
    doc["records_file"] = records.path;
    nlohmann::json arr = nlohmann::json::array();
    for (const auto& f : fits) {
      nlohmann::json preds = nlohmann::json::array();
      for (std::size_t i = 0; i < o.distances.size(); ++i) {
        nlohmann::json p = {{"distance_m", o.distances[i]},
                            {"predicted_time", f.times[i]},
                            {"pace_per_100", 100.0 * f.times[i] / o.distances[i]}};
        // The swimmer's own time there, when the records have one.
        if (const Record* r = records.Find(o.distances[i])) p["record_time"] = r->time_s;
        preds.push_back(p);
      }
      arr.push_back({{"method", f.method}, {"parameters", f.parameters}, {"predictions", preds}});
    }
    doc["methods"] = arr;
    out = DumpJson(doc, 2) + "\n";
  } else {
    out = fmt::format("Predictions from {} ({} records), rules of thumb fitted to all of them\n",
                      ToPrintableLine(records.path), records.records.size());
    for (const auto& f : fits) out += fmt::format("  {:<15} {}\n", f.method, f.summary);
    out += fmt::format("\n  {:>10}", "distance");
    for (const auto& f : fits) out += fmt::format(" {:>16}", f.method);
    out += fmt::format(" {:>12}\n", "record");
    for (std::size_t i = 0; i < o.distances.size(); ++i) {
      out += fmt::format("  {:>8g} m", o.distances[i]);
      for (const auto& f : fits) out += fmt::format(" {:>16}", FormatRaceTime(f.times[i]));
      const Record* r = records.Find(o.distances[i]);
      out += fmt::format(" {:>12}\n", r ? FormatRaceTime(r->time_s) : std::string("-"));
    }
    out +=
        "\nThese rules know nothing of pacing, starts, turns or pools: they fit a curve "
        "through the\nrecords given and extrapolate it.\n";
  }
  WriteStdout(out);
  return kExitOk;
}

}  // namespace

Command AddPredictCommand(CLI::App& app) {
  auto o = std::make_shared<PredictCommandOptions>();
  CLI::App* sub =
      app.add_subcommand("predict",
                         "predict race times from a swimmer's records by Riegel's power law, the "
                         "critical-speed line and the steady energy balance");
  sub->add_option("--records", o->records_path, "record file (CSV, one set)")->required();
  sub->add_option("--method", o->method,
                  "riegel, critical-speed or energy-balance; default: all three");
  sub->add_option("--distances", o->distances, "distances to predict (m), default 50 ... 1500")
      ->delimiter(',');
  sub->add_option("--drag", o->drag, "energy balance: drag coefficient a (1/m), default 0.32");
  sub->add_flag("--json", o->json, "print one JSON document instead of the table");
  return Command{sub, [o] { return RunPredict(*o); }};
}

}  // namespace swimfit::cli
