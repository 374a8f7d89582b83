// vcont4: the other looks under dirt. The pad's colour model (foreign_colour.hpp,
// DetectorParams::pad_colour_covered) and the square hypothesis's pad level by the zone's border
// (square_pad_by_border), on the frames of robust_eval's contamination stream at seed 7 that each
// rule gains (`robust_eval --per-case 200 --seed 7 --cases contamination --look L`, with and
// without `--no-pad-colour` / `--no-pad-by-border`).
#include <cstdint>
#include <limits>
#include <utility>

#include <gtest/gtest.h>

#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/scene.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/foreign_colour.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/looks.hpp"
#include "shipland/vision/testing/truth_check.hpp"

namespace shipland::vision {
namespace {

using shipland::vision::testing::angle_error_deg;
using shipland::vision::testing::corner_error_px;
using shipland::vision::testing::side_px;

// The render look helideck_green: pad sRGB (38, 82, 52) -> luma 65.3, colour (max - min) 44; its
// H white (235: luma 235, colour 0).
TEST(PadColour, TheModelTellsDirtOnAGreenPadFromBarePadPaintTheirMixturesAndShade) {
  const detail::PadColourModel m = detail::pad_colour_model(65.3, 44.0, 235.0, 0.0, 12.0);
  EXPECT_FALSE(m.foreign(65.3, 44.0));   // bare pad
  EXPECT_FALSE(m.foreign(235.0, 0.0));   // paint
  EXPECT_FALSE(m.foreign(150.0, 22.0));  // half pad, half paint (a pixel across the H's edge)
  EXPECT_FALSE(m.foreign(32.6, 22.0));   // the pad in a shadow of half the light
  EXPECT_FALSE(m.foreign(66.0, 36.0));   // within the margin
  // Brown dirt (sRGB about 55, 62, 50): the pad's luma, a third of its colour.
  EXPECT_TRUE(m.foreign(59.0, 12.0));
  EXPECT_TRUE(m.foreign(150.0, 60.0));   // more coloured than any mixture (a coloured occluder)
  EXPECT_FALSE(m.foreign(59.0, -1.0));   // a place not seen
  // A grey pad with white marks: the colour test alone (C above the margin).
  const detail::PadColourModel g = detail::pad_colour_model(128.0, 1.0, 235.0, 1.0, 12.0);
  EXPECT_FALSE(g.foreign(90.0, 10.0));
  EXPECT_TRUE(g.foreign(90.0, 14.0));
  // Not valid without a margin (the rule off): nothing is foreign.
  EXPECT_FALSE(detail::pad_colour_model(65.3, 44.0, 235.0, 0.0, 0.0).foreign(59.0, 12.0));
  // The order of pad and mark does not matter (a printed pad's ground is the brighter).
  const detail::PadColourModel p = detail::pad_colour_model(225.0, 0.0, 30.0, 0.0, 12.0);
  EXPECT_FALSE(p.foreign(120.0, 5.0));
  EXPECT_TRUE(p.foreign(120.0, 30.0));
}

// Frame `index` of robust_eval's contamination stream (case 7: six dirt blobs) at `seed`, in
// `look`, rendered into img.
render::GroundTruth contaminated_frame(render::FrameRenderer& renderer, std::uint64_t seed, int index, const render::HelipadLook& look,
                                       cv::Mat& img) {
  Rng rng(seed, 100 + 7);
  render::FrameSpec spec;
  for (int n = 0; n <= index; ++n) spec = testing::random_view_in(rng, 3.0, 8.0);
  spec.scene.look = look;
  spec.scene.dirt_blobs = 6;
  return renderer.render(spec, img).truth;
}

// Brown dirt over the white H of a green helideck has about the green's luma: read by intensity
// alone it is bare pad where the H should be (evidence against the pose); by its colour it is
// something over the H (covered). Frames 0, 4, 11 and 14 are found with the model, within 5 % of
// the square's side and 1 degree, and not without it.
TEST(PadColour, DirtOnAGreenHelideckIsCoveredNotBarePad) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const render::HelipadLook look = render::HelipadLook::helideck_green();
  DetectorParams off = testing::params_for(look);
  off.pad_colour_covered = false;
  // vpair1: the H-edge pairs' dirt rule (darker than the green and off its colour) covers the same
  // brown dirt in the pair test; the model is what decides these frames only with it off.
  off.pair_dirt_covered = false;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector with(testing::params_for(look), camera, mlp), without(off, camera, mlp);
  cv::Mat img;
  for (const int index : {0, 4, 11, 14}) {
    const auto truth = contaminated_frame(renderer, 7, index, look, img);
    const Detection d = with.detect(img);
    ASSERT_TRUE(d.detected) << "frame " << index;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << "frame " << index;
    EXPECT_LE(angle_error_deg(d, truth), 1.0) << "frame " << index;
    EXPECT_FALSE(without.detect(img).detected) << "frame " << index;
  }
}

// A printed pad (dark marks on a light sheet, read inverted) on a grey deck: the sheet is the
// darker of the two levels below the marks, and the zone's border votes for the deck's (upper)
// one. Frames 1, 2, 3 and 4 are found from the square's outline with the vote, and not with the
// pad always the upper level.
TEST(SquareOutline, APrintedPadsSquareIsTheLevelAwayFromTheZonesBorder) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const render::HelipadLook look = render::HelipadLook::dark_on_light();
  DetectorParams off = testing::params_for(look);
  off.square_pad_by_border = false;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector with(testing::params_for(look), camera, mlp), without(off, camera, mlp);
  cv::Mat img;
  for (const int index : {1, 2, 3, 4}) {
    const auto truth = contaminated_frame(renderer, 7, index, look, img);
    const Detection d = with.detect(img);
    ASSERT_TRUE(d.detected) << "frame " << index;
    EXPECT_TRUE(d.square_outline) << "frame " << index;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << "frame " << index;
    EXPECT_LE(angle_error_deg(d, truth), 1.0) << "frame " << index;
    EXPECT_FALSE(without.detect(img).detected) << "frame " << index;
  }
}

