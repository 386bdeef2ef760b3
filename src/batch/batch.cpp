#include "swimfit/batch/batch.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>

#include "swimfit/core/error.hpp"
#include "swimfit/core/json.hpp"
#include "swimfit/core/parallel.hpp"
#include "swimfit/core/text.hpp"

namespace swimfit {
namespace {

// RFC 4180 (CsvCell): quote a field holding a comma, quote or line break.
void AppendCsvField(fmt::memory_buffer& out, std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
    out.append(s);
    return;
  }
  out.append(CsvCell(s));
}

// Shortest text that reads back as the same double: output stays diffable
// and nothing is lost for regression checks.
void AppendNumber(fmt::memory_buffer& out, double x) {
  if (std::isnan(x)) return;  // empty field
  // The shortest text that reads back as x. Compiled, into the buffer
  // directly: a row has a dozen numbers, a run millions of rows.
  fmt::format_to(fmt::appender(out), FMT_COMPILE("{}"), x);
}

void AppendList(fmt::memory_buffer& out, const std::vector<double>& xs) {
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (i) out.push_back(';');
    AppendNumber(out, xs[i]);
  }
}

template <typename F>
std::vector<double> Map(const std::vector<Distribution>& ds, F f) {
  std::vector<double> out;
  for (const auto& d : ds) out.push_back(f(d));
  return out;
}

nlohmann::json Number(double x) {
  return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x);
}

}  // namespace

SetOutcome FitSet(const BatchItem& item, const BatchOptions& options) {
  SetOutcome o;
  o.index = item.index;
  o.id = item.id;
  for (const Record& r : item.records.records) {
    o.distances.push_back(r.distance_m);
    o.times.push_back(r.time_s);
  }
  if (!item.error.empty()) {
    o.reason = item.error;
    return o;
  }
  try {
    o.fit = CalibrateLean(options.spec, item.records, options.solver);
    if (options.monte_carlo) {
      MonteCarloOptions mc = *options.monte_carlo;
      mc.threads = 1;  // the batch is already parallel over sets
      o.monte_carlo = RunMonteCarlo(options.spec, item.records, mc, options.solver);
    }
    o.ok = true;
  } catch (const std::exception& e) {
    o.reason = e.what();
  }
  return o;
}

std::string BatchHeader(const BatchOptions& options) {
  if (options.format != BatchFormat::kCsv) return {};
  std::string h =
      "set,status,records,distances_m,times_s,b,Ve,r,E0,E0_lo,E0_hi,E0_on_bound,structure,cost,"
      "critical_time,predicted_times_s";
  if (options.monte_carlo) {
    h += ",mc_samples,mc_failed";
    for (const char* q : {"b", "Ve", "E0"}) {
      h += fmt::format(",{0}_p2.5,{0}_p50,{0}_p97.5,{0}_std", q);
    }
    h += ",predicted_time_p2.5,predicted_time_p50,predicted_time_p97.5,predicted_time_std";
  }
  return h + ",reason\n";
}

std::string FormatOutcome(const SetOutcome& o, const BatchOptions& options) {
  const FitSummary& f = o.fit;
  if (options.format == BatchFormat::kJsonLines) {
    nlohmann::json j;
    j["set"] = o.id;
    j["index"] = o.index;
    j["status"] = o.ok ? "ok" : "failed";
    nlohmann::json recs = nlohmann::json::array();
    for (std::size_t i = 0; i < o.distances.size(); ++i) {
      nlohmann::json r = {{"distance_m", o.distances[i]}, {"time_s", o.times[i]}};
      if (o.ok && i < f.predicted_times.size())
        r["predicted_time_s"] = Number(f.predicted_times[i]);
      recs.push_back(r);
    }
    j["records"] = recs;
    if (o.ok) {
      j.update({{"b", f.b},
                {"Ve", f.Ve},
                {"r", f.r},
                {"E0", f.E0},
                {"E0_interval", {f.E0_lo, f.E0_hi}},
                {"E0_on_bound", f.E0_on_bound},
                {"structure", f.structure},
                {"cost", f.cost},
                {"critical_time", f.critical_time}});
      if (o.monte_carlo) j["monte_carlo"] = nlohmann::json::parse(MonteCarloJson(*o.monte_carlo));
    } else {
      j["reason"] = o.reason;
    }
    return DumpJson(j, -1) + "\n";
  }
  fmt::memory_buffer out;
  const auto sep = [&] { out.push_back(','); };
  AppendCsvField(out, o.id);
  sep();
  out.append(std::string_view(o.ok ? "ok" : "failed"));
  sep();
  fmt::format_to(std::back_inserter(out), "{}", o.distances.size());
  sep();
  AppendList(out, o.distances);
  sep();
  AppendList(out, o.times);
  if (o.ok) {
    for (double x : {f.b, f.Ve, f.r, f.E0, f.E0_lo, f.E0_hi}) {
      sep();
      AppendNumber(out, x);
    }
    sep();
    out.append(std::string_view(f.E0_on_bound ? "true" : "false"));
    sep();
    AppendCsvField(out, f.structure);
    sep();
    AppendNumber(out, f.cost);
    sep();
    AppendNumber(out, f.critical_time);
    sep();
    AppendList(out, f.predicted_times);
  } else {
    out.append(std::string_view(",,,,,,,,,,,"));  // b .. predicted_times_s
  }
  if (options.monte_carlo) {
    if (o.monte_carlo) {
      const MonteCarloResult& mc = *o.monte_carlo;
      fmt::format_to(std::back_inserter(out), ",{},{}", mc.samples, mc.failed);
      for (const Distribution* d : {&mc.b, &mc.Ve, &mc.E0}) {
        for (double x : {d->p2_5, d->p50, d->p97_5, d->std}) {
          sep();
          AppendNumber(out, x);
        }
      }
      sep();
      AppendList(out, Map(mc.predicted_time, [](const Distribution& d) { return d.p2_5; }));
      sep();
      AppendList(out, Map(mc.predicted_time, [](const Distribution& d) { return d.p50; }));
      sep();
      AppendList(out, Map(mc.predicted_time, [](const Distribution& d) { return d.p97_5; }));
      sep();
      AppendList(out, Map(mc.predicted_time, [](const Distribution& d) { return d.std; }));
    } else {
      out.append(std::string_view(",,,,,,,,,,,,,,,,,,"));  // 2 + 12 + 4 fields
    }
  }
  sep();
  AppendCsvField(out, o.reason);
  out.push_back('\n');
  return fmt::to_string(out);
}

