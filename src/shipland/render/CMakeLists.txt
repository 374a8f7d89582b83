shipland_add_library(render
  SOURCES camera_response.cpp jpeg_model.cpp coverage.cpp scene.cpp rasterizer.cpp polygon_fill.cpp truth.cpp helipad_renderer.cpp scene_builder.cpp effects.cpp frame.cpp scenario.cpp sequence.cpp
  DEPS shipland::core fmt::fmt nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
shipland_add_test(render_test
  SOURCES coverage_test.cpp polygon_fill_test.cpp rasterizer_test.cpp effects_test.cpp sequence_test.cpp reference_test.cpp camera_response_test.cpp jpeg_model_test.cpp
  DEPS shipland::render)
# Per-pixel loops (effects, rasteriser) vectorise only if sqrt need not set errno; the code never
# takes the square root of a negative number nor reads errno; -fno-trapping-math lets the clamps
# (std::min/max) become vector selects. Neither changes any value.
target_compile_options(shipland_render PRIVATE -fno-math-errno -fno-trapping-math)
shipland_add_test(render_allocation_test SOURCES allocation_test.cpp DEPS shipland::render shipland_allocation_counter)
