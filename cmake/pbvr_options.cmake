# Compiler settings every pbvr target shares: warnings (errors under PBVR_WERROR), sanitizers.
add_library(pbvr_build_flags INTERFACE)
target_compile_options(pbvr_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wimplicit-fallthrough -Wno-missing-field-initializers
  $<$<BOOL:${PBVR_WERROR}>:-Werror>)
if(PBVR_SANITIZE)
  set(_pbvr_san -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_compile_options(pbvr_build_flags INTERFACE ${_pbvr_san})
  target_link_options(pbvr_build_flags INTERFACE ${_pbvr_san})
endif()

# pbvr_target(<target>): the include root is the repository, flags as above.
function(pbvr_target target)
  target_include_directories(${target} PUBLIC "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>")
  target_link_libraries(${target} PRIVATE pbvr_build_flags)
endfunction()
