target_sources(berann_runtime PRIVATE
  render/camera.cpp
  render/image.cpp
  render/gl_program.cpp
  render/renderer.cpp
  render/follow_camera.cpp
)
