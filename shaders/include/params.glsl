// The render parameters (shaders/shared/records.h RenderParams) at binding 0, copied once per
// thread into a private struct: every pass calls load_params() first in main. A CPU
// implementation (lavapipe) would otherwise load a value at every use, in a loop over the SIMD
// lanes. (A uniform buffer was faster than reading the storage buffer at every use, but lavapipe
// 22.3 leaked JIT-compiled code with it, more with every render of new parameters, found by
// LeakSanitizer; in node_splat the private copy measured faster than either.)
#ifndef PBVR_PARAMS_GLSL
#define PBVR_PARAMS_GLSL
layout(std430, binding = 0) readonly buffer Params { RenderParams stored_params; };
RenderParams params;
void load_params() { params = stored_params; }
// Every band of rows (RenderParams::band_first_row) visits every particle: the counters count in
// the first band only.
bool counting_band() { return params.band_first_row == 0u; }
#endif
