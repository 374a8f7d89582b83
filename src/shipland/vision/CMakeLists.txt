shipland_add_library(vision
  SOURCES params.cpp shape.cpp classifier.cpp reconstruction.cpp image_ops.cpp contours.cpp zone_marks.cpp classify.cpp detector_pose.cpp detector.cpp robust.cpp partial_pose.cpp quarter_test.cpp square_outline.cpp square_edges.cpp ellipse_fit.cpp hull_fill.cpp
  DEPS shipland::core nlohmann_json::nlohmann_json fmt::fmt opencv_core opencv_imgproc opencv_calib3d)
shipland_add_test(vision_test
  SOURCES shape_test.cpp classifier_test.cpp ellipse_fit_test.cpp reconstruction_test.cpp fast_ops_test.cpp hull_fill_test.cpp
  DEPS shipland::vision)
shipland_add_test(vision_detector_test
  SOURCES detector_test.cpp robust_test.cpp partial_pose_test.cpp square_outline_test.cpp pad_colour_test.cpp shadow_decoy_test.cpp
  DEPS shipland::vision shipland::render)
shipland_add_test(vision_allocation_test SOURCES allocation_test.cpp DEPS shipland::vision shipland::render shipland_allocation_counter)
# vsquare: the square-outline hypothesis adds no allocation per frame (its own binary: it counts malloc).
shipland_add_test(vision_square_alloc_test SOURCES square_outline_alloc_test.cpp DEPS shipland::vision shipland::render shipland_allocation_counter)
