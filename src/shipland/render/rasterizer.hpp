#pragma once
// Exact, anti-aliased rendering of a deck scene (scene.hpp) seen by a CameraModel at T_C_D.
//
// Method. Every pixel is the square [u-1/2, u+1/2] x [v-1/2, v+1/2] (OpenCV convention: (0, 0) is
// the centre of the top-left pixel). Its four corners are undistorted (exactly, through
// CameraModel::undistort, tabulated once per camera) and their rays cast onto the deck plane z_D = 0:
// the pixel's footprint there is a convex quad. A pixel's value is the area-weighted mix of the
// colours inside its footprint: the area of footprint ∩ shape is computed exactly (polygon
// clipping; triangle + circular-sector decomposition for circles). Only pixels whose footprint
// crosses a shape boundary need that; the image is walked as a quadtree of tiles (16 px down to
// 1 px) and any tile whose footprint lies wholly inside or outside every layer is filled with one
// colour. The cost is thus proportional to the image area / 256 plus the length of the edges.
// This is the reference path, used with distortion or when the horizon is in view.
//
// Span path (no distortion and every pixel sees the deck: the usual case). The deck-to-image map is
// then a homography, so the scene's convex polygons are convex polygons in the image (clipped first
// to the part of the deck in front of the camera) and its circles are ellipses (conics). Each row
// is cut into runs at the columns where a piece starts or stops touching, or wholly covering, the
// row's pixels (from the polygons' edge lines and the ellipses' row chords); a run takes the colour
// of the highest colour layer wholly covering it (shadows above applied), written at once (memset),
// unless a piece above that layer (or the pad's own edge) is partly in. There each pixel gets the
// exact area of its square inside each polygon, in the image (closed form when one edge crosses it,
// clipping of the square at corners), and inside each ellipse, in the image too (an affine map
// takes the ellipse to the unit disk and the square to a parallelogram:
// unit_disk_parallelogram_area). The two paths agree within 1 DN (mean 0.00025 DN; test
// Rasterizer.ImageSpaceSpansAgreeWithTheReferencePathWithin1Dn).
//
// Exactness. The footprint's corners are exact; its edges are straight on the deck without
// distortion (a homography maps lines to lines) and curve by a negligible second-order amount with
// it; coverage is measured as deck area, which differs from image area by the change of the
// perspective scale across one pixel (relative 1e-3 at most for the paper's camera). Tests check
// edge positions to better than 0.05 px.
//
// No allocation per frame after the first frame of a given image size.
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/core/pose.hpp"
#include "shipland/render/scene.hpp"

namespace shipland::render {

/// Diagnostics of one rasterisation.
struct RasterStats {
  double pad_area_px = 0.0;     ///< sum over the image of the pad layer's coverage (its visible area, px^2)
  std::int64_t exact_pixels = 0;  ///< pixels that needed the exact coverage computation
  std::int64_t uniform_tiles = 0; ///< tiles filled with one colour
  bool deck_visible = true;     ///< false if the camera is on or below the deck plane (image = sky)
};

class Rasterizer {
 public:
  /// Validates the camera (InputError) and tabulates the undistorted pixel corners if it has
  /// distortion (one-time cost, about 0.1 s for 640 x 480).
  explicit Rasterizer(const CameraModel& camera);

  const CameraModel& camera() const { return camera_; }

  /// Renders `scene` for the camera at pose T_C_D (camera from deck) into `image_bgr`: CV_8UC3, the
  /// camera's size; (re)allocated only if it has another size or type. If `pad_coverage` is not
  /// null it receives the pad layer's coverage per pixel (CV_32FC1, 0..1; all zero without one).
  RasterStats render(const Pose& T_C_D, const DeckScene& scene, cv::Mat& image_bgr, cv::Mat* pad_coverage = nullptr);

  /// true: always use the reference path (every pixel footprint ray-cast onto the deck, as with
  /// distortion) even where the image-space span path applies. For tests that compare the two.
  void set_reference_only(bool on) { reference_only_ = on; }
  /// Whether the last render() used the image-space span path.
  bool last_used_spans() const { return used_spans_; }

