// study/replica_summary: the statistics of a cell's replicas against values worked by hand, and the
// grouping of a sweep's cases into cells (failed replicas left out of the statistics).
#include "study/replica_summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../cli/cli_test_util.hpp"

namespace sievedem::sweep {
namespace {

namespace t = testing_cli;

TEST(ReplicaStat, MeanSpreadAndStudentInterval) {
  // {1, 2, 3, 4}: mean 2.5, Σ(x - mean)² = 5, sd = √(5/3), se = sd/2; t(0.975, 3) = 3.182446305
  // (Student's table), so ci95 = 3.182446305·√(5/3)/2.
  const ReplicaStat s = replica_stat({1, 2, 3, 4});
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.sd, std::sqrt(5.0 / 3.0), 1e-15);
  EXPECT_NEAR(s.se, std::sqrt(5.0 / 3.0) / 2, 1e-15);
  EXPECT_NEAR(s.ci95, 3.182446305 * std::sqrt(5.0 / 3.0) / 2, 1e-8);  // the table's 10 digits
  // Non-finite values (a run without a fit) are left out; one value has no spread.
  const ReplicaStat one = replica_stat({7.0, std::nan("")});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.mean, 7.0);
  EXPECT_TRUE(std::isnan(one.sd));
  EXPECT_TRUE(std::isnan(one.ci95));
  // A large offset does not cost the spread its digits (two-pass sum of squares).
  const ReplicaStat big = replica_stat({1e9 + 1, 1e9 + 2, 1e9 + 3, 1e9 + 4});
  EXPECT_NEAR(big.sd, std::sqrt(5.0 / 3.0), 1e-6);
}

TEST(ReplicaCells, OneCellPerCombinationOnlyCompleteReplicasCount) {
  const Spec s = parse_spec("scene = \"b\"\nreplicas = 3\n[[axis]]\nkey = \"sieve.motion.vn2\"\nvalues = [1, 3]\n",
                            "s", "/");
  const auto cases = expand(s);
  ASSERT_EQ(cases.size(), 6u);
  std::vector<CaseResult> results(6);
  const double q[] = {4.0, 5.0, 6.0, 10.0, 99.0, 12.0};
  for (int i = 0; i < 6; ++i) {
    results[i].status = i == 4 ? "failed" : "complete";
    results[i].flow.rate = q[i];
  }
  const auto cells = summarize_replicas(s, cases, results);
  ASSERT_EQ(cells.size(), 2u);
  ASSERT_EQ(cells[1].params.size(), 1u);
  EXPECT_EQ(cells[1].params[0].second.toml, "3");
  EXPECT_EQ(cells[0].complete, 3);
  EXPECT_DOUBLE_EQ(cells[0].flow_rate.mean, 5.0);
  EXPECT_DOUBLE_EQ(cells[0].flow_rate.sd, 1.0);
  EXPECT_EQ(cells[1].complete, 2);  // the failed replica's 99 is not averaged in
  EXPECT_DOUBLE_EQ(cells[1].flow_rate.mean, 11.0);

  t::TempDir tmp("cells");
  write_cells(tmp.path.string(), s, cells);
  const std::string csv = t::slurp((tmp.path / "cells.csv").string());
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "vn2 [toml],replicas [1],complete [1],flow_rate_mean [1/s],flow_rate_sd [1/s],flow_rate_se [1/s],"
            "flow_rate_ci95 [1/s],flow_rate_kg_s_mean [kg/s],flow_rate_kg_s_sd [kg/s],flow_rate_kg_s_se [kg/s],"
            "flow_rate_kg_s_ci95 [kg/s],t_half_mean [s],t_half_sd [s],t_half_se [s],t_half_ci95 [s],"
            "holdup_end_mean [1],holdup_end_sd [1],holdup_end_se [1],holdup_end_ci95 [1]");
  EXPECT_NE(csv.find("\n3,3,2,11,"), std::string::npos) << csv;
}

TEST(ReplicaCells, NoReplicasNoCells) {
  const Spec s = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"a\"\nvalues = [1, 2]\n", "s", "/");
  EXPECT_TRUE(summarize_replicas(s, expand(s), std::vector<CaseResult>(2)).empty());
}

}  // namespace
}  // namespace sievedem::sweep
