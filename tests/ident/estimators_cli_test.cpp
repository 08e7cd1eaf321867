// The round trip through the command: simulate -> write (lossless CSV) ->
// `liedyn identify` (read -> equation error -> report) -> parameter file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "liedyn/quad/params_io.hpp"
#include "synthetic.hpp"

namespace liedyn::ident {
namespace {

TEST(IdentifyCommand, SimulateWriteReadIdentifyRecoversTheConstants) {
  const quad::VehicleParams truth = quad::presets::iris();
  const quad::FlightLog measured =
      quad::measure(synthetic::trueFlight(truth, synthetic::Flight::kExcitation, 30.0), synthetic::realisticSensors(8));
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "liedyn_identify_roundtrip";
  std::filesystem::create_directories(dir);
  const std::string log = (dir / "flight.csv").string(), guess = (dir / "guess.json").string(),
                    out = (dir / "identified.json").string(), report = (dir / "report.json").string();
  std::filesystem::remove(out);
  quad::CsvOptions lossless;
  lossless.lossless = true;
  measured.writeCsvFile(log, lossless);
  quad::VehicleParams g = truth;
  g.k2 = 1.15 * truth.k2;
  g.k1 = 0.85 * truth.kappa() * g.k2;
  quad::saveVehicleParams(g, guess);
  const std::string cmd = std::string(LIEDYN_CLI) + " identify " + log + " --vehicle " + guess +
                          " --method equation-error --free k2,kappa,accel_bias --json --out " + out + " > " + report;
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const quad::VehicleParams id = quad::loadVehicleParams(out);
  std::ifstream r(report);
  std::stringstream ss;
  ss << r.rdbuf();
  EXPECT_LT(std::abs(id.k2 / truth.k2 - 1), 0.005) << ss.str();
  EXPECT_LT(std::abs(id.kappa() / truth.kappa() - 1), 0.02) << ss.str();
  EXPECT_NE(ss.str().find("\"method\": \"equation-error\""), std::string::npos) << ss.str();
  // A bad name is an error with the list, and nothing is written.
  std::filesystem::remove(out);
  const std::string bad = std::string(LIEDYN_CLI) + " identify " + log + " --vehicle " + guess +
                          " --free k2,warp --out " + out + " 2> " + (dir / "err.txt").string();
  EXPECT_NE(std::system(bad.c_str()), 0);
  EXPECT_FALSE(std::filesystem::exists(out));
  std::ifstream e(dir / "err.txt");
  std::stringstream es;
  es << e.rdbuf();
  EXPECT_NE(es.str().find("liedyn identify: "), std::string::npos) << es.str();
  EXPECT_NE(es.str().find("warp"), std::string::npos) << es.str();
}

}  // namespace
}  // namespace liedyn::ident