BatchSummary RunBatch(RecordSetStream& input, const BatchOptions& options, std::FILE* out,
                      const BatchProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const int workers = ResolveThreads(options.threads);
  const std::size_t chunk = std::max<std::size_t>(1, options.chunk);
  const auto write_failed = [&] {
    const int err = errno;
    throw Error(ErrorKind::kOutput, out == stdout ? "<stdout>" : "", 0,
                std::string("cannot write the batch output") +
                    (err ? std::string(": ") + std::strerror(err) : ""));
  };
  const auto write = [&](const std::string& text) {
    if (std::fwrite(text.data(), 1, text.size(), out) != text.size()) write_failed();
  };

  BatchSummary summary;               // fitted and failed: touched by the writing stage only
  std::size_t read_sets = 0;          // touched by the reading stage only
  std::atomic<double> fraction{0.0};  // of the input read, for progress
  write(BatchHeader(options));
  // An ordered pipeline: read a chunk of sets, fit its sets (in parallel
  // over chunks), write the chunks' rows in input order. Up to 4 chunks per
  // worker are in flight, so memory stays flat on any input size. An
  // exception (unreadable input, a failed write) cancels the pipeline and
  // is rethrown here.
  using Chunk = std::shared_ptr<std::vector<BatchItem>>;
  struct Rows {
    std::string text;
    std::size_t fitted = 0, failed = 0;
  };
  const auto read = [&](tbb::flow_control& control) -> Chunk {
    auto items = std::make_shared<std::vector<BatchItem>>();
    BatchItem item;
    while (items->size() < chunk && input.Next(&item)) items->push_back(std::move(item));
    fraction.store(items->size() < chunk ? 1.0 : input.fraction());
    read_sets += items->size();
    if (items->empty()) control.stop();
    return items;
  };
  const auto fit = [&](const Chunk& items) {
    Rows rows;
    for (const BatchItem& item : *items) {
      const SetOutcome o = FitSet(item, options);
      (o.ok ? rows.fitted : rows.failed)++;
      rows.text += FormatOutcome(o, options);
    }
    return std::make_shared<Rows>(std::move(rows));
  };
  const auto emit = [&](const std::shared_ptr<Rows>& rows) {
    write(rows->text);
    summary.fitted += rows->fitted;
    summary.failed += rows->failed;
    if (progress) {
      BatchSummary now = summary;
      now.read = now.fitted + now.failed;
      now.seconds = elapsed();
      progress(now, fraction.load());
    }
  };
  tbb::task_arena arena(workers);
  arena.execute([&] {
    tbb::parallel_pipeline(
        4 * static_cast<std::size_t>(workers),
        tbb::make_filter<void, Chunk>(tbb::filter_mode::serial_in_order, read) &
            tbb::make_filter<Chunk, std::shared_ptr<Rows>>(tbb::filter_mode::parallel, fit) &
            tbb::make_filter<std::shared_ptr<Rows>, void>(tbb::filter_mode::serial_in_order, emit));
  });
  if (std::fflush(out) != 0) write_failed();
  summary.read = read_sets;
  summary.seconds = elapsed();
  return summary;
}

}  // namespace swimfit
