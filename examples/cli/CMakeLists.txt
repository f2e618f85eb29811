# The pbvr command-line tool: build/bin/pbvr.
add_executable(pbvr main.cpp args.cpp info.cpp convert.cpp scene_options.cpp reference.cpp render.cpp compare.cpp devices.cpp)
pbvr_target(pbvr)
target_link_libraries(pbvr PRIVATE pbvr_core pbvr_vk nlohmann_json::nlohmann_json)
target_compile_definitions(pbvr PRIVATE PBVR_VERSION="${PROJECT_VERSION}")
