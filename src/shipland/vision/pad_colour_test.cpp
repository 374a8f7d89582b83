// vcont4: the other looks under dirt. The pad's colour model (foreign_colour.hpp,
// DetectorParams::pad_colour_covered) and the square hypothesis's pad level by the zone's border
// (square_pad_by_border), on the frames of robust_eval's contamination stream at seed 7 that each
// rule gains (`robust_eval --per-case 200 --seed 7 --cases contamination --look L`, with and
// without `--no-pad-colour` / `--no-pad-by-border`).
#include <cstdint>

#include <gtest/gtest.h>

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
  EXPECT_TRUE(Detector(on, camera, mlp).detect(img).detected) << "control: the model on lets the decoy through";
}

// lead: the square's pad level by the zone's border is for a pad darker than its floor (the printed
// sheet, read inverted; printed_dark.yaml turns it on) and off on the canonical pad: there, under
// two cast shadows, the border's vote flipped and robust_eval --seed 3 --negative-effect shadows
// negative 605 (a grey square, a letter in a ring and lines) passed as a square-outline pose. With
// the default it is refused; the control shows the frame still exercises the rule.
TEST(SquareOutline, ThePadByTheBorderIsOffOnTheGreyPadWhereShadowsFlippedItsVote) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const render::FrameSpec spec = testing::robust_eval_negative(3, 605, testing::NegativeEffect::kShadows);
  cv::Mat img;
  renderer.render(spec, img);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  EXPECT_FALSE(DetectorParams{}.square_pad_by_border);
  EXPECT_FALSE(Detector(DetectorParams{}, camera, mlp).detect(img).detected);
  DetectorParams on;
  on.square_pad_by_border = true;
  EXPECT_TRUE(Detector(on, camera, mlp).detect(img).detected) << "control: the vote on lets the decoy through";
}

}  // namespace
}  // namespace shipland::vision