// review12 (lead): the pad's colour model is for a coloured pad and is off on the canonical grey
// one (DetectorParams default; helideck_green.yaml turns it on). With it on, robust_eval --seed 31
// --negative-effect contamination negative 3928 (a letter in a ring under dirt) passed as a helipad
// (a square-outline partial pose: the model's H-edge pairs read its contradictions as covered);
// with the default it is refused. The control shows the frame still exercises the rule.
TEST(PadColour, IsOffOnTheGreyPadWhereItLetADecoyUnderDirtThrough) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const render::FrameSpec spec = testing::robust_eval_negative(31, 3928, testing::NegativeEffect::kContamination);
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  ASSERT_GE(r.decoys.size(), 1u);
  EXPECT_EQ(r.decoys[0], "letter_in_ring");
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  EXPECT_FALSE(DetectorParams{}.pad_colour_covered);
  EXPECT_FALSE(Detector(DetectorParams{}, camera, mlp).detect(img).detected);
  DetectorParams on;
  on.pad_colour_covered = true;
  on.pad_colour_any_light = false;  // vshad5: in any light the model refuses it too
  EXPECT_TRUE(Detector(on, camera, mlp).detect(img).detected) << "control: the model on lets the decoy through";
}

// vshad5: the square's pad level by the zone's border, guarded: the vote counts only when the
// losing level holds at most square_border_max_minority (0.1) of the border's votes.
// Under two cast shadows robust_eval --seed 3 --negative-effect shadows negative 605 (a grey
// square, a letter in a ring and lines) has its border split by a shadow's edge (167 of 569 votes
// below the split) and passed as a square-outline pose with the unguarded rule (more than twice
// the votes: square_border_max_minority 1/3); with the guard it is refused.
TEST(SquareOutline, TheBorderVoteIsRefusedWhereAShadowSplitsTheBorder) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const render::FrameSpec spec = testing::robust_eval_negative(3, 605, testing::NegativeEffect::kShadows);
  cv::Mat img;
  renderer.render(spec, img);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  EXPECT_FALSE(DetectorParams{}.square_pad_by_border);
  EXPECT_FALSE(Detector(DetectorParams{}, camera, mlp).detect(img).detected);
  DetectorParams guarded;
  guarded.square_pad_by_border = true;
  EXPECT_FALSE(Detector(guarded, camera, mlp).detect(img).detected);
  DetectorParams unguarded = guarded;
  unguarded.square_border_max_minority = 1.0 / 3.0;
  EXPECT_TRUE(Detector(unguarded, camera, mlp).detect(img).detected) << "control: the unguarded vote lets the decoy through";
}