 private:
  /// A scene piece seen in the image (span path: no distortion, deck in view everywhere).
  struct Ellipse {  ///< image conic A u^2 + B u v + C v^2 + D u + E v + F < 0 inside
    double A = 0, B = 0, C = 0, D = 0, E = 0, F = 0;
    double y_min = 0, y_max = 0;
    Vec2 leftmost = Vec2::Zero(), rightmost = Vec2::Zero();
    /// The affine map w = L (p - centre), L = [[l11, l12], [0, l22]], takes the ellipse to the unit
    /// disk |w| <= 1 and a pixel square to a parallelogram of sides (l11, 0), (l12, l22); image
    /// areas are w areas / (l11 l22). half_diag: the parallelogram's circumradius about its centre.
    Vec2 centre = Vec2::Zero();
    double l11 = 0, l12 = 0, l22 = 0, half_diag = 0;
    double inv_ex2 = 0, inv_ey2 = 0;  ///< 1 / |(l11, 0)|^2, 1 / |(l12, l22)|^2
  };
  struct ImagePiece {
    int layer = 0;
    const DeckShape* shape = nullptr;
    bool annulus = false;
    int n = 0;                                   ///< polygon: half-planes a u + b v + c <= 0, (a, b) unit
    std::array<std::array<double, 4>, 16> line{};  ///< a, b, c, e = (|a| + |b|) / 2 (pixel half-extent)
    int nl = 0, nr = 0;                          ///< left / right bounding edges as u = m v + k
    std::array<Vec2, 16> left{}, right{};
    double y_min = 0, y_max = 0;
    Vec2 leftmost = Vec2::Zero(), rightmost = Vec2::Zero();
    Ellipse outer, inner;                        ///< annulus: its circles' images
    bool has_inner = false;
  };
  struct Spans {  ///< pixel index ranges in one row: touched [mix_lo, mix_hi), wholly inside [in_lo, in_hi)
    int mix_lo = 0, in_lo = 0, in_hi = 0, mix_hi = 0;
  };
  struct Active {  ///< a piece meeting the current row (compact: the per-run loops read only this)
    int piece = 0;                ///< index into pieces_
    int layer = 0;
    bool annulus = false;
    bool multiply = false;        ///< its layer is a shadow
    std::uint8_t state = 0;       ///< on the current run: 0 out, 1 in, 2 mixed
    Spans outer, inner;           ///< inner: the annulus' hole
  };
  bool setup_spans(const Pose& T_C_D);
  void render_spans();
  Spans polygon_spans(const ImagePiece& p, double y0, double y1) const;
  Spans ellipse_spans(const Ellipse& e, double y0, double y1) const;
  double polygon_pixel_coverage(const ImagePiece& p, int x, int y) const;
  static double ellipse_pixel_coverage(const Ellipse& e, int x, int y);
  void span_fill(int y, int xa, int xb, int top, std::size_t first_above, bool pad_in);
  void span_pixel_exact(int x, int y, int top, std::size_t first_above, std::uint8_t pad_state);

  struct Footprint;
  struct Corner {
    Vec2 p = Vec2::Zero();  ///< deck point of a pixel corner
    bool ok = false;        ///< its ray meets the deck in front of the camera
  };
  using Corners = std::array<Corner, 4>;  ///< (x0,y0), (x1,y0), (x1,y1), (x0,y1)
  void set_pose(const Pose& T_C_D);
  Vec2 normalized_corner(int ix, int iy) const;
  bool deck_point(const Vec2& xn, Vec2& p_D) const;
  Corner corner(int ix, int iy) const;
  bool footprint(const Corners& c, Footprint& f) const;
  void tile(int x0, int y0, int x1, int y1, int depth, const Corners& c);
  void leaf(int x0, int y0, int x1, int y1, int depth);
  void pixel_exact(int x, int y, const Footprint& f, const std::uint8_t* states);
  void pixel_point_sample(int x, int y);
  void fill(int x0, int y0, int x1, int y1, const std::uint8_t* states);
  void write_pixel(int x, int y, double b, double g, double r, double pad_cov);

  CameraModel camera_;
  bool distorted_ = false;
  std::vector<float> corner_delta_;  ///< per pixel corner: undistorted minus linear normalised coordinate (x, y)
  // Per frame.
  Mat3 G_ = Mat3::Identity();        ///< normalised image point (x, y, 1) -> deck (X, Y, W), p_D = (X/W, Y/W)
  const DeckScene* scene_ = nullptr;
  bool has_multiply_ = false;
  cv::Mat* image_ = nullptr;
  float* cov_ = nullptr;
  std::size_t cov_stride_ = 0;
  std::vector<std::uint8_t> states_;  ///< per recursion depth, per layer: 0 out, 1 in, 2 mixed
  std::vector<std::array<std::uint8_t, 3>> layer_bgr_;  ///< 8-bit colour per layer; background last
  RasterStats stats_;
  bool reference_only_ = false;
  bool used_spans_ = false;
  // Span path, per frame (reused: no allocation after warm-up).
  std::vector<ImagePiece> pieces_;
  std::vector<Active> active_;              ///< pieces meeting the current row, in layer order
  std::vector<std::int64_t> breaks_;        ///< (column << 20) | active index: where a piece's state may change
  std::vector<std::uint8_t> run_row_;       ///< one row of a uniform colour, BGR
};

}  // namespace shipland::render
