// The render parameters (shaders/shared/records.h RenderParams) at binding 0: a uniform buffer
// (vk::kParamsUniform), so a CPU implementation loads a value once per SIMD group, not per lane;
// a pass that defines PBVR_PARAMS_STORAGE reads them as a storage buffer instead (node_splat.comp:
// with them in a uniform buffer, lavapipe 22.3 leaks one JIT-compiled module per process, found
// by LeakSanitizer).
#ifndef PBVR_PARAMS_GLSL
#define PBVR_PARAMS_GLSL
#ifdef PBVR_PARAMS_STORAGE
// Read once per thread into a private copy (load_params(), first thing in main), so the shared
// code's reads of `params` cost no memory access.
layout(std430, binding = 0) readonly buffer Params { RenderParams stored_params; };
RenderParams params;
void load_params() { params = stored_params; }
#else
layout(std140, binding = 0) uniform Params { RenderParams params; };
#endif
#endif
