# shview: the OpenGL viewer. Links shbake_common (SH convention, file readers), the baker's scene
# loading (shbake_scene: OBJ, glTF, albedo textures), and nothing of Embree.
# shview_lib holds everything but main, so that the tests can use the image files and the GLSL generator.
add_library(shview_lib STATIC
  gl.cpp window.cpp sh_glsl.cpp shader_library.cpp view_settings.cpp frame_view.cpp fly_camera.cpp
  scene_mesh.cpp albedo_textures.cpp vertex_mode.cpp volume_mode.cpp renderer.cpp hud.cpp app.cpp dynamic_resolution.cpp sky_background.cpp)
target_include_directories(shview_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(shview_lib PRIVATE SHVIEW_SOURCE_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders")
target_link_libraries(shview_lib
  PUBLIC shbake_common shbake_scene
  PRIVATE glfw PkgConfig::epoxy OpenEXR::OpenEXR PNG::PNG glm::glm shbake_warnings)

add_executable(shview main.cpp)
target_link_libraries(shview PRIVATE shview_lib CLI11::CLI11 shbake_warnings)
install(TARGETS shview RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/shaders/ DESTINATION share/shbake/shaders FILES_MATCHING PATTERN "*.vert" PATTERN "*.frag" PATTERN "*.glsl")
