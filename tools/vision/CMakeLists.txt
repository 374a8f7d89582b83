# Reproducible generators of data/vision/ and the vision evaluation programs.
add_executable(train_classifier train_classifier.cpp)
target_link_libraries(train_classifier PRIVATE shipland::vision shipland::render shipland::io shipland_warnings)
add_executable(detect_eval detect_eval.cpp)
target_link_libraries(detect_eval PRIVATE shipland::vision shipland::render shipland::io shipland_warnings)
add_executable(pose_eval pose_eval.cpp)
target_link_libraries(pose_eval PRIVATE shipland::vision shipland::render shipland::io CLI11::CLI11 shipland_warnings)
add_executable(robust_eval robust_eval.cpp)
target_link_libraries(robust_eval PRIVATE shipland::vision shipland::render shipland::io shipland_cli shipland_warnings)  # shipland_cli: the helipad files' loader
add_executable(illumination_sweep illumination_sweep.cpp)
target_link_libraries(illumination_sweep PRIVATE shipland::vision shipland::render CLI11::CLI11 shipland_warnings)
# villum: the foreign image generator (not the render stage) and its campaign and regression test.
add_library(shipland_foreign_render STATIC foreign_render.cpp)
target_include_directories(shipland_foreign_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shipland_foreign_render PUBLIC shipland::core opencv_core opencv_imgproc opencv_imgcodecs PRIVATE shipland_warnings)
add_executable(foreign_eval foreign_eval.cpp)
target_link_libraries(foreign_eval PRIVATE shipland_foreign_render shipland::vision CLI11::CLI11 fmt::fmt shipland_warnings)
shipland_add_test(foreign_render_test SOURCES foreign_render_test.cpp DEPS shipland_foreign_render shipland::vision)
shipland_add_test(ring_contrast_test SOURCES ring_contrast_test.cpp DEPS shipland_foreign_render shipland::vision)
# lead: the evaluation programs' angle diagnostic: a correct pose more than --suspect-angle-deg off
# is printed ("suspect pose:"; at a bound of 0.001 deg every correct pose is); a bound <= 0 or NaN is a
# usage error whose message names the option (exit 2).
add_test(NAME robust_eval.PrintsCorrectPosesOverTheSuspectAngle
         COMMAND robust_eval --per-case 3 --negatives 0 --cases clean --suspect-angle-deg 0.001 --out robust_eval_suspect.json)
set_tests_properties(robust_eval.PrintsCorrectPosesOverTheSuspectAngle PROPERTIES
                     PASS_REGULAR_EXPRESSION "suspect pose: clean frame 2,.*\"correct_over_suspect_angle\":3"
                     ENVIRONMENT "SHIPLAND_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
add_test(NAME robust_eval.RefusesANonPositiveSuspectAngle COMMAND robust_eval --suspect-angle-deg 0 --per-case 1 --negatives 0)
set_tests_properties(robust_eval.RefusesANonPositiveSuspectAngle PROPERTIES PASS_REGULAR_EXPRESSION "--suspect-angle-deg must be a finite angle > 0 deg, got 0")
add_test(NAME detect_eval.RefusesANonPositiveSuspectAngle COMMAND detect_eval --suspect-angle-deg nan --per-case 1 --negatives 0 --paper-frames 1)
set_tests_properties(detect_eval.RefusesANonPositiveSuspectAngle PROPERTIES PASS_REGULAR_EXPRESSION "--suspect-angle-deg must be a finite angle > 0 deg, got nan")
