// The sample buffers: K repetitions of W L x H L packed (depth, payload) values (docs/method.md §2),
// 0xFFFFFFFFFFFFFFFF where nothing was drawn. The payload is the particle's packed colour
// (table_body.h pack_color), computed once per node in the splat pass, so accumulating needs no
// table lookups. Needs `pass` (PassConstants).
#ifndef PBVR_SAMPLES_GLSL
#define PBVR_SAMPLES_GLSL

const uint64_t kEmptySample = 0xFFFFFFFFFFFFFFFFul;

// Sample s (row-major in the W L x H L grid) of the pass's repetition k. The K repetitions of a
// sample lie next to each other: the K particles of one node land close together, so they share
// cache lines and pages, a pixel's accumulation reads one run, and a band of rows (one rank's
// share of a composite) is one range.
uint sample_index(uint s, uint k) { return s * pass.reps_in_pass + k; }

// Sample (x, y) of the image (in samples) within the pass's band of rows (RenderParams::
// band_first_row), row-major. Needs `params`.
uint band_sample(int x, int y) {
  return uint(y - int(params.band_first_row * params.subpixel)) * (params.width * params.subpixel) + uint(x);
}

uint64_t pack_sample(float depth, uint payload) { return (uint64_t(floatBitsToUint(depth)) << 32) | uint64_t(payload); }
float sample_depth(uint64_t v) { return uintBitsToFloat(uint(v >> 32)); }
uint sample_payload(uint64_t v) { return uint(v & 0xFFFFFFFFul); }

#endif
