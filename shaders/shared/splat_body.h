// The footprint of one particle in the sample grid and the exact coverage test (docs/method.md §2),
// shared by C++ and GLSL: a sample is covered iff its ray passes within the particle's radius of
// the centre (point-to-ray distance for perspective, distance in the image plane for
// orthographic). Nothing is rounded up to a sample. Needs `params` (RenderParams) in scope.
// No include guard.

struct Footprint {
  pbvr_vec3 offset;    // centre - eye
  pbvr_real depth;     // view depth of the centre: offset . forward
  pbvr_real offset_right;  // offset . right
  pbvr_real offset_up;     // offset . up
  pbvr_real a0;            // ray direction (a, b, 1) of sample (x, y): a = a0 + x a1, b = b0 + y b1
  pbvr_real a1;
  pbvr_real b0;
  pbvr_real b1;
  pbvr_real cx;        // centre in sample units
  pbvr_real cy;
  pbvr_real radius;    // world radius after the cap
  pbvr_real r_samples;
  int x0;              // sample range to test (inclusive); empty when x0 > x1 or y0 > y1
  int x1;
  int y0;
  int y1;
  bool capped;
  bool culled;         // at/behind the near plane or entirely off-screen (the range may be empty
                       // for a disc on screen that covers no sample centre)
};

// The first and last sample of a footprint's range along an axis of `size` samples, from the
// real-valued ends, as ints within [0, size] and [-1, size - 1].
PBVR_SHARED int sample_range_begin(pbvr_real first, pbvr_real size) { return first > pbvr_real(0.0) ? int(min(first, size)) : 0; }
PBVR_SHARED int sample_range_end(pbvr_real last, pbvr_real size) {
  return last >= pbvr_real(-1.0) ? int(min(last, size - pbvr_real(1.0))) : -1;
}

PBVR_SHARED Footprint footprint(pbvr_vec3 center, pbvr_real radius) {
  Footprint f;
  pbvr_vec3 eye = pbvr_vec3(params.eye);
  pbvr_vec3 forward = pbvr_vec3(params.forward);
  pbvr_vec3 right = pbvr_vec3(params.right);
  pbvr_vec3 up = pbvr_vec3(params.up);
  f.offset = center - eye;
  f.depth = dot(f.offset, forward);
  f.capped = false;
  f.culled = f.depth <= params.near_depth;
  f.x0 = 0;
  f.x1 = -1;
  f.y0 = 0;
  f.y1 = -1;
  f.cx = pbvr_real(0.0);
  f.cy = pbvr_real(0.0);
  f.radius = radius;
  f.r_samples = pbvr_real(0.0);
  f.offset_right = pbvr_real(0.0);
  f.offset_up = pbvr_real(0.0);
  f.a0 = pbvr_real(0.0);
  f.a1 = pbvr_real(0.0);
  f.b0 = pbvr_real(0.0);
  f.b1 = pbvr_real(0.0);
  if (f.culled) return f;
  pbvr_real w = pbvr_real(params.width * params.subpixel);
  pbvr_real h = pbvr_real(params.height * params.subpixel);
  pbvr_real scale = view_half_height(params.orthographic != 0u, params.half_height, params.tan_half_fovy, f.depth);
  // Sample (x, y) looks along forward + a right + b up with
  // a = (2 (x + 1/2) / w - 1) tan aspect and b = (1 - 2 (y + 1/2) / h) tan.
  f.a1 = pbvr_real(2.0) * params.tan_half_fovy * params.aspect / w;
  f.a0 = (pbvr_real(1.0) / w - pbvr_real(1.0)) * params.tan_half_fovy * params.aspect;
  f.b1 = -pbvr_real(2.0) * params.tan_half_fovy / h;
  f.b0 = (pbvr_real(1.0) - pbvr_real(1.0) / h) * params.tan_half_fovy;
  f.offset_right = dot(f.offset, right);
  f.offset_up = dot(f.offset, up);
  f.cx = (f.offset_right / (scale * params.aspect) + pbvr_real(1.0)) * pbvr_real(0.5) * w;
  f.cy = (pbvr_real(1.0) - f.offset_up / scale) * pbvr_real(0.5) * h;
  f.r_samples = radius / pixel_size(scale, h);
  if (f.r_samples > params.radius_cap) {
    f.radius = radius * params.radius_cap / f.r_samples;
    f.r_samples = params.radius_cap;
    f.capped = true;
  }
  // The sphere's silhouette is wider than r / z off-axis: bound with z - r.
  pbvr_real bound = f.r_samples;
  if (params.orthographic == 0u) {
    bound = f.radius / pixel_size(max(f.depth - f.radius, params.near_depth) * params.tan_half_fovy, h);
  }
  // Samples whose centres (x + 1/2, y + 1/2) lie within the bound, clamped to the image before
  // the conversion to int (a bound beyond the int range is undefined to convert; NaN gives an
  // empty range).
  f.x0 = sample_range_begin(ceil(f.cx - bound - pbvr_real(0.5)), w);
  f.x1 = sample_range_end(floor(f.cx + bound - pbvr_real(0.5)), w);
  f.y0 = sample_range_begin(ceil(f.cy - bound - pbvr_real(0.5)), h);
  f.y1 = sample_range_end(floor(f.cy + bound - pbvr_real(0.5)), h);
  // Then clipped to the pass's band of rows (RenderParams::band_first_row); `culled` stays the
  // whole image's.
  int band_lo = int(params.band_first_row * params.subpixel);
  f.y0 = max(f.y0, band_lo);
  f.y1 = min(f.y1, band_lo + int(params.band_rows * params.subpixel) - 1);
  // Culled: entirely off-screen. A disc on screen that covers no sample centre is drawn (it
  // just covers nothing), as it should be: no disc is rounded up to a sample.
  f.culled = f.cx + bound < pbvr_real(0.0) || f.cx - bound > w || f.cy + bound < pbvr_real(0.0) || f.cy - bound > h;
  return f;
}

PBVR_SHARED bool covers(Footprint f, int x, int y) {
  if (params.orthographic != 0u) {
    pbvr_real dx = pbvr_real(x) + pbvr_real(0.5) - f.cx;
    pbvr_real dy = pbvr_real(y) + pbvr_real(0.5) - f.cy;
    return dx * dx + dy * dy <= f.r_samples * f.r_samples;
  }
  // The sample's ray direction v = (a, b, 1) in the camera frame (right, up, forward), and the
  // centre's offset d = (d_r, d_u, d_z). The centre lies within r of the ray iff
  // |d x v|^2 <= r^2 |v|^2 (and in front: d . v > 0). The cross product's components are
  // differences of quantities of the particle's own scale, so float keeps them accurate where
  // |d|^2 - (d.v)^2 / |v|^2 would cancel catastrophically for small particles far away.
  pbvr_real a = f.a0 + pbvr_real(x) * f.a1;
  pbvr_real b = f.b0 + pbvr_real(y) * f.b1;
  pbvr_real along = f.depth + a * f.offset_right + b * f.offset_up;
  pbvr_real cx = f.offset_up - f.depth * b;
  pbvr_real cy = f.depth * a - f.offset_right;
  pbvr_real cz = f.offset_right * b - f.offset_up * a;
  return along > pbvr_real(0.0) && cx * cx + cy * cy + cz * cz <= f.radius * f.radius * (pbvr_real(1.0) + a * a + b * b);
}
