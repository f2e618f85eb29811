#include "insitu/build_info.h"

#include <cstdint>
#include <cstdio>

#include "pbvr_shaders/embedded.h"

namespace pbvr::insitu {

const char* version() { return PBVR_VERSION; }

std::string shader_build_id() {
  std::uint64_t hash = 14695981039346656037ull;
  for (const auto* shader : shaders::all) {
    for (const std::uint32_t word : *shader) {
      for (int byte = 0; byte < 4; ++byte) {
        hash ^= (word >> (8 * byte)) & 0xffu;
        hash *= 1099511628211ull;
      }
    }
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace pbvr::insitu
