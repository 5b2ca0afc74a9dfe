// analysis/compare: on a synthetic run the predicted flux must be theory::richman_wang_flux of its
// inputs, the predicted hold-up the closed form of a constant flux, the measured rate the slope of
// the hold-up.
#include "analysis/compare.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/hdf5_util.hpp"
#include "synthetic_run.hpp"

namespace sievedem {
namespace {

namespace fs = std::filesystem;
namespace th = sievedem::theory;
using namespace testing_analysis;

TEST_F(CompareTest, PredictedFluxIsRichmanWangOfTheMeasuredState) {
  write_run();
  const RunMeasurements run = read_run_measurements(path_);
  const Comparison c = compare_run(run);
  ASSERT_EQ(c.intervals.size(), static_cast<std::size_t>(kOutputs - 1));
  const th::RichmanWangFlux f = th::richman_wang_flux(expected_input(kT0, kNu0, slip0()));
  for (const IntervalComparison& r : c.intervals) {
    EXPECT_NEAR(r.floor_velocity_y, kFloorStep / kDt, 1e-12);
    EXPECT_NEAR(r.slip_normal, slip0(), 1e-12);
    EXPECT_NEAR(r.flux, f.Q, 1e-10 * f.Q);
    EXPECT_NEAR(r.phi, f.phi, 1e-10);
    EXPECT_NEAR(r.predicted_rate, f.Q * kArea, 1e-10 * f.Q * kArea);
  }
  EXPECT_NEAR(c.open_factor, f.open_factor, 1e-15);
  EXPECT_NEAR(c.boundary_moment_yy, 0.5 * kVampY * kVampY, 1e-15);
  EXPECT_NEAR(c.tstar_per_time,
              th::tstar_per_time(c.mesh.r, c.mesh.delta, kSigma, kG), 1e-12);
  // The public entry points agree with the comparison.
  EXPECT_NEAR(predicted_flux(run, kT0, kNu0, slip0()), f.Q, 1e-12 * f.Q);
  EXPECT_EQ(predicted_flux(run, kT0, 0.0, slip0()), 0.0);  // an empty zone passes nothing
  EXPECT_THROW(predicted_flux(run, -1.0, kNu0, 0.0), std::runtime_error);

  // --zone 1: its own state.
  const Comparison c1 = compare_run(read_run_measurements(path_, 1));
  const double q1 = th::richman_wang_flux(expected_input(kT1, kNu1, kFloorStep / kDt - kU1)).Q;
  EXPECT_NEAR(c1.intervals[4].flux, q1, 1e-10 * q1);
}

TEST_F(CompareTest, HoldUpOfAConstantFluxIsAStraightLine) {
  write_run();
  const Comparison c = compare_run(read_run_measurements(path_));
  // dm_t/dt = -Q/(rho_p sigma): m_t(t) = m_0 - Q t/(rho_p sigma).
  ASSERT_EQ(c.holdup_predicted.size(), static_cast<std::size_t>(kOutputs));
  for (int k = 0; k < kOutputs; ++k) {
    EXPECT_NEAR(c.holdup_predicted[k], 20.0 + holdup_rate0() * k * kDt, 1e-9) << "k = " << k;
    EXPECT_NEAR(c.tstar[k], c.tstar_per_time * k * kDt, 1e-12);
  }
}

TEST_F(CompareTest, MeasuredRateAndRatio) {
  write_run(2.0);
  const Comparison c = compare_run(read_run_measurements(path_));
  const double predicted = -holdup_rate0() * kRho * kSigma * kArea;  // kg/s
  for (const IntervalComparison& r : c.intervals) {
    EXPECT_NEAR(r.measured_rate_interval, 2 * predicted, 1e-9 * predicted);
    EXPECT_NEAR(r.measured_rate, 2 * predicted, 1e-9 * predicted);  // a slope of a line
    EXPECT_NEAR(r.predicted_rate_window, predicted, 1e-9 * predicted);
    EXPECT_NEAR(r.ratio, 2.0, 1e-9);
  }
  EXPECT_NEAR(c.ratio, 2.0, 1e-9);
  EXPECT_NEAR(c.mean_of_ratios, 2.0, 1e-9);
  EXPECT_NEAR(c.measured_mean_rate, 2 * predicted, 1e-9 * predicted);
  // Rate laws: the passed hold-up of a straight line is Whitby's a t^b with b = 1.
  ASSERT_EQ(c.fits.size(), 3u);
  EXPECT_EQ(c.fits[1].label, "Whitby");
  ASSERT_TRUE(c.fits[1].ok) << c.fits[1].error;
  EXPECT_NEAR(c.fits[1].result.parameter("b").value, 1.0, 1e-6);
  EXPECT_NEAR(c.fits[1].result.parameter("a").value, -2 * holdup_rate0(), 1e-6);
}

TEST_F(CompareTest, WindowMustBeOdd) {
  write_run();
  const RunMeasurements run = read_run_measurements(path_);
  EXPECT_THROW(compare_run(run, CompareOptions{4}), std::invalid_argument);
  EXPECT_THROW(compare_run(run, CompareOptions{0}), std::invalid_argument);
  EXPECT_NO_THROW(compare_run(run, CompareOptions{1}));
}

}  // namespace
}  // namespace sievedem
