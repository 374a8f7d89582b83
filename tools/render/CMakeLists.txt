# Figure generators of the render stage (docs/render.md).
add_executable(render_response_figure response_figure.cpp)
target_link_libraries(render_response_figure PRIVATE shipland::render shipland::io shipland_warnings)
