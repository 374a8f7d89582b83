#pragma once
// The scene around the heliport: the deck, the sea beyond it, the ship's hangar, grey regions,
// deck lines and numbers, decoys a careless detector would take for the helipad, contamination and
// wear of the marks (the paper's fig. 23) and hard shadows. Everything flat is a deck-plane layer
// (exact, scene.hpp); the hangar is a 3-D box drawn over the deck in image space (3-D objects
// hide what is behind them, and count as occluders in the ground truth).
//
// All sizes are in helipad sizes S (the square's side) unless the name says otherwise, so one
// scenario file works for the 0.19 m bench pad and a 13 m frigate deck.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/core/helipad.hpp"
#include "shipland/core/pose.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/scene.hpp"

namespace shipland::render {

/// Decoys: shapes that share some features of the helipad.
enum class DecoyKind {
  kLoneH,         ///< an H (canonical proportions) without ring, on a grey square
  kLoneRing,      ///< a ring without H, on a grey square
  kLetterInRing,  ///< another letter (T, L, E, F, I, X) inside a ring, on a grey square
  kOddH,          ///< an H of other proportions inside a ring, on a grey square
  kGreySquare,    ///< a plain grey square (heliport colour)
  kLines,         ///< long white deck lines
  kNumber,        ///< a white deck number (7-segment digits)
};
/// Names used in scenario files: lone_h, lone_ring, letter_in_ring, odd_h, grey_square, lines, number.
const char* decoy_name(DecoyKind kind);
/// Parses a name; throws InputError listing the valid names.
DecoyKind decoy_from_name(const std::string& name);
std::vector<DecoyKind> all_decoy_kinds();

struct SceneParams {
  bool helipad = true;                 ///< false: a negative image (no helipad; decoys only)
  HelipadLook look;                    ///< heliport, marks and deck colours
  Rgb sea{28, 52, 70};                 ///< beyond the deck edge (drawn in the deck plane)
  double deck_forward_sizes = 1.3;     ///< deck extent from the heliport centre toward the bow (to the hangar), S
  double deck_aft_sizes = 1.1;         ///< toward the stern, S
  double deck_half_width_sizes = 1.2;  ///< to each side, S
  bool deck_edge_lines = true;         ///< white perimeter line of the landing area
  double line_width_sizes = 0.02;      ///< width of deck lines, S
  bool hangar = true;                  ///< hangar box forward of the deck
  double hangar_height_sizes = 0.6;    ///< S
  double hangar_length_sizes = 1.5;    ///< S
  Rgb hangar_colour{168, 170, 174};
  int grey_regions = 2;                ///< random grey patches on the deck (hatches, non-slip paint)
  int decoys = 0;                      ///< number of random decoys
  std::vector<DecoyKind> decoy_kinds = all_decoy_kinds();  ///< kinds drawn from, uniformly
  double decoy_min_sizes = 0.4;        ///< decoy size range, S
  double decoy_max_sizes = 1.0;
  double wear = 0.0;                   ///< 0..1: marks faded toward the heliport colour by this fraction
  int dirt_blobs = 0;                  ///< dirt patches on the heliport (fig. 23 contamination)
  double dirt_size_sizes = 0.12;       ///< typical dirt patch radius, S
  int scratches = 0;                   ///< tyre marks / scratches across the heliport
  int shadows = 0;                     ///< hard shadows across the heliport (straight-edged)
  double shadow_factor = 0.45;         ///< light inside a shadow, relative (0 black .. 1 none); acts on the linear exposure
  /// Throws InputError naming the parameter and value.
  void check() const;
  bool operator==(const SceneParams&) const = default;
};

/// An axis-aligned box in the deck frame (a hangar, a superstructure), metres; z down, so a box
/// standing on the deck has max_D.z() = 0 and min_D.z() = -height.
struct Box3 {
  Vec3 min_D = Vec3::Zero();
  Vec3 max_D = Vec3::Zero();
  Rgb colour;
};

/// What build_scene made, for the ground truth and for drawing.
struct BuiltScene {
  DeckScene deck;
  std::vector<Box3> boxes;
  std::vector<std::string> decoys;  ///< kinds of the decoys placed
  std::vector<std::pair<Vec2, double>> placed;  ///< scratch of build_scene (decoy centres and radii)
  SceneParams checked_params;          ///< the parameters last validated into this object (checks
  HelipadGeometry checked_geometry;    ///< build strings, so equal ones are not checked again)
  bool checked = false;
};

/// Builds the scene for one image; random placements from `rng`. `geometry` is the helipad (also
/// the unit S of sizes, when params.helipad is false).
BuiltScene build_scene(const SceneParams& params, const HelipadGeometry& geometry, Rng& rng);
/// The same into `out`, reusing its buffers: no allocation once `out` has held a scene as large.
void build_scene(const SceneParams& params, const HelipadGeometry& geometry, Rng& rng, BuiltScene& out);

/// Draws the boxes (visible faces, far to near, lit by a fixed sun) over `image_bgr` and marks their
/// pixels in `occluder_mask` (CV_8UC1, 255 = hidden) if it is not null. Faces crossing the camera's
/// z = 0.01 m plane are clipped there.
void draw_boxes(const CameraModel& camera, const Pose& T_C_D, const std::vector<Box3>& boxes, cv::Mat& image_bgr,
                cv::Mat* occluder_mask);

/// Projects a closed 3-D polygon in C (clipped at z = 0.01 m, edges subdivided so that distortion
/// bends them) and fills it anti-aliased with `colour` in image (exact area coverage per pixel,
/// polygon_fill.hpp) and 255 in mask where at least half of a pixel is covered (each may be null).
void fill_polygon_C(const CameraModel& camera, const std::vector<Vec3>& polygon_C, const Rgb& colour,
                    cv::Mat* image_bgr, cv::Mat* mask);

}  // namespace shipland::render
