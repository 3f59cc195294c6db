# shbake_common: the SH convention, sampling warps and the file formats (SH volumes and meshes, images), shared by baker and viewer.
add_library(shbake_common STATIC sh.cpp sh_ply.cpp sh_mesh_query.cpp sh_vdb.cpp atomic_file.cpp camera.cpp image_file.cpp tone_map.cpp)
target_include_directories(shbake_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shbake_common PUBLIC glm::glm PRIVATE OpenVDB::openvdb OpenEXR::OpenEXR PNG::PNG shbake_warnings)
