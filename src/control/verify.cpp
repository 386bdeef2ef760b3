#include "swimfit/control/verify.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "swimfit/control/optimal.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/core/text.hpp"

namespace swimfit {

const char* VerdictName(Verdict verdict) {
  switch (verdict) {
    case Verdict::kAgrees:
      return "agrees";
    case Verdict::kBeaten:
      return "beaten";
    case Verdict::kInconclusive:
      return "inconclusive";
  }
  return "unknown";
}

Verification VerifyOptimum(const AerobicParameters& p, double tf,
                           const TranscriptionOptions& options, double V0) {
  Verification v;
  v.tf = tf;
  double Vc = 0.0;  // the speed that prices energy: beta = 1/(3*a*Vc^2)
  if (p.sigma > 0.0 || V0 > 0.0) {
    const AerobicSolution s = SolveAerobic(p, tf, V0);
    v.structure = s.structure;
    v.method = "aerobic optimum";
    v.candidate_distance = s.distance;
    Vc = s.Vc;
  } else {
    const CandidateSolution w = SolveOptimalWinner(PaperCandidates(), {p.a, p.b, p.E0}, tf);
    v.structure = w.effective.ToString();
    v.method = "ten paper candidates";
    v.candidate_distance = w.distance;
    // Without a cruise the last powered speed prices the energy.
    Vc = w.CruiseSpeed() > 0.0 ? w.CruiseSpeed() : w.arcs.front().V_end;
  }
  TranscriptionResult tr = SolveTranscription({p.a, p.b, p.E0, p.sigma, V0}, tf, options);
  if (!tr.converged) {
    throw std::runtime_error("IPOPT did not converge at tf = " + FormatNumber(tf) +
                             " s: " + tr.status);
  }
  Verification judged = JudgeAgainstTranscription(p.a, v.candidate_distance, Vc, std::move(tr));
  judged.structure = std::move(v.structure);
  judged.method = std::move(v.method);
  return judged;
}

Verification JudgeAgainstTranscription(double a, double candidate_distance, double Vc,
                                       TranscriptionResult transcription) {
  Verification v;
  v.tf = transcription.tf;
  v.candidate_distance = candidate_distance;
  v.transcription_distance = transcription.distance;
  v.gap = v.candidate_distance - v.transcription_distance;
  v.borrowed_energy = std::max(0.0, -transcription.min_energy);
  v.allowance = v.borrowed_energy / (3.0 * a * Vc * Vc) + 1e-9 * v.candidate_distance;
  v.shortfall_limit = 1e-6 * v.candidate_distance;
  v.transcription = std::move(transcription);
  // A distance that is not a number agrees with nothing.
  if (!std::isfinite(v.gap) || !std::isfinite(v.allowance)) {
    v.verdict = Verdict::kInconclusive;
  } else if (v.gap < -v.allowance) {
    v.verdict = Verdict::kBeaten;
  } else if (v.gap > v.shortfall_limit) {
    v.verdict = Verdict::kInconclusive;
  } else {
    v.verdict = Verdict::kAgrees;
  }
  return v;
}

}  // namespace swimfit
