# pbvr_vk: the thin Vulkan layer (device, buffers, images, pipelines, submission) and the passes.
find_package(Vulkan REQUIRED)
add_library(pbvr_vk STATIC
  status.cpp
  device.cpp
  buffer.cpp
  array.cpp
  commands.cpp
  pipeline.cpp
  image.cpp
  projector.cpp
  node_renderer.cpp
  cell_renderer.cpp)
pbvr_target(pbvr_vk)
set_target_properties(pbvr_vk PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(pbvr_vk PUBLIC pbvr_core Vulkan::Vulkan PRIVATE pbvr_shaders)
