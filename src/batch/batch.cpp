#include "swimfit/batch/batch.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "swimfit/core/json.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/parallel.hpp"

namespace swimfit {
namespace {

// RFC 4180: quote a field holding a comma, quote or line break.
void AppendCsvField(fmt::memory_buffer& out, std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
    out.append(s);
    return;
  }
  out.push_back('"');
  for (char c : s) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

// Shortest text that reads back as the same double: output stays diffable
// and nothing is lost for regression checks.
void AppendNumber(fmt::memory_buffer& out, double x) {
  if (std::isnan(x)) return;  // empty field
  fmt::format_to(std::back_inserter(out), "{}", x);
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

nlohmann::json Number(double x) { return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x); }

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
    o.fit = SummarizeFit(Calibrate(options.spec, item.records, options.solver, Detail::kLean));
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
      if (o.ok && i < f.predicted_times.size()) r["predicted_time_s"] = Number(f.predicted_times[i]);
      recs.push_back(r);
    }
    j["records"] = recs;
    if (o.ok) {
      j.update({{"b", f.b}, {"Ve", f.Ve}, {"r", f.r}, {"E0", f.E0},
                {"E0_interval", {f.E0_lo, f.E0_hi}}, {"E0_on_bound", f.E0_on_bound},
                {"structure", f.structure}, {"cost", f.cost},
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
  const std::size_t workers = static_cast<std::size_t>(ResolveThreads(options.threads));
  const std::size_t chunk = std::max<std::size_t>(1, options.chunk);
  const std::size_t window = 4 * workers;  // chunks in flight

  struct Chunk {
    std::size_t seq = 0;
    std::vector<BatchItem> items;
  };
  struct Done {
    std::string text;
    std::size_t fitted = 0, failed = 0;
  };
  std::mutex m;
  std::condition_variable cv_work, cv_done, cv_space;
  std::deque<Chunk> work;
  std::map<std::size_t, Done> done;
  std::size_t pushed = 0, written = 0;
  bool input_done = false, abort = false;
  std::string write_error;
  std::atomic<double> fraction{0.0};
  BatchSummary summary;

  std::vector<std::thread> pool;
  for (std::size_t w = 0; w < workers; ++w) {
    pool.emplace_back([&] {
      while (true) {
        Chunk c;
        {
          std::unique_lock<std::mutex> lock(m);
          cv_work.wait(lock, [&] { return !work.empty() || input_done || abort; });
          if (abort || work.empty()) return;
          c = std::move(work.front());
          work.pop_front();
        }
        Done d;
        for (const BatchItem& item : c.items) {
          const SetOutcome o = FitSet(item, options);
          (o.ok ? d.fitted : d.failed)++;
          d.text += FormatOutcome(o, options);
        }
        {
          std::lock_guard<std::mutex> lock(m);
          done.emplace(c.seq, std::move(d));
        }
        cv_done.notify_one();
      }
    });
  }
  std::thread writer([&] {
    const std::string header = BatchHeader(options);
    if (!header.empty() && std::fwrite(header.data(), 1, header.size(), out) != header.size()) {
      std::lock_guard<std::mutex> lock(m);
      write_error = "cannot write the batch output";
      abort = true;
    }
    while (true) {
      Done d;
      {
        std::unique_lock<std::mutex> lock(m);
        cv_done.wait(lock, [&] {
          return abort || done.count(written) || (input_done && written == pushed);
        });
        if (abort || !done.count(written)) break;
        d = std::move(done[written]);
        done.erase(written);
      }
      if (std::fwrite(d.text.data(), 1, d.text.size(), out) != d.text.size()) {
        std::lock_guard<std::mutex> lock(m);
        write_error = "cannot write the batch output";
        abort = true;
        break;
      }
      summary.fitted += d.fitted;
      summary.failed += d.failed;
      {
        std::lock_guard<std::mutex> lock(m);
        ++written;
      }
      cv_space.notify_one();
      if (progress) {
        BatchSummary now = summary;
        now.read = now.fitted + now.failed;
        now.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        progress(now, fraction.load());
      }
    }
    cv_space.notify_all();
    cv_work.notify_all();
  });

  std::exception_ptr read_error;
  try {
    Chunk c;
    BatchItem item;
    const auto push = [&] {
      std::unique_lock<std::mutex> lock(m);
      cv_space.wait(lock, [&] { return abort || pushed - written < window; });
      if (abort) return false;
      c.seq = pushed++;
      work.push_back(std::move(c));
      c = Chunk{};
      lock.unlock();
      cv_work.notify_one();
      return true;
    };
    bool ok = true;
    while (ok && input.Next(&item)) {
      ++summary.read;
      c.items.push_back(std::move(item));
      if (c.items.size() >= chunk) {
        fraction.store(input.fraction());
        ok = push();
      }
    }
    fraction.store(1.0);
    if (ok && !c.items.empty()) push();
  } catch (...) {
    read_error = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(m);
    input_done = true;
    if (read_error) abort = true;
  }
  cv_work.notify_all();
  cv_done.notify_all();
  for (auto& t : pool) t.join();
  writer.join();
  if (std::fflush(out) != 0 && write_error.empty()) write_error = "cannot write the batch output";
  if (read_error) std::rethrow_exception(read_error);
  if (!write_error.empty()) {
    const int err = errno;
    throw InputError(InputKind::kOutput, out == stdout ? "<stdout>" : "", 0,
                     write_error + (err ? std::string(": ") + std::strerror(err) : ""));
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace swimfit
