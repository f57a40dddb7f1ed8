target_sources(${BERANN_MODULE_TARGET} PRIVATE
  render/camera.cpp
  render/image.cpp
  render/gl_program.cpp
  render/gpu_mesh.cpp
  render/gbuffer.cpp
  render/bend_resources.cpp
  render/draw_list.cpp
  render/geometry_pass.cpp
  render/composite_pass.cpp
  render/depth_reader.cpp
  render/feature_styles.cpp
  render/label_pass.cpp
  render/imposter_pass.cpp
  render/renderer.cpp
)
