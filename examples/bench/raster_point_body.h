// The point size of a particle's footprint (shaders/shared/splat_body.h) for the
// point-rasterisation benchmark, shared by raster_particle.vert and raster_bench.cpp (which
// counts the particles whose point the device cannot draw). Same subset of C++ and GLSL as the
// shared bodies. No include guard.

// The side of the square point centred on (cx, cy) that holds the centre (x + 1/2, y + 1/2) of
// every sample the footprint tests (x0..x1, y0..y1), plus half a sample on each side for the
// rasteriser's rounding of the centre and the size granularity. At least 1: a disc on screen that
// covers no sample is still drawn, and covers nothing, as in the compute splat.
PBVR_SHARED pbvr_real point_size(Footprint f) {
  pbvr_real half_x = max(f.cx - (pbvr_real(f.x0) + pbvr_real(0.5)), pbvr_real(f.x1) + pbvr_real(0.5) - f.cx);
  pbvr_real half_y = max(f.cy - (pbvr_real(f.y0) + pbvr_real(0.5)), pbvr_real(f.y1) + pbvr_real(0.5) - f.cy);
  return max(pbvr_real(2.0) * max(half_x, half_y) + pbvr_real(1.0), pbvr_real(1.0));
}
