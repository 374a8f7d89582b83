# Reproducible generators of data/vision/ and the vision evaluation programs.
add_executable(train_classifier train_classifier.cpp)
target_link_libraries(train_classifier PRIVATE shipland::vision shipland::render shipland::io shipland_warnings)
add_executable(detect_eval detect_eval.cpp)
target_link_libraries(detect_eval PRIVATE shipland::vision shipland::render shipland::io shipland_warnings)
add_executable(pose_eval pose_eval.cpp)
target_link_libraries(pose_eval PRIVATE shipland::vision shipland::render shipland::io CLI11::CLI11 shipland_warnings)
add_executable(robust_eval robust_eval.cpp)
target_link_libraries(robust_eval PRIVATE shipland::vision shipland::render shipland::io shipland_warnings)
