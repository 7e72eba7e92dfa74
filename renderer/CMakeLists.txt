# paprsek_renderer: everything that computes an image. No OpenGL, GLFW or ImGui here.

# The default scene, compiled into the binary so `paprsek` works from any folder.
set(PAPRSEK_DEFAULT_SCENE ${PROJECT_SOURCE_DIR}/assets/scenes/cornell-box.json)
set(EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_scene.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PAPRSEK_DEFAULT_SCENE} -DOUTPUT=${EMBEDDED_CPP}
          -P ${PROJECT_SOURCE_DIR}/renderer/embed_file.cmake
  DEPENDS ${PAPRSEK_DEFAULT_SCENE} ${PROJECT_SOURCE_DIR}/renderer/embed_file.cmake
  COMMENT "Embedding the default scene")
# The default environment of scenes without a light (a glTF model, most often).
set(PAPRSEK_DEFAULT_ENV ${PROJECT_SOURCE_DIR}/assets/envmaps/studio.exr)
set(EMBEDDED_ENV_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_environment.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED_ENV_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PAPRSEK_DEFAULT_ENV} -DOUTPUT=${EMBEDDED_ENV_CPP}
          -DFUNCTION=embeddedStudioEnvironment -P ${PROJECT_SOURCE_DIR}/renderer/embed_file.cmake
  DEPENDS ${PAPRSEK_DEFAULT_ENV} ${PROJECT_SOURCE_DIR}/renderer/embed_file.cmake
  COMMENT "Embedding the default environment")

add_library(paprsek_renderer STATIC
  film/film.cpp
  integrator/light_sampling.cpp
  integrator/light_selection.cpp
  film/snapshot_merge.cpp
  integrator/path_tracer.cpp
  core/settings.cpp
  io/atomic_file.cpp
  io/exr.cpp
  io/exr_header_check.cpp
  io/image_decode.cpp
  io/png.cpp
  io/radiance_hdr.cpp
  io/rgb_image.cpp
  learning/dtree.cpp
  learning/guide_cache.cpp
  learning/rrs_cache.cpp
  learning/spatial_tree.cpp
  lights/environment.cpp
  lights/light_tree.cpp
  materials/ggx.cpp
  materials/pbr.cpp
  metrics/convergence.cpp
  metrics/convergence_part.cpp
  metrics/error_metrics.cpp
  metrics/estimated_error.cpp
  metrics/false_colour.cpp
  metrics/image_regions.cpp
  metrics/reference_noise.cpp
  sampling/distribution1d.cpp
  sampling/distribution2d.cpp
  sampling/sampler.cpp
  sampling/spherical_triangle.cpp
  sampling/warp.cpp
  scene/camera.cpp
  scene/gltf_accessors.cpp
  scene/gltf_file.cpp
  scene/gltf_loader.cpp
  scene/gltf_materials.cpp
  scene/gltf_meshes.cpp
  scene/gltf_nodes.cpp
  scene/json_parse.cpp
  scene/scene.cpp
  scene/scene_embree.cpp
  scene/scene_shading.cpp
  scene/scene_fingerprint.cpp
  scene/scene_loader.cpp
  session/convergence_run.cpp
  session/render_session.cpp
  session/tile_render.cpp
  snapshot/render_merge.cpp
  snapshot/render_view.cpp
  snapshot/sample_ranges.cpp
  snapshot/snapshot.cpp
  textures/texture.cpp
  ${EMBEDDED_CPP}
  ${EMBEDDED_ENV_CPP}
)
# The light tree's bounds by AVX2 and AVX-512 where the compiler can build them for x86-64;
# chosen at run time by the processor (lights/light_tree.cpp), so the binary still runs
# without them. -ffp-contract=off: AVX-512 implies FMA, and a fused multiply-add rounds once
# where SSE rounds twice; the bounds must stay the same bits on every processor.
# -Wno-maybe-uninitialized: GCC 12's AVX-512 intrinsics fill their unused operands from
# _mm512_undefined_ps(), which its own warning then reports (a false positive, in its headers).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(paprsek_renderer PRIVATE lights/light_tree_avx2.cpp lights/light_tree_avx512.cpp)
  set_source_files_properties(lights/light_tree_avx2.cpp PROPERTIES COMPILE_OPTIONS
                              "-mavx2;-ffp-contract=off")
  set(avx512_options -mavx2 -mavx512f -mavx512dq -ffp-contract=off
                     $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
  set_source_files_properties(lights/light_tree_avx512.cpp PROPERTIES COMPILE_OPTIONS
                              "${avx512_options}")
  target_compile_definitions(paprsek_renderer PRIVATE PAPRSEK_LIGHT_TREE_AVX2=1
                                                      PAPRSEK_LIGHT_TREE_AVX512=1)
endif()
target_include_directories(paprsek_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# No errno from the math functions (nothing reads it): sqrt becomes one instruction, without
# the branch to a library call for negative arguments.
target_compile_options(paprsek_renderer PRIVATE ${PAPRSEK_WARNINGS} -fno-math-errno -fno-trapping-math)
target_compile_definitions(paprsek_renderer PUBLIC GLM_FORCE_XYZW_ONLY
  PRIVATE PAPRSEK_VERSION="${PROJECT_VERSION}")
target_link_libraries(paprsek_renderer
  PUBLIC embree glm::glm Threads::Threads
  PRIVATE OpenEXR::OpenEXR Imath::Imath nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader
          PkgConfig::STB PNG::PNG JPEG::JPEG TinyGLTF::TinyGLTF TBB::tbb)
