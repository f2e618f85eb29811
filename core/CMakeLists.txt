# pbvr_core: mesh model, geometry, readers and writers. No Vulkan, no MPI.
add_library(pbvr_core STATIC
  status.cpp
  array.cpp
  cell_type.cpp
  mesh.cpp
  geometry.cpp
  validate.cpp
  merge.cpp
  structured.cpp
  color.cpp
  transfer_function.cpp
  convergence.cpp
  image.cpp
  camera.cpp
  cell_map.cpp
  bvh.cpp
  generate.cpp
  reference.cpp
  node_particles.cpp
  partition.cpp
  splat_cpu.cpp
  cell_particles.cpp
  render_params.cpp
  scene_setup.cpp
  io/parse.cpp
  io/codec.cpp
  io/cells.cpp
  io/pieces.cpp
  io/vtk_xml.cpp
  io/vtk_legacy.cpp
  io/readers.cpp
  io/writers.cpp)
pbvr_target(pbvr_core)
set_target_properties(pbvr_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(pbvr_core PUBLIC glm::glm TBB::tbb PRIVATE ZLIB::ZLIB pugixml::pugixml OpenEXR::OpenEXR nlohmann_json::nlohmann_json)
if(PBVR_WITH_OPENVDB)
  target_sources(pbvr_core PRIVATE io/vdb.cpp)
  target_link_libraries(pbvr_core PRIVATE OpenVDB::openvdb)
  target_compile_definitions(pbvr_core PUBLIC PBVR_WITH_OPENVDB)
endif()
