// Push constants of the point-rasterisation benchmark (raster_particle.vert), declared once for
// C++ and GLSL like shaders/shared/records.h (4-byte scalars only).
#ifndef PBVR_EXAMPLES_BENCH_RASTER_RECORDS_H
#define PBVR_EXAMPLES_BENCH_RASTER_RECORDS_H

struct RasterConstants {
  uint repetition;
  // View depth -> depth-buffer value: a power of two, so the scaling is exact and the depth test
  // orders particles exactly as the compute splat's atomicMin on the depth bits does.
  float depth_scale;
  // The viewport reaches `margin` samples beyond the image on every side, so a point whose
  // centre is off-screen but whose footprint is not is still inside the clip volume (points are
  // clipped by their centre). Sample x maps to NDC (x + margin) ndc_scale_x - 1.
  float margin;
  float ndc_scale_x;
  float ndc_scale_y;
};

#endif
