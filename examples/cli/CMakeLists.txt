# The pbvr command-line tool: build/bin/pbvr.
add_executable(pbvr main.cpp args.cpp huge_pages.cpp progress.cpp info.cpp convert.cpp scene_options.cpp reference.cpp render.cpp mode_options.cpp replay.cpp compare.cpp devices.cpp)
pbvr_target(pbvr)
target_link_libraries(pbvr PRIVATE pbvr_core pbvr_vk pbvr_insitu nlohmann_json::nlohmann_json)
target_compile_definitions(pbvr PRIVATE PBVR_VERSION="${PROJECT_VERSION}")
install(TARGETS pbvr RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
