// liedyn/ensemble.hpp and liedyn/quad/ensemble.hpp: member seeds, results in
// member order and identical for 1, 2 and 3 threads, errors of the lowest
// failing member, option validation.
#include "liedyn/ensemble.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "liedyn/core/error.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/ensemble.hpp"
#include "liedyn/quad/params.hpp"
#include "liedyn/quad/scenarios.hpp"

namespace {

using namespace liedyn;

TEST(Ensemble, SeedsAreSplitMix64) {
  // The first output of SplitMix64 from state 0 (Vigna's reference
  // splitmix64.c, also the first word of xoshiro's seeding): 0xe220a8397b1dcdaf.
  EXPECT_EQ(taskSeed(0, 0), 0xe220a8397b1dcdafULL);
  // Its second and third outputs are members 1 and 2 of base 0.
  EXPECT_EQ(taskSeed(0, 1), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(taskSeed(0, 2), 0x06c45d188009454fULL);
  std::set<std::uint64_t> seen;
  for (std::size_t i = 0; i < 10000; ++i) seen.insert(taskSeed(2026, i));
  EXPECT_EQ(seen.size(), 10000u);
  EXPECT_NE(taskSeed(1, 0), taskSeed(2, 0));
}

TEST(Ensemble, ResultsAreInMemberOrderWithTheirSeeds) {
  for (int threads : {1, 2, 3}) {
    const auto out = runEnsemble(
        100, [](std::size_t i, std::uint64_t seed) { return std::pair<std::size_t, std::uint64_t>(i, seed); },
        {.threads = threads, .seed = 99});
    ASSERT_EQ(out.size(), 100u);
    for (std::size_t i = 0; i < out.size(); ++i) {
      EXPECT_EQ(out[i].first, i);
      EXPECT_EQ(out[i].second, taskSeed(99, i));
    }
  }
  EXPECT_TRUE(runEnsemble(0, [](std::size_t, std::uint64_t) { return 1; }).empty());
}

TEST(Ensemble, TwoThreadsRunConcurrently) {
  // Not a speed test: two members that each wait for the other to start can
  // only both finish if two threads run them (a 10 s timeout, not a hang).
  std::atomic<int> started{0};
  const auto out = runEnsemble(
      2,
      [&](std::size_t, std::uint64_t) {
        ++started;
        for (int k = 0; k < 10000 && started.load() < 2; ++k) {
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        return started.load();
      },
      {.threads = 2});
  EXPECT_EQ(out[0], 2);
  EXPECT_EQ(out[1], 2);
}

TEST(Ensemble, MonteCarloFlightsAreIdenticalForOneTwoAndThreeThreads) {
  const quad::VehicleParams p = quad::presets::hummingbird();
  const State<SO3xR3d, 6> y0{SO3xR3d(SO3d(), Eigen::Vector3d(1, 0, 1)), Eigen::Matrix<double, 6, 1>::Zero()};
  const quad::Dispersion d{.position_sigma = 0.1, .velocity_sigma = 0.05, .rate_sigma = 0.1,
                           .mass_rel_sigma = 0.05};
  const auto fly = [&](int threads) {
    return quad::simulateEnsemble<Rkmk4>(
        24, p, y0, d, [](const quad::VehicleParams& nominal) { return quad::GeometricController(nominal); },
        quad::scenarios::circle(Eigen::Vector3d(0, 0, 1), 1.0, 0.5), 0.5, 2e-3, 0.1,
        {.threads = threads, .seed = 2026});
  };
  const auto one = fly(1), two = fly(2), three = fly(3);
  ASSERT_EQ(one.size(), 24u);
  ASSERT_EQ(two.size(), 24u);
  ASSERT_EQ(three.size(), 24u);
  std::set<double> finals;
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one[i].rows.size(), two[i].rows.size());
    ASSERT_EQ(one[i].rows.size(), three[i].rows.size());
    for (std::size_t r = 0; r < one[i].rows.size(); ++r) {
      // bit for bit: == on doubles, not a tolerance
      EXPECT_EQ(one[i].rows[r].s_E, two[i].rows[r].s_E) << "member " << i << " row " << r;
      EXPECT_EQ(one[i].rows[r].s_E, three[i].rows[r].s_E) << "member " << i << " row " << r;
      EXPECT_EQ(one[i].rows[r].q_EB.coeffs(), two[i].rows[r].q_EB.coeffs()) << "member " << i;
      EXPECT_EQ(one[i].rows[r].omega_B, two[i].rows[r].omega_B) << "member " << i;
    }
    finals.insert(one[i].rows.back().s_E.x());
  }
  // the dispersions act: every member ends somewhere else
  EXPECT_EQ(finals.size(), one.size());
  // and member i is the flight of its own seed, whatever ran before it
  const quad::DispersedFlight f = quad::disperse(p, y0, d, taskSeed(2026, 7));
  const quad::FlightLog alone = quad::simulate(f.params, quad::GeometricController(p),
                                               quad::scenarios::circle(Eigen::Vector3d(0, 0, 1), 1.0, 0.5),
                                               f.y0, 0.5, 2e-3, 0.1, Rkmk4{});
  EXPECT_EQ(alone.rows.back().s_E, two[7].rows.back().s_E);
}

TEST(Ensemble, TheLowestFailingMemberIsReportedWhateverTheThreadCount) {
  for (int threads : {1, 2, 3}) {
    try {
      runEnsemble(
          40,
          [](std::size_t i, std::uint64_t) -> int {
            if (i == 31) throw std::runtime_error("member 31");
            if (i == 17) detail::throwInvalid("member ", i, " failed");
            return static_cast<int>(i);
          },
          {.threads = threads});
      ADD_FAILURE() << "no exception with " << threads << " threads";
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(std::string(e.what()), "member 17 failed") << threads << " threads";
    }
  }
}

TEST(Ensemble, BadOptionsAreRejectedWithTheirName) {
  const auto member = [](std::size_t, std::uint64_t) { return 0; };
  try {
    runEnsemble(3, member, {.threads = -1});
    ADD_FAILURE() << "threads = -1 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("threads = -1"), std::string::npos) << e.what();
  }
  try {
    runEnsemble(3, member, {.threads = 2, .grain = 0});
    ADD_FAILURE() << "grain = 0 accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("grain"), std::string::npos) << e.what();
  }
  EXPECT_GE(ensembleThreads({}), 1);
  const quad::VehicleParams p = quad::presets::hummingbird();
  const State<SO3xR3d, 6> y0{SO3xR3d(), Eigen::Matrix<double, 6, 1>::Zero()};
  EXPECT_THROW(quad::disperse(p, y0, {.position_sigma = -1.0}, 1), InvalidArgument);
  EXPECT_THROW(quad::disperse(p, y0, {.velocity_sigma = std::nan("")}, 1), InvalidArgument);
  EXPECT_THROW(quad::disperse(p, y0, {.mass_rel_sigma = 0.5}, 1), InvalidArgument);
}

}  // namespace
