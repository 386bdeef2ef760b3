// What `swimfit plan` and `swimfit simulate` print: readable tables, JSON
// documents (SI units) and the trajectory CSV.
#ifndef SWIMFIT_PLANNING_PLAN_FORMAT_HPP_
#define SWIMFIT_PLANNING_PLAN_FORMAT_HPP_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "swimfit/planning/compare_splits.hpp"
#include "swimfit/planning/plan.hpp"
#include "swimfit/planning/simulate.hpp"

namespace swimfit {

// "Model: a = 0.32 /m, b = ... (source)\n"
std::string FormatModelHeader(const ModelParameters& p, const std::string& source);

std::string FormatPlan(const RacePlan& plan);
// model, race, time, structure, full_thrust, cruise, energy, glide,
// critical_time, splits.laps, splits.fifties, trajectory.
nlohmann::json RacePlanJson(const RacePlan& plan);

std::string FormatSplitComparison(const RaceSplitComparison& c, const std::string& file);
nlohmann::json SplitComparisonJson(const RaceSplitComparison& c, const std::string& file);

std::string FormatSimulation(const SimulationResult& r, const SimulationOptions& options);
nlohmann::json SimulationJson(const SimulationResult& r, const SimulationOptions& options);

// Header t_s,distance_m,speed_mps,u,energy_jpkg; one row per sample.
std::string TrajectoryCsv(const std::vector<TrajectorySample>& samples);

}  // namespace swimfit

#endif  // SWIMFIT_PLANNING_PLAN_FORMAT_HPP_
