// shipland_peers: the peer comparison of issue 5 ("Peers in the same run"). Renders the same seeded
// poses for the helipad, an AprilTag tag36h11 and an ArUco 6x6 marker of the same footprint, runs our
// detector (when built), AprilTag 3 (quad_decimate 2 and 1) and ArUco on them, and writes
// peers.json, peers.md (the table), the figures and example views into --out. docs/peers.md.
//
//   shipland_peers --quick --out out/peers          (< 30 s)
//   shipland_peers --out docs/figures/peers         (the full run of docs/peers.md)
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "comparison.hpp"
#include "shipland/core/error.hpp"
#include "shipland/io/files.hpp"

namespace {

using namespace shipland;

/// Writes one view of each target at the same pose (for the docs).
void write_examples(const CameraModel& camera, const HelipadGeometry& helipad, const std::string& dir) {
  peers::TargetRenderer renderer(camera, helipad, peers::TagLook{});
  peers::PoseRange r{"example", 5.0, 5.0, 30.0, 0.2, 1};
  const auto poses = peers::sample_poses(r, camera, helipad.size_m, 7);
  cv::Mat image;
  std::vector<unsigned char> png;
  for (peers::Target t : {peers::Target::kHelipad, peers::Target::kAprilTag, peers::Target::kAruco}) {
    renderer.render(t, poses[0], image);
    cv::imencode(".png", image, png);
    io::write_text_file(fmt::format("{}/example_{}.png", dir, peers::target_name(t)), std::string(png.begin(), png.end()));
  }
  // The same targets in one frame of each effect condition.
  for (const std::string& name : {std::string("moderate"), std::string("occlusion")}) {
    peers::PoseRange rc{"example", 4.0, 6.0, 30.0, 0.3, 1};
    const auto frames = peers::sample_frames(rc, peers::condition_by_name(name), camera, helipad.size_m, 11);
    for (peers::Target t : {peers::Target::kHelipad, peers::Target::kAprilTag, peers::Target::kAruco}) {
      renderer.render(t, frames[0], image);
      cv::imencode(".png", image, png);
      io::write_text_file(fmt::format("{}/example_{}_{}.png", dir, name, peers::target_name(t)),
                          std::string(png.begin(), png.end()));
    }
  }
}

int run(int argc, char** argv) {
  CLI::App app{"Peer comparison: our helipad detector vs AprilTag 3 and OpenCV ArUco on the same renders"};
  std::string out = "out/peers";
  bool quick = false, quiet = false;
  std::uint64_t seed = 1;
  int paper_count = 400, long_count = 300;
  double size_m = 0.19;
  app.add_option("--out", out, "output folder")->capture_default_str();
  app.add_flag("--quick", quick, "small run (20 poses per paper-range condition, 15 per long-range one), under 30 s");
  app.add_option("--seed", seed, "seed of the poses and conditions")->capture_default_str();
  app.add_option("--paper-count", paper_count, "poses per condition in the paper's range (2-8 sizes, tilt <= 45 deg)")->capture_default_str();
  app.add_option("--long-count", long_count, "poses per condition at long range (8-30 sizes)")->capture_default_str();
  app.add_option("--size-m", size_m, "helipad side S = the tags' black square, metres")->capture_default_str();
  app.add_flag("--quiet", quiet, "no progress on stderr");
  std::string conditions_arg;
  bool no_long = false, per_frame = false;
  app.add_option("--conditions", conditions_arg, "comma-separated conditions of the paper range (default: all; the frames are the full run's)");
  app.add_flag("--no-long", no_long, "without the long-range cells");
  app.add_flag("--per-frame", per_frame, "every frame's score of every detector in peers.json");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (quick) {
    paper_count = 20;
    long_count = 15;
  }
  cv::setNumThreads(1);  // one core for every detector (ArUco would otherwise use OpenCV's thread pool)
  const CameraModel camera = CameraModel::paper_default();
  HelipadGeometry helipad;
  helipad.size_m = size_m;
  helipad.check();
  peers::RunConfig config;
  config.seed = seed;
  config.progress = !quiet;
  const peers::PoseRange paper{"paper", 2.0, 8.0, 45.0, 0.5, paper_count};
  const peers::PoseRange far{"long", 8.0, 30.0, 45.0, 0.8, long_count};
  config.per_frame_json = per_frame;
  std::vector<std::string> wanted;
  for (std::size_t a = 0, b; a <= conditions_arg.size(); a = b + 1) {
    b = conditions_arg.find(',', a);
    if (b == std::string::npos) b = conditions_arg.size();
    if (b > a) wanted.push_back(conditions_arg.substr(a, b - a));
  }
  for (const auto& w : wanted) peers::condition_by_name(w);  // an unknown name is an InputError (exit 2)
  const auto wanted_here = [&](const std::string& n) { return wanted.empty() || std::find(wanted.begin(), wanted.end(), n) != wanted.end(); };
  // The full run's list: the paper range's first seven conditions, the two long-range cells, then
  // the single effects added later (so that the earlier cells keep their frames); a cell's key is
  // its place in this list.
  const auto names = peers::condition_names();
  std::vector<std::pair<peers::PoseRange, std::string>> all;
  for (std::size_t i = 0; i < 7; ++i) all.emplace_back(paper, names[i]);
  all.emplace_back(far, "clean");
  all.emplace_back(far, "photometric");
  for (std::size_t i = 7; i < names.size(); ++i) all.emplace_back(paper, names[i]);
  for (std::size_t k = 0; k < all.size(); ++k) {
    const bool is_long = all[k].first.name == "long";
    if (is_long ? no_long || !wanted.empty() : !wanted_here(all[k].second)) continue;
    config.cells.emplace_back(all[k].first, peers::condition_by_name(all[k].second));
    config.cell_keys.push_back(static_cast<int>(k));
  }
  io::ensure_directory(out);
  const peers::RunResult result = peers::run_comparison(config, camera, helipad);
  io::write_json_file(out + "/peers.json", peers::result_json(result, config, camera, helipad));
  const std::string table = peers::markdown_table(result) + "\nOn the frames both detect correctly:\n\n" + peers::common_frames_table(result);
  io::write_text_file(out + "/peers.md", table);
  const auto figures = peers::write_figures(result, out);
  write_examples(camera, helipad, out);
  std::fputs(table.c_str(), stdout);
  for (const auto& f : figures) std::printf("wrote %s\n", f.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const shipland::InputError& e) {
    std::fprintf(stderr, "shipland_peers: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shipland_peers: internal error: %s\n", e.what());
    return 3;
  }
}
