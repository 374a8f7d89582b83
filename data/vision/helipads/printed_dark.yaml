# A printed pad: dark H and ring on a light grey/white sheet (render's HelipadLook::dark_on_light()).
name: printed_dark
geometry:
  size_m: 0.19
  ring_outer_frac: 0.42
  ring_inner_frac: 0.36
  h_height_frac: 0.40
  h_width_frac: 0.30
  h_stroke_frac: 0.075
  h_crossbar_frac: 0.075
zone_hsv:
  hue_min_deg: 0
  hue_max_deg: 360
  sat_min: 0.0
  sat_max: 0.30
  val_min: 0.06
  val_max: 1.0
polarity: dark_marks
# The ring is printed in the H's ink: the model check counts a ring sample as ring only above the
# halfway level between sheet and ink. The deck around a printed sheet is usually darker than the
# sheet, i.e. between sheet and ink, and passed for ring at the default 0.25 (docs/vision.md).
ring_contrast_ratio: 0.5
# Read inverted, the white sheet is darker than the floor around it: the square's pad is the level
# that the zone's border does not vote for (DetectorParams::square_pad_by_border; off elsewhere).
pad_level_by_border: true
# The vote's guard (DetectorParams::square_border_max_minority, 0.1 by default): the sheet's zone
# has holes where dirt lies, whose borders are the sheet's own level and vote for it: up to a fifth
# of the votes here (robust_eval --look dark_on_light --seed 7, contamination: 185 of 200 found at
# 0.1, 190 at 0.2 and at the unguarded 1/3). A shadow splitting the border gave 29 % (canonical
# shadows decoy, seed 3 negative 605).
pad_level_border_max_minority: 0.2
# The sheet stands out from the floor, so motion blur moves the square's sides across its path as
# it moves the ink's edges: the sides take a share of the marks' fitted blur
# (DetectorParams::square_edge_bias_anisotropic; docs/vision.md "Pose accuracy"). Without it, 3 px
# of blur gave an angle RMS of 0.35 deg against 0.017 deg.
square_blur_share: true
# The notch's paint test on every robust pose (DetectorParams::verify_notch_paint_robust, on by
# default: a fat odd H's paint in the notch): off here. Read inverted, a dark occluder or dirt is
# the ink's colour and level, i.e. paint in the notch (robust_eval --look dark_on_light --seed 7:
# occlusion 163 -> 154, contamination 190 -> 180 with it on).
notch_paint_every_robust_pose: false
