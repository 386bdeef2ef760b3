// A short-course-yards swimmer (50/100/200 yd) fitted with the paper's
// winning structure only: the tests of what a yard course shows.
#ifndef SWIMFIT_TESTS_YARD_SWIMMER_HPP_
#define SWIMFIT_TESTS_YARD_SWIMMER_HPP_

#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/spec.hpp"

namespace swimfit {
namespace testing_support {

inline FitResult YardSwimmerFit() {
  const RecordSet set = ParseRecords(
      "distance_yd,time,pool\n50,19.50,SCY\n100,42.50,SCY\n200,1:33.00,SCY\n", "scy.csv");
  FitSpec spec = DefaultSpec("scy.csv");
  spec.candidates = {CruiseGlide()};
  return Calibrate(spec, set);
}

}  // namespace testing_support
}  // namespace swimfit

#endif  // SWIMFIT_TESTS_YARD_SWIMMER_HPP_
