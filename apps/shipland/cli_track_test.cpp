// `shipland track`: bad input exits 2 with a message naming the file, line and column; a good
// file gives the conventions' track.csv columns and a summary.
#include <cmath>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "cli_test_util.hpp"
#include "shipland/io/csv.hpp"
#include "shipland/io/files.hpp"

namespace shipland {
namespace {

using testing::run_shipland;
using testing::scratch_dir;

const char* kHeader =
    "t,detected,x_C_D,y_C_D,z_C_D,qw_C_D,qx_C_D,qy_C_D,qz_C_D,x_W_H,y_W_H,z_W_H,qw_W_H,qx_W_H,qy_W_H,qz_W_H\n";

std::string row(double t, int detected, double z = 1.0) {
  if (!detected) return std::to_string(t) + ",0,,,,,,,,0,0,-1,1,0,0,0\n";
  return std::to_string(t) + ",1,0,0," + std::to_string(z) + ",0.7071068,0,0,-0.7071068,0,0,-1,1,0,0,0\n";
}

std::string write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const auto p = dir / name;
  io::write_text_file(p, text);
  return p.string();
}

TEST(CliTrack, UnsortedTimestampsExitTwoNamingTheLine) {
  const auto dir = scratch_dir("track_unsorted");
  const auto f = write(dir, "m.csv", std::string(kHeader) + row(0.0, 1) + row(0.1, 1) + row(0.05, 1));
  const auto r = run_shipland("track --measurements " + f + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("line 4"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("increase"), std::string::npos) << r.err;
}

TEST(CliTrack, NanWhereDetectedExitsTwoNamingTheColumn) {
  const auto dir = scratch_dir("track_nan");
  const auto f = write(dir, "m.csv", std::string(kHeader) + row(0.0, 1) + "0.1,1,0,nan,1,1,0,0,0,0,0,-1,1,0,0,0\n");
  const auto r = run_shipland("track --measurements " + f + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("y_C_D"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
}

TEST(CliTrack, MissingColumnExitsTwoNamingIt) {
  const auto dir = scratch_dir("track_missing");
  const auto f = write(dir, "m.csv", "t,detected,x_C_D\n0,0,\n");
  const auto r = run_shipland("track --measurements " + f + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing column 'y_C_D'"), std::string::npos) << r.err;
}

TEST(CliTrack, OtherBadInputExitsTwo) {
  const auto dir = scratch_dir("track_other");
  const auto out = " --out " + (dir / "out").string();
  // detected not 0/1; no input at all; both inputs; unknown model; unknown config key; missing file.
  EXPECT_EQ(run_shipland("track --measurements " + write(dir, "a.csv", std::string(kHeader) + "0,2,0,0,1,1,0,0,0,0,0,-1,1,0,0,0\n") + out).exit_code, 2);
  EXPECT_EQ(run_shipland("track" + out).exit_code, 2);
  EXPECT_EQ(run_shipland("track --measurements x.csv --scenario y.yaml" + out).exit_code, 2);
  EXPECT_EQ(run_shipland("track --scenario /dev/null --model kalman" + out).exit_code, 2);
  const auto bad_cfg = run_shipland("track --scenario " + write(dir, "s.yaml", "filter:\n  gate_probabilty: 0.99\n") + out);
  EXPECT_EQ(bad_cfg.exit_code, 2);
  EXPECT_NE(bad_cfg.err.find("gate_probabilty"), std::string::npos) << bad_cfg.err;
  const auto bad_val = run_shipland("track --scenario " + write(dir, "v.yaml", "harmonic:\n  damping_ratio: 2\n") + out);
  EXPECT_EQ(bad_val.exit_code, 2);
  EXPECT_NE(bad_val.err.find("harmonic.damping_ratio"), std::string::npos) << bad_val.err;
  EXPECT_EQ(run_shipland("track --measurements /no/such/file.csv" + out).exit_code, 2);
}

TEST(CliTrack, GoodFileWritesTheConventionColumns) {
  const auto dir = scratch_dir("track_good");
  std::string text = kHeader;
  for (int k = 0; k < 60; ++k) text += row(0.05 * k, k % 7 == 3 ? 0 : 1, 1.0 + 0.001 * (k % 3));
  const auto f = write(dir, "m.csv", text);
  const auto r = run_shipland("track --measurements " + f + " --out " + (dir / "out").string() + " --no-plots --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = io::read_csv(dir / "out" / "track.csv");
  std::vector<std::string> expected{"t"};
  for (const char* d : {"x", "y", "z", "roll", "pitch", "yaw"})
    for (const char* s : {"_meas", "_est", "_sigma"}) expected.push_back(std::string(d) + s);
  EXPECT_EQ(t.names(), expected);  // no _true columns without truth in the input
  EXPECT_EQ(t.rows(), 60u);
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["model"], "poly5");
  EXPECT_EQ(summary["counts"]["detections"].get<int>(), 60 - 9);
}

TEST(CliTrack, ScenarioRoundTripsThroughTheMeasurementsFile) {
  const auto dir = scratch_dir("track_scenario");
  // Sinusoid truth, so that both runs use the same (default) motion prior.
  const auto cfg = write(dir, "s.yaml",
                         "scenario:\n  duration_s: 20\n  rate_hz: 10\n  measurements: simulated\n  truth:\n"
                         "    source: sinusoids\nmodel: harmonic\n");
  const auto r1 = run_shipland("track --scenario " + cfg + " --out " + (dir / "a").string() + " --quiet --no-plots");
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  const auto r2 = run_shipland("track --measurements " + (dir / "a" / "measurements.csv").string() +
                               " --model harmonic --out " + (dir / "b").string() + " --quiet --no-plots");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const Table a = io::read_csv(dir / "a" / "track.csv"), b = io::read_csv(dir / "b" / "track.csv");
  ASSERT_EQ(a.rows(), b.rows());
  EXPECT_TRUE(a.has("z_true"));
  // Same input -> same estimate (the file keeps 10 significant digits); NaN before the track starts.
  std::size_t estimated = 0;
  for (std::size_t i = 0; i < a.rows(); ++i) {
    const double za = a.col("z_est")[i], zb = b.col("z_est")[i];
    EXPECT_EQ(std::isnan(za), std::isnan(zb)) << i;
    if (std::isnan(za)) continue;
    EXPECT_NEAR(za, zb, 1e-6) << i;
    ++estimated;
  }
  EXPECT_GT(estimated, a.rows() - 5);
}

}  // namespace
}  // namespace shipland

namespace shipland {
namespace {

// The default scenario (sea-stage deck motion, platform scale) tracks the deck better than the
// measurements on every DOF.
TEST(CliTrack, SeaScenarioEstimateBeatsTheMeasurements) {
  const auto dir = testing::scratch_dir("track_sea");
  const auto cfg = (dir / "s.yaml").string();
  io::write_text_file(cfg, "scenario:\n  duration_s: 60\n  measurements: simulated\n  truth:\n    source: sea\nmodel: harmonic\n");
  const auto r = testing::run_shipland("track --scenario " + cfg + " --out " + (dir / "o").string() + " --no-plots --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = nlohmann::json::parse(r.out);
  EXPECT_NE(s["input"].get<std::string>().find("sea-stage"), std::string::npos);
  for (const char* d : {"x", "y", "z", "roll", "pitch", "yaw"})
    EXPECT_LT(s["rmse"][d]["estimate"].get<double>(), s["rmse"][d]["measurement_fused"].get<double>()) << d;
}

}  // namespace
}  // namespace shipland

namespace shipland {
namespace {

// The whole chain: sea -> platform -> render -> detect -> filter, short.
TEST(CliTrack, RenderedPlatformChainRuns) {
  const auto dir = testing::scratch_dir("track_chain");
  const auto cfg = (dir / "s.yaml").string();
  io::write_text_file(cfg, "scenario:\n  duration_s: 6\n  rate_hz: 10\n  measurements: rendered\n  truth:\n"
                           "    source: platform\nmodel: harmonic\n");
  const auto r = testing::run_shipland("track --scenario " + cfg + " --out " + (dir / "o").string() + " --no-plots --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = nlohmann::json::parse(r.out);
  EXPECT_NE(s["input"].get<std::string>().find("vision stage's detector"), std::string::npos);
  EXPECT_GT(s["counts"]["fused"].get<int>(), 20);
  EXPECT_LT(s["rmse"]["z"]["measurement"].get<double>(), 0.01);  // mm-level detections at 1 m
  // The measurements file keeps the detector's full covariance (cov_C_D_<i><j> columns), so a
  // re-run from it with the same tracker settings reproduces the in-memory run.
  const Table m = io::read_csv(dir / "o" / "measurements.csv");
  EXPECT_TRUE(m.has("cov_C_D_00") && m.has("cov_C_D_35") && m.has("cov_C_D_55"));
  const std::string prior = fmt::format("model: harmonic\nmotion:\n  sigma: {}\n  peak_frequency_hz_dof: {}\n",
                                        s["motion_prior"]["sigma"].dump(), s["motion_prior"]["peak_frequency_hz_dof"].dump());
  std::string osc = "harmonic:\n  frequencies_hz:\n";
  for (const char* d : {"x", "y", "z", "roll", "pitch", "yaw"})
    osc += fmt::format("    {}: {}\n", d, s["harmonic_oscillators"][d]["frequency_hz"].dump());
  osc += "  damping_ratios:\n";
  for (const char* d : {"x", "y", "z", "roll", "pitch", "yaw"})
    osc += fmt::format("    {}: {}\n", d, s["harmonic_oscillators"][d]["damping_ratio"].dump());
  osc += "  variance_shares:\n";
  for (const char* d : {"x", "y", "z", "roll", "pitch", "yaw"})
    osc += fmt::format("    {}: {}\n", d, s["harmonic_oscillators"][d]["variance_share"].dump());
  const auto rc = (dir / "replay.yaml").string();
  io::write_text_file(rc, prior + osc);
  const auto r2 = testing::run_shipland("track --measurements " + (dir / "o" / "measurements.csv").string() +
                                        " --config " + rc + " --out " + (dir / "p").string() + " --no-plots --json");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const auto s2 = nlohmann::json::parse(r2.out);
  EXPECT_NEAR(s2["measurement_nees_mean"].get<double>(), s["measurement_nees_mean"].get<double>(), 1e-6);
  const Table a = io::read_csv(dir / "o" / "track.csv"), b = io::read_csv(dir / "p" / "track.csv");
  ASSERT_EQ(a.rows(), b.rows());
  std::size_t compared = 0;
  for (const char* d : {"x_est", "y_est", "z_est", "roll_est", "pitch_est", "yaw_est", "z_sigma"})
    for (std::size_t i = 0; i < a.rows(); ++i) {
      if (std::isnan(a.col(d)[i])) continue;
      EXPECT_NEAR(a.col(d)[i], b.col(d)[i], 1e-7) << d << " row " << i;
      ++compared;
    }
  EXPECT_GT(compared, 7u * 40u);
}

}  // namespace
}  // namespace shipland
