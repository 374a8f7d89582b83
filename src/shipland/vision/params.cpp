#include "shipland/vision/params.hpp"

#include <cmath>

#include <fmt/format.h>

#include "shipland/core/error.hpp"

namespace shipland::vision {

namespace {

void require(bool ok, const std::string& field, double value, const std::string& expected) {
  if (!ok) throw InputError(fmt::format("detector parameter {} = {}: expected {}", field, value, expected));
}
void fraction(double v, const std::string& field) {
  require(std::isfinite(v) && v >= 0.0 && v <= 1.0, field, v, "a fraction in [0, 1]");
}
void odd_kernel(int k, const std::string& field) {
  require(k >= 1 && k <= 15 && k % 2 == 1, field, k, "an odd kernel size 1..15 pixels");
}

}  // namespace

void HsvRange::check(const std::string& name) const {
  require(std::isfinite(hue_min_deg) && hue_min_deg >= 0 && hue_min_deg <= 360, name + ".hue_min_deg", hue_min_deg,
          "0..360 degrees");
  require(std::isfinite(hue_max_deg) && hue_max_deg >= 0 && hue_max_deg <= 360, name + ".hue_max_deg", hue_max_deg,
          "0..360 degrees");
  fraction(sat_min, name + ".sat_min");
  fraction(sat_max, name + ".sat_max");
  fraction(val_min, name + ".val_min");
  fraction(val_max, name + ".val_max");
  require(sat_min <= sat_max, name + ".sat_min", sat_min, "<= sat_max");
  require(val_min <= val_max, name + ".val_min", val_min, "<= val_max");
}

int QuarterLimits::points(double area) const { return static_cast<int>(std::ceil(area / (step_frac * step_frac))); }

void QuarterLimits::check(const std::string& name) const {
  // At least 1/64 stroke: the grid over the ring's inner disc has (0.72 S / step)^2 points.
  require(std::isfinite(step_frac) && step_frac >= 1.0 / 64 && step_frac <= 0.5, name + ".step_frac", step_frac, "[1/64, 0.5] strokes");
  const auto in_range = [&](double v, const char* field, double hi) {
    require(std::isfinite(v) && v >= 0 && v <= hi, name + "." + field, v, fmt::format("[0, {}]", hi));
  };
  in_range(band_out_frac, "band_out_frac", 2.0);
  in_range(band_out_coarse_frac, "band_out_coarse_frac", 2.0);
  in_range(band_out_min_px, "band_out_min_px", 8.0);
  in_range(band_in_frac, "band_in_frac", 0.5);
  in_range(band_in_coarse_frac, "band_in_coarse_frac", 0.5);
  require(band_in_coarse_frac < 0.5, name + ".band_in_coarse_frac", band_in_coarse_frac, "< 0.5 (the bars' centre)");
  in_range(band_in_min_px, "band_in_min_px", 8.0);
  fraction(paint_min_frac, name + ".paint_min_frac");
  fraction(bare_max_frac, name + ".bare_max_frac");
  require(bare_max_frac < paint_min_frac, name + ".bare_max_frac", bare_max_frac, "< paint_min_frac");
  fraction(colour_frac, name + ".colour_frac");
  in_range(flat_px, "flat_px", 4.0);
  in_range(min_paint_in_area, "min_paint_in_area", 8.0);
  in_range(min_other_area, "min_other_area", 8.0);
  require(max_contradictions >= 0, name + ".max_contradictions", max_contradictions, ">= 0");
  require(std::isfinite(occluder_margin_frac) && occluder_margin_frac > 0 && occluder_margin_frac <= colour_frac, name + ".occluder_margin_frac",
          occluder_margin_frac, "in (0, colour_frac] of the ring's contrast");
  require(std::isfinite(occluder_min_area) && occluder_min_area > 0 && occluder_min_area <= 8.0, name + ".occluder_min_area", occluder_min_area,
          "in (0, 8] strokes squared");
}

void DetectorParams::check() const {
  helipad.check();
  zone_hsv.check("zone_hsv");
  require(decimation == 0 || decimation == 1 || decimation == 2 || decimation == 4, "decimation", decimation,
          "0 (automatic), 1, 2 or 4");
  require(min_stroke_working_px >= 1.0 && min_stroke_working_px <= 64.0, "min_stroke_working_px", min_stroke_working_px,
          "1..64 working pixels");
  require(row_pair_min_decimation == 4 || row_pair_min_decimation == 8 || row_pair_min_decimation == 16,
          "row_pair_min_decimation", row_pair_min_decimation, "4, 8 or 16");
  require(min_working_width_px >= 64 && min_working_width_px <= 8192, "min_working_width_px", min_working_width_px,
          "64..8192 pixels");
  odd_kernel(mean_kernel_px, "mean_kernel_px");
  odd_kernel(opening_kernel_px, "opening_kernel_px");
  odd_kernel(zone_median_kernel_px, "zone_median_kernel_px");
  odd_kernel(marks_median_kernel_px, "marks_median_kernel_px");
  require(std::isfinite(min_zone_area_px) && min_zone_area_px >= 0, "min_zone_area_px", min_zone_area_px, ">= 0");
  require(std::isfinite(min_mark_area_px) && min_mark_area_px >= 4, "min_mark_area_px", min_mark_area_px, ">= 4");
  fraction(min_mark_contrast, "min_mark_contrast");
  fraction(min_hole_area_frac, "min_hole_area_frac");
  fraction(mlp_min_probability, "mlp_min_probability");
  require(signature_samples >= 32 && signature_samples <= 1024, "signature_samples", signature_samples, "32..1024");
  require(std::isfinite(signature_min_prominence) && signature_min_prominence > 0 && signature_min_prominence < 1,
          "signature_min_prominence", signature_min_prominence, "in (0, 1)");
  require(std::isfinite(centre_tolerance) && centre_tolerance > 0 && centre_tolerance < 1, "centre_tolerance",
          centre_tolerance, "in (0, 1)");
  require(std::isfinite(bar_line_tolerance) && bar_line_tolerance > 0 && bar_line_tolerance < 1,
          "bar_line_tolerance", bar_line_tolerance, "in (0, 1)");
  require(std::isfinite(area_ratio_tolerance) && area_ratio_tolerance > 0 && area_ratio_tolerance < 1,
          "area_ratio_tolerance", area_ratio_tolerance, "in (0, 1)");
  require(edge_samples >= 3 && edge_samples <= 64, "edge_samples", edge_samples, "3..64");
  require(ring_edge_samples >= 0 && ring_edge_samples <= 512, "ring_edge_samples", ring_edge_samples, "0..512");
  require(std::isfinite(edge_search_frac) && edge_search_frac > 0.05 && edge_search_frac <= 1.0, "edge_search_frac",
          edge_search_frac, "in (0.05, 1]");
  fraction(min_verify_contrast, "min_verify_contrast");
  fraction(verify_h_fraction, "verify_h_fraction");
  fraction(verify_ground_fraction, "verify_ground_fraction");
  fraction(verify_ring_fraction, "verify_ring_fraction");
  fraction(verify_ring_fraction_h_only, "verify_ring_fraction_h_only");
  fraction(verify_ring_contrast_ratio, "verify_ring_contrast_ratio");
  require(std::isfinite(max_reprojection_rms_px) && max_reprojection_rms_px > 0, "max_reprojection_rms_px",
          max_reprojection_rms_px, "> 0 pixels");
  require(std::isfinite(edge_profile_step_px) && edge_profile_step_px > 0 && edge_profile_step_px <= 1.0,
          "edge_profile_step_px", edge_profile_step_px, "in (0, 1] pixels");
  require(std::isfinite(edge_sample_spacing_px) && edge_sample_spacing_px >= 0.5 && edge_sample_spacing_px <= 50,
          "edge_sample_spacing_px", edge_sample_spacing_px, "in [0.5, 50] pixels");
  require(max_edge_samples >= 3 && max_edge_samples <= 256, "max_edge_samples", max_edge_samples, "3..256");
  require(max_square_edge_samples >= 3 && max_square_edge_samples <= 512, "max_square_edge_samples",
          max_square_edge_samples, "3..512");
  require(std::isfinite(edge_outlier_px) && edge_outlier_px > 0 && edge_outlier_px <= 10, "edge_outlier_px",
          edge_outlier_px, "in (0, 10] pixels");
  require(std::isfinite(pixel_sigma_floor_px) && pixel_sigma_floor_px > 0 && pixel_sigma_floor_px < 10,
          "pixel_sigma_floor_px", pixel_sigma_floor_px, "in (0, 10) pixels");
  // vquad block.
  require(partial_min_h_lines >= 2 && partial_min_h_lines <= 12, "partial_min_h_lines", partial_min_h_lines, "2..12");
  require(partial_min_ring_points >= 0 && partial_min_ring_points <= 1024, "partial_min_ring_points", partial_min_ring_points,
          "0..1024");
  require(partial_ring_points_per_side >= 0 && partial_ring_points_per_side <= 256, "partial_ring_points_per_side",
          partial_ring_points_per_side, "0..256");
  require(std::isfinite(partial_edge_offset_frac) && partial_edge_offset_frac > 0 && partial_edge_offset_frac <= 1,
          "partial_edge_offset_frac", partial_edge_offset_frac, "in (0, 1] (fraction of the H's stroke)");
  fraction(partial_edge_min_fraction, "partial_edge_min_fraction");
  // vsquare
  require(square_max_outlines >= 0 && square_max_outlines <= 16, "square_max_outlines", square_max_outlines, "0..16");
  require(square_max_poses >= 0 && square_max_poses <= 24, "square_max_poses", square_max_poses, "0..24");
  fraction(square_min_support, "square_min_support");
  fraction(square_min_h_fraction_seen, "square_min_h_fraction_seen");
  fraction(square_min_h_fraction_all, "square_min_h_fraction_all");
  fraction(square_max_bad_line_fraction, "square_max_bad_line_fraction");
  fraction(square_covered_min_fraction, "square_covered_min_fraction");
  fraction(partial_dirty_edge_scatter_frac, "partial_dirty_edge_scatter_frac");  // vcont
  require(std::isfinite(verify_max_chi2_per_dof) && verify_max_chi2_per_dof >= 0, "verify_max_chi2_per_dof",
          verify_max_chi2_per_dof, ">= 0 (0: no limit)");
  require(sparse_h_min_support >= 3 && sparse_h_min_support <= 21, "sparse_h_min_support", sparse_h_min_support, "3..21 samples");
  require(sparse_pairs_min_support >= 4 && sparse_pairs_min_support <= 48, "sparse_pairs_min_support", sparse_pairs_min_support,
          "4..48 pairs");
  require(sparse_max_contradictions >= 0 && sparse_max_contradictions <= 4, "sparse_max_contradictions", sparse_max_contradictions,
          "0..4");
  require(std::isfinite(verify_ring_max_ellipticity) && verify_ring_max_ellipticity > 0, "verify_ring_max_ellipticity",
          verify_ring_max_ellipticity, "> 0 (relative to the ring's radius)");
  require(std::isfinite(verify_ring_ellipticity_sigmas) && verify_ring_ellipticity_sigmas >= 0, "verify_ring_ellipticity_sigmas",
          verify_ring_ellipticity_sigmas, ">= 0 standard errors");
  require(std::isfinite(verify_ring_shape_outlier_px) && verify_ring_shape_outlier_px > 0, "verify_ring_shape_outlier_px",
          verify_ring_shape_outlier_px, "> 0 px");
  require(std::isfinite(verify_ring_shape_ground_ratio) && verify_ring_shape_ground_ratio > 0, "verify_ring_shape_ground_ratio",
          verify_ring_shape_ground_ratio, "> 0");
  require(verify_ring_shape_min_probes >= 6 && verify_ring_shape_min_probes <= 32, "verify_ring_shape_min_probes",
          verify_ring_shape_min_probes, "6..32 probes");
  require(verify_notch_min_lines >= 0 && verify_notch_min_lines <= 6, "verify_notch_min_lines", verify_notch_min_lines,
          "0..6 edges");  // vcont
  require(std::isfinite(verify_notch_paint_step_frac) && verify_notch_paint_step_frac >= 0.1 && verify_notch_paint_step_frac <= 1.0,
          "verify_notch_paint_step_frac", verify_notch_paint_step_frac, "in [0.1, 1] strokes");
  require(std::isfinite(verify_notch_paint_edge_frac) && verify_notch_paint_edge_frac >= 0 && verify_notch_paint_edge_frac < 0.5,
          "verify_notch_paint_edge_frac", verify_notch_paint_edge_frac, "in [0, 0.5) strokes");
  require(std::isfinite(verify_notch_paint_edge_px) && verify_notch_paint_edge_px >= 0, "verify_notch_paint_edge_px",
          verify_notch_paint_edge_px, ">= 0 px");
  require(std::isfinite(verify_notch_paint_white_frac) && verify_notch_paint_white_frac > 0 && verify_notch_paint_white_frac <= 1,
          "verify_notch_paint_white_frac", verify_notch_paint_white_frac, "in (0, 1] of the mark's contrast");
  require(std::isfinite(verify_notch_paint_grey_frac) && verify_notch_paint_grey_frac > 0 &&
              verify_notch_paint_grey_frac < verify_notch_paint_white_frac,
          "verify_notch_paint_grey_frac", verify_notch_paint_grey_frac, "in (0, verify_notch_paint_white_frac)");
  require(std::isfinite(verify_notch_paint_colour_frac) && verify_notch_paint_colour_frac > 0, "verify_notch_paint_colour_frac",
          verify_notch_paint_colour_frac, "> 0 of the mark's contrast");
  require(verify_notch_paint_min_points >= 1, "verify_notch_paint_min_points", verify_notch_paint_min_points, ">= 1 point");
  fraction(verify_notch_paint_max_frac, "verify_notch_paint_max_frac");
  // vcont (18 Dec): the off edges' second measurement
  require(std::isfinite(verify_remeasure_half_px) && verify_remeasure_half_px >= 0.25 && verify_remeasure_half_px <= 4,
          "verify_remeasure_half_px", verify_remeasure_half_px, "in [0.25, 4] px");
  require(std::isfinite(verify_remeasure_window_px) && verify_remeasure_window_px >= 1 && verify_remeasure_window_px <= 4,
          "verify_remeasure_window_px", verify_remeasure_window_px, "in [1, 4] px");
  fraction(verify_remeasure_min_fraction, "verify_remeasure_min_fraction");
  require(partial_border_min_pairs_ok >= 1 && partial_border_min_pairs_ok <= 8, "partial_border_min_pairs_ok", partial_border_min_pairs_ok,
          "1..8 (of an edge's 8 pairs)");
  require(partial_border_min_pairs_covered >= 1 && partial_border_min_pairs_covered <= 8, "partial_border_min_pairs_covered",
          partial_border_min_pairs_covered, "1..8 (of an edge's 8 pairs)");
  require(partial_border_places >= 2 && partial_border_places <= 16, "partial_border_places", partial_border_places, "2..16");
  require(partial_border_min_over >= 1 && partial_border_min_over <= partial_border_places, "partial_border_min_over",
          partial_border_min_over, "1..partial_border_places");
  require(std::isfinite(partial_border_offset_px) && partial_border_offset_px >= 0 && partial_border_offset_px <= 5,
          "partial_border_offset_px", partial_border_offset_px, "[0, 5] px");
  require(partial_border_tilt_deg == 0 || (std::isfinite(partial_border_tilt_deg) && partial_border_tilt_deg >= 2 && partial_border_tilt_deg <= 45),
          "partial_border_tilt_deg", partial_border_tilt_deg, "0 (off) or in [2, 45] deg");  // vocc9
  require(std::isfinite(partial_border_tilt_others_deg) && partial_border_tilt_others_deg > 0 && partial_border_tilt_others_deg <= 45,
          "partial_border_tilt_others_deg", partial_border_tilt_others_deg, "in (0, 45] deg");  // review15 S2
  require(std::isfinite(square_max_corner_rms_px) && square_max_corner_rms_px > 0, "square_max_corner_rms_px", square_max_corner_rms_px, "> 0 px");
  // vocc
  require(std::isfinite(square_complete_min_frac) && square_complete_min_frac >= 0 && square_complete_min_frac < square_complete_max_frac,
          "square_complete_min_frac", square_complete_min_frac, "0 .. square_complete_max_frac");
  require(std::isfinite(square_complete_max_frac) && square_complete_max_frac <= 2.0, "square_complete_max_frac", square_complete_max_frac, "<= 2");
  require(std::isfinite(square_band_above_pad) && square_band_above_pad > 0 && square_band_above_pad <= 4.0, "square_band_above_pad",
          square_band_above_pad, "(0, 4]");
  require(std::isfinite(square_open_min_depth_frac) && square_open_min_depth_frac > 0 && square_open_min_depth_frac <= 1.0,
          "square_open_min_depth_frac", square_open_min_depth_frac, "(0, 1]");
  require(square_merge_outlines >= 2 && square_merge_outlines <= 4, "square_merge_outlines", square_merge_outlines,
          "2..4 (at most 6 pairs per reading)");
  require(std::isfinite(square_merge_max_growth) && square_merge_max_growth >= 1.0 && square_merge_max_growth <= 10.0,
          "square_merge_max_growth", square_merge_max_growth, "[1, 10] (hull area / the pieces' area)");
  require(square_ramp_cut_px >= 0 && square_ramp_cut_px <= 4, "square_ramp_cut_px", square_ramp_cut_px, "0..4 working px (0: off)");  // vocc6
  require(square_edge_max_lines >= 4 && square_edge_max_lines <= 16, "square_edge_max_lines", square_edge_max_lines, "4..16 lines");  // vocc8
  require(square_edge_min_votes >= 4 && square_edge_min_votes <= 1000, "square_edge_min_votes", square_edge_min_votes, "4..1000 working px");
  square_quarter.check("square_quarter");
  require(std::isfinite(square_blur_ratio_prior) && square_blur_ratio_prior > 0 && square_blur_ratio_prior <= 100,
          "square_blur_ratio_prior", square_blur_ratio_prior, "(0, 100] (dimensionless prior sigma)");
  require(std::isfinite(pair_dirt_min_dark_dn) && pair_dirt_min_dark_dn > 0 && pair_dirt_min_dark_dn <= 64, "pair_dirt_min_dark_dn",
          pair_dirt_min_dark_dn, "(0, 64] DN");
  require(std::isfinite(pair_dirt_min_chroma_dn) && pair_dirt_min_chroma_dn > 0 && pair_dirt_min_chroma_dn <= foreign_chroma_margin_dn,
          "pair_dirt_min_chroma_dn", pair_dirt_min_chroma_dn, "(0, foreign_chroma_margin_dn] DN");
  require(marks_level_min_samples >= 2 && marks_level_min_samples <= 64, "marks_level_min_samples", marks_level_min_samples,
          "[2, 64] (supporting samples)");
  require(std::isfinite(square_border_max_minority) && square_border_max_minority > 0 && square_border_max_minority <= 1.0 / 3.0,
          "square_border_max_minority", square_border_max_minority, "(0, 1/3] (fraction of the border's votes)");
  require(std::isfinite(foreign_chroma_margin_dn) && foreign_chroma_margin_dn > 0 && foreign_chroma_margin_dn <= 255.0,
          "foreign_chroma_margin_dn", foreign_chroma_margin_dn, "(0, 255] DN");
  require(std::isfinite(occluded_max_corner_rms_px) && occluded_max_corner_rms_px > 0, "occluded_max_corner_rms_px", occluded_max_corner_rms_px, "> 0 px");
  require(occluded_h_min_support >= 3 && occluded_h_min_support <= 21, "occluded_h_min_support", occluded_h_min_support, "3..21 samples");
  require(occluded_edge_min_covered >= 1 && occluded_edge_min_covered <= 8, "occluded_edge_min_covered", occluded_edge_min_covered, "1..8 pairs");
  require(occluded_pairs_min_support >= 4 && occluded_pairs_min_support <= 48, "occluded_pairs_min_support", occluded_pairs_min_support,
          "4..48 pairs");
  // vcont3
  require(occluder_corners_min_left >= 1 && occluder_corners_min_left <= 12, "occluder_corners_min_left", occluder_corners_min_left,
          "1..12 corners");
  // Robustness block (vrobust).
  require(std::isfinite(bar_mark_ratio) && bar_mark_ratio >= 0 && bar_mark_ratio <= 4, "bar_mark_ratio",
          bar_mark_ratio, "0..4");
  fraction(bar_mark_min_contrast, "bar_mark_min_contrast");
  require(std::isfinite(verify_local_ratio) && verify_local_ratio >= 0 && verify_local_ratio <= 4,
          "verify_local_ratio", verify_local_ratio, "0..4");
  fraction(verify_local_h_fraction, "verify_local_h_fraction");
  fraction(verify_local_ring_fraction, "verify_local_ring_fraction");
  fraction(verify_local_ring_fraction_h_only, "verify_local_ring_fraction_h_only");
  fraction(verify_covered_min_fraction, "verify_covered_min_fraction");
  require(std::isfinite(verify_local_min_stroke_px) && verify_local_min_stroke_px >= 0, "verify_local_min_stroke_px",
          verify_local_min_stroke_px, ">= 0 pixels");
  require(std::isfinite(verify_max_rms_px) && verify_max_rms_px > 0, "verify_max_rms_px", verify_max_rms_px, "> 0 pixels");
  require(std::isfinite(pose_robust_k_sigma) && pose_robust_k_sigma >= 0, "pose_robust_k_sigma", pose_robust_k_sigma,
          ">= 0 sigmas (0 = least squares)");
  require(std::isfinite(pose_line_systematic_px) && pose_line_systematic_px >= 0, "pose_line_systematic_px",
          pose_line_systematic_px, ">= 0 pixels");
  require(std::isfinite(verify_line_max_px) && verify_line_max_px > 0, "verify_line_max_px", verify_line_max_px, "> 0 pixels");
  fraction(verify_max_bad_line_fraction, "verify_max_bad_line_fraction");
  require(std::isfinite(track_margin_frac) && track_margin_frac >= 0 && track_margin_frac <= 5, "track_margin_frac",
          track_margin_frac, "0..5");
  // vspeed3 block.
  require(std::isfinite(mirror_abandon_cost_ratio) && (mirror_abandon_cost_ratio == 0 || mirror_abandon_cost_ratio >= 2),
          "mirror_abandon_cost_ratio", mirror_abandon_cost_ratio, "0 (off) or >= 2");
  require(mirror_abandon_after_iterations >= 0 && mirror_abandon_after_iterations <= 15, "mirror_abandon_after_iterations",
          mirror_abandon_after_iterations, "0..15");
  require(std::isfinite(mirror_merge_px) && mirror_merge_px >= 0 && mirror_merge_px <= 1, "mirror_merge_px",
          mirror_merge_px, "0..1 pixels (0 = off)");
  // vspeed4 block.
  require(std::isfinite(quick_max_corner_rms_px) && quick_max_corner_rms_px > 0, "quick_max_corner_rms_px",
          quick_max_corner_rms_px, "> 0 pixels");
  // lead
  require(std::isfinite(max_square_edge_bias_px) && max_square_edge_bias_px > 0, "max_square_edge_bias_px",
          max_square_edge_bias_px, "> 0 pixels");
  require(std::isfinite(max_mark_dilation_anisotropy_px) && max_mark_dilation_anisotropy_px > 0,
          "max_mark_dilation_anisotropy_px", max_mark_dilation_anisotropy_px, "> 0 pixels");
}

}  // namespace shipland::vision