TEST(SquareOutline, TheBorderVotesGuardOutsideItsDomainIsAnInputError) {
  for (const double bad : {0.0, -0.1, 0.34, 1.0, std::numeric_limits<double>::quiet_NaN()}) {
    DetectorParams p;
    p.square_border_max_minority = bad;
    EXPECT_THROW(p.check(), InputError) << bad;
  }
  DetectorParams p;
  p.square_border_max_minority = 1.0 / 3.0;
  EXPECT_NO_THROW(p.check());
}

// vshad5: the pad's colour model in any light. A shadow scales luma and colour alike: the green
// pad in a shadow (0.45 of the light: 29, 20) or in more light (1.3x: 85, 57), and the white H in
// half light (117, 0) are the helipad's, foreign only without any_light (review12 item 2); brown
// dirt at the pad's luma (58, 12) stays foreign, and grey (the H in a deep shadow, as dirt) below
// the pad's luma is left as before. pad_in_other_light: the pad's own ratio at another luma.
TEST(PadColour, InAnyLightThePadAndTheMarkInAShadowAreNotForeignButDirtIs) {
  const detail::PadColourModel lit = detail::pad_colour_model(65.3, 44.0, 235.0, 0.0, 12.0);
  const detail::PadColourModel any = detail::pad_colour_model(65.3, 44.0, 235.0, 0.0, 12.0, true);
  EXPECT_TRUE(lit.foreign(117.0, 0.0));
  EXPECT_FALSE(any.foreign(117.0, 0.0));
  EXPECT_TRUE(lit.foreign(85.0, 57.0));
  EXPECT_FALSE(any.foreign(85.0, 57.0));
  EXPECT_FALSE(any.foreign(29.0, 20.0));
  EXPECT_TRUE(any.foreign(58.0, 12.0));
  EXPECT_TRUE(any.foreign(50.0, 0.0));
  // The model measured in a shadow (pad 29, 20; H 106, 0): the lit pad beside it.
  const detail::PadColourModel shade = detail::pad_colour_model(29.0, 20.0, 106.0, 0.0, 12.0, true);
  EXPECT_TRUE(detail::pad_colour_model(29.0, 20.0, 106.0, 0.0, 12.0).foreign(65.0, 44.0));
  EXPECT_FALSE(shade.foreign(65.0, 44.0));
  EXPECT_TRUE(any.pad_in_other_light(29.0, 20.0));
  EXPECT_TRUE(shade.pad_in_other_light(65.0, 44.0));
  EXPECT_FALSE(any.pad_in_other_light(58.0, 12.0));
  EXPECT_FALSE(any.pad_in_other_light(94.0, 0.0));
  EXPECT_FALSE(any.pad_in_other_light(10.0, 7.0)) << "the pad's ray within the margin of grey: not told from grey";
  EXPECT_FALSE(lit.pad_in_other_light(29.0, 20.0)) << "only with any_light";
}

// vshad5: the helideck's decoys under two cast shadows that the pad's colour model read as covered
// (robust_eval --per-case 0 --negatives 5000 --negative-effect shadows --look helideck_green):
// seed 3 negatives 605 and 778 (a letter in a ring on a green square, ring-fallback partial poses:
// the shadowed green pad where the mark should be counted as covered, not as bare pad) and seed 11
// negative 1378 (an odd H: the lit pad beside the model's shadowed one read as foreign). Refused
// with the model in any light (the helideck file's settings), passed without it.
TEST(PadColour, InAnyLightTheHelidecksDecoysUnderShadowsAreRefused) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const render::HelipadLook look = render::HelipadLook::helideck_green();
  DetectorParams off = testing::params_for(look);
  ASSERT_TRUE(off.pad_colour_covered && off.pad_colour_any_light);
  off.pad_colour_any_light = false;
  // vshad6: its rules refuse seed 3 negative 778 as well (the control failed with them on).
  off.marks_level_any_light = false;
  off.verify_notch_paint_robust = false;
  off.pad_ray_not_foreign = false;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector with(testing::params_for(look), camera, mlp), without(off, camera, mlp);
  cv::Mat img;
  for (const auto& [seed, index] : {std::pair{3, 605}, std::pair{3, 778}, std::pair{11, 1378}}) {
    render::FrameSpec spec = testing::robust_eval_negative(static_cast<std::uint64_t>(seed), index, testing::NegativeEffect::kShadows);
    spec.scene.look = look;
    renderer.render(spec, img);
    EXPECT_FALSE(with.detect(img).detected) << "seed " << seed << " negative " << index;
    EXPECT_TRUE(without.detect(img).detected) << "control: seed " << seed << " negative " << index;
  }
}

}  // namespace
}  // namespace shipland::vision
