// What pbvr_about reports of the library itself.
#pragma once

#include <string>

namespace pbvr::insitu {

// The CMake project version, "0.1.0".
const char* version();

// FNV-1a (64 bit, hex) over the SPIR-V words of every embedded shader: two libraries with the
// same id render with the same device code.
std::string shader_build_id();

}  // namespace pbvr::insitu
