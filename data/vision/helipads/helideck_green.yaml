# A real helideck (CAP 437 style): dark green square, yellow ring, white H. The zone is the green
# ground (render's HelipadLook::helideck_green() is sRGB (38, 82, 52): hue ~140 deg, saturation
# ~0.54). The hue and saturation bounds are configuration chosen for that colour, not measurements
# of a real deck: set them from a photograph of yours.
name: helideck_green
geometry:
  size_m: 13.0
  ring_outer_frac: 0.42
  ring_inner_frac: 0.36
  h_height_frac: 0.40
  h_width_frac: 0.30
  h_stroke_frac: 0.075
  h_crossbar_frac: 0.075
zone_hsv:
  hue_min_deg: 90
  hue_max_deg: 190
  sat_min: 0.25
  sat_max: 1.0
  val_min: 0.06
  val_max: 0.9
polarity: bright_marks
# The deck around the pad is not of the pad's colour: fill each zone blob's convex hull, so that
# marks beside an occluder or dirt on the pad's border stay in the zone (docs/vision.md).
zone_fill: convex_hull
# The pad is coloured: dirt as bright as the green but of another colour counts as covered, not as
# bare pad (the pad's colour model, DetectorParams::pad_colour_covered; off on a grey pad).
pad_colour_model: true
