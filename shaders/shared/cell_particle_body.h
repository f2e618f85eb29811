// Process 2, cell particles (docs/method.md §4; patent claims 4, 5), shared by C++ and GLSL: the
// expected count of a cell, its particles' positions under the three samplers, and the scalar
// there. Needs in scope: `params`, node_at(i) (position and scalar), cell_record(e),
// connectivity_at(k), the sigma table's sigma_slot(i) and sigma_wide(i) (vec4 and int64 pair
// i) and table_body.h. No include guard.
//
// Densities: rho(S) = sigma(S) / (pi r^2) (§4 step 2), so the count pass integrates sigma alone
// (radius-free) and the generation divides by pi r^2: N_E = (integral of sigma over E) / (pi r^2).

PBVR_CONST uint kSamplerUniform = 0u;     // uniform in the cell's volume, N_E exact
PBVR_CONST uint kSamplerMetropolis = 1u;  // independence chain following rho(S(x))
PBVR_CONST uint kSamplerRejection = 2u;   // exact baseline: uniform proposals kept with rho / rho_max
PBVR_CONST int kMaxProposals = 64;        // per sample; the last one is kept if none is accepted

// A cell's corners in registers: positions and scalars, read once.
struct CellNodes {
  int type;
  int count;
  pbvr_vec3 p0;
  pbvr_vec3 p1;
  pbvr_vec3 p2;
  pbvr_vec3 p3;
  pbvr_vec3 p4;
  pbvr_vec3 p5;
  pbvr_vec3 p6;
  pbvr_vec3 p7;
  pbvr_real s0;
  pbvr_real s1;
  pbvr_real s2;
  pbvr_real s3;
  pbvr_real s4;
  pbvr_real s5;
  pbvr_real s6;
  pbvr_real s7;
};

PBVR_SHARED CellNodes load_cell(CellParticleRecord c) {
  CellNodes n;
  n.type = int(c.type);
  n.count = nodes_per_type(n.type);
  // Unused corners repeat the first (their shape weights are 0); reads stop at the cell's count.
  NodeRecord q0 = node_at(connectivity_at(c.first));
  NodeRecord q1 = node_at(connectivity_at(c.first + 1u));
  NodeRecord q2 = node_at(connectivity_at(c.first + 2u));
  NodeRecord q3 = node_at(connectivity_at(c.first + 3u));
  NodeRecord q4 = q0;
  NodeRecord q5 = q0;
  NodeRecord q6 = q0;
  NodeRecord q7 = q0;
  if (n.count > 4) {
    q4 = node_at(connectivity_at(c.first + 4u));
    if (n.count > 5) q5 = node_at(connectivity_at(c.first + 5u));
    if (n.count > 6) {
      q6 = node_at(connectivity_at(c.first + 6u));
      q7 = node_at(connectivity_at(c.first + 7u));
    }
  }
  n.p0 = pbvr_vec3(q0.x, q0.y, q0.z);
  n.p1 = pbvr_vec3(q1.x, q1.y, q1.z);
  n.p2 = pbvr_vec3(q2.x, q2.y, q2.z);
  n.p3 = pbvr_vec3(q3.x, q3.y, q3.z);
  n.p4 = pbvr_vec3(q4.x, q4.y, q4.z);
  n.p5 = pbvr_vec3(q5.x, q5.y, q5.z);
  n.p6 = pbvr_vec3(q6.x, q6.y, q6.z);
  n.p7 = pbvr_vec3(q7.x, q7.y, q7.z);
  n.s0 = q0.scalar;
  n.s1 = q1.scalar;
  n.s2 = q2.scalar;
  n.s3 = q3.scalar;
  n.s4 = q4.scalar;
  n.s5 = q5.scalar;
  n.s6 = q6.scalar;
  n.s7 = q7.scalar;
  return n;
}

PBVR_SHARED pbvr_real cell_scalar(CellNodes c, pbvr_vec3 pc) {
  ShapeWeights w = shape_weights(c.type, pc);
  return w.n[0] * c.s0 + w.n[1] * c.s1 + w.n[2] * c.s2 + w.n[3] * c.s3 + w.n[4] * c.s4 + w.n[5] * c.s5 + w.n[6] * c.s6 +
         w.n[7] * c.s7;
}

PBVR_SHARED pbvr_real cell_jacobian(CellNodes c, pbvr_vec3 pc) {
  ShapeDerivatives g = shape_derivatives(c.type, pc);
  pbvr_vec3 xr = g.d[0].x * c.p0 + g.d[1].x * c.p1 + g.d[2].x * c.p2 + g.d[3].x * c.p3 + g.d[4].x * c.p4 + g.d[5].x * c.p5 +
                 g.d[6].x * c.p6 + g.d[7].x * c.p7;
  pbvr_vec3 xs = g.d[0].y * c.p0 + g.d[1].y * c.p1 + g.d[2].y * c.p2 + g.d[3].y * c.p3 + g.d[4].y * c.p4 + g.d[5].y * c.p5 +
                 g.d[6].y * c.p6 + g.d[7].y * c.p7;
  pbvr_vec3 xt = g.d[0].z * c.p0 + g.d[1].z * c.p1 + g.d[2].z * c.p2 + g.d[3].z * c.p3 + g.d[4].z * c.p4 + g.d[5].z * c.p5 +
                 g.d[6].z * c.p6 + g.d[7].z * c.p7;
  return abs(dot(xr, cross(xs, xt)));
}

// The parametric proposal of uniform sampling and its density's shape: tetrahedra exactly
// uniform (sorted uniforms); hexahedra uniform in [0,1]^3; wedges uniform in the triangle times
// [0,1]; pyramids uniform in the base square with t drawn with density (1 - t)^2 (the collapsed
// map's volume element), so that |det J| / shape is bounded by the cell's jacobian_bound.
PBVR_SHARED pbvr_vec3 parametric_proposal(int type, pbvr_real u0, pbvr_real u1, pbvr_real u2) {
  const pbvr_real one = pbvr_real(1.0);
  if (type == kTetra || type == kWedge) {
    pbvr_vec3 s = sorted_uniforms(u0, u1, type == kTetra ? u2 : one);
    pbvr_real a = s.x;
    pbvr_real b = s.y;
    pbvr_real c = s.z;
    if (type == kTetra) return pbvr_vec3(b - a, c - b, one - c);
    return pbvr_vec3(b - a, one - b, u2);
  }
  if (type == kPyramid) return pbvr_vec3(u0, u1, one - pow(u2, one / pbvr_real(3.0)));
  return pbvr_vec3(u0, u1, u2);
}

PBVR_SHARED pbvr_real proposal_shape(int type, pbvr_vec3 pc) {
  if (type == kPyramid) return (pbvr_real(1.0) - pc.z) * (pbvr_real(1.0) - pc.z);
  return pbvr_real(1.0);
}

// The state of a sample's draws: a stream and the next draw index.
struct Draws {
  uint stream;
  uint next;
};

struct Point {
  pbvr_vec3 pc;
  uint next;  // the next draw index after this point
};

// A point uniform in the cell's volume: the parametric proposal, kept with probability
// |det J| / (shape * bound) (exact for every type; tetrahedra need no rejection).
PBVR_SHARED Point uniform_point(CellNodes c, pbvr_real bound, Draws d) {
  Point p;
  p.next = d.next;
  p.pc = pbvr_vec3(pbvr_real(0.0), pbvr_real(0.0), pbvr_real(0.0));
  for (int attempt = 0; attempt < kMaxProposals; ++attempt) {
    p.pc = parametric_proposal(c.type, uniform_open(random_draw(d.stream, p.next)), uniform_open(random_draw(d.stream, p.next + 1u)),
                               uniform_open(random_draw(d.stream, p.next + 2u)));
    p.next += 3u;
    if (c.type == kTetra) return p;
    pbvr_real keep = cell_jacobian(c, p.pc) / (proposal_shape(c.type, p.pc) * bound);
    pbvr_real u = uniform_open(random_draw(d.stream, p.next));
    p.next += 1u;
    if (u < keep) return p;
  }
  return p;
}

PBVR_SHARED pbvr_real sigma_at(pbvr_real s) { return sigma_from_alpha(tf_lookup(s).w, params.dt); }

// One particle's parametric position under the configured sampler.
PBVR_SHARED pbvr_vec3 cell_particle_position(CellNodes c, CellParticleRecord rec, CellCount count, Draws d) {
  Point x = uniform_point(c, rec.jacobian_bound, d);
  if (params.sampler_kind == kSamplerUniform || params.cell_field != 0u) return x.pc;
  if (params.sampler_kind == kSamplerRejection) {
    for (int attempt = 1; attempt < kMaxProposals; ++attempt) {
      pbvr_real u = uniform_open(random_draw(d.stream, x.next));
      if (u * count.sigma_max < sigma_at(cell_scalar(c, x.pc))) return x.pc;
      d.next = x.next + 1u;
      x = uniform_point(c, rec.jacobian_bound, d);
    }
    return x.pc;
  }
  // Metropolis: an independence chain with uniform proposals, started from a uniform point; after
  // burn_in steps its distribution is within 1e-3 (total variation) of rho(S(x)) / N_E.
  pbvr_real sigma = sigma_at(cell_scalar(c, x.pc));
  for (uint step = 0u; step < count.burn_in; ++step) {
    d.next = x.next;
    Point y = uniform_point(c, rec.jacobian_bound, d);
    pbvr_real sigma_y = sigma_at(cell_scalar(c, y.pc));
    pbvr_real u = uniform_open(random_draw(d.stream, y.next));
    x.next = y.next + 1u;
    if (u * sigma < sigma_y) {
      x.pc = y.pc;
      sigma = sigma_y;
    }
  }
  return x.pc;
}

// Expected count (before dividing by pi r^2) and the bounds the samplers need, for one cell.
// Tetrahedra with node scalars: S is linear, so its distribution over the cell is the quadratic
// B-spline with knots at the sorted node values (Curry and Schoenberg 1966); its density times
// sigma is integrated piece by piece between knots and table nodes with 3-point Gauss-Legendre
// (sigma is smooth where alpha is linear, the density quadratic: relative error ~1e-9 in
// double, ~1e-6 in float). Other solids: 2 x 2 x 2 sub-boxes of 3^3 Gauss points of sigma(S)
// |det J| over the parametric cube (wedge triangles by the Duffy map): relative error ~1e-5 for
// opacities up to 0.7 across a cell (measured), up to 1e-4 on a hexahedron whose corner moves by
// its own size, more where a TF control point crosses the cell.
PBVR_CONST pbvr_real kGaussNode = pbvr_real(0.7745966692414834);  // sqrt(3/5)

// One piece of the quadratic B-spline N with knots t0 <= t1 <= t2 <= t3, on its knot interval
// [a, b]: N(s) = c0 + x (c1 + x c2), x = s - a. Built once per piece (knot_piece), so that the
// Gauss points and the runs of whole segments evaluate it by Horner's rule (piece_at(q, x)).
struct KnotPiece {
  pbvr_real a;
  pbvr_real c0;
  pbvr_real c1;
  pbvr_real c2;
};

// Piece j of N (its interval of positive width: every divisor below is at least that width).
PBVR_SHARED KnotPiece knot_piece(pbvr_real t0, pbvr_real t1, pbvr_real t2, pbvr_real t3, int j) {
  KnotPiece q;
  if (j == 0) {  // (s - t0)^2 / ((t2 - t0) (t1 - t0))
    q.a = t0;
    q.c0 = pbvr_real(0.0);
    q.c1 = pbvr_real(0.0);
    q.c2 = pbvr_real(1.0) / ((t2 - t0) * (t1 - t0));
  } else if (j == 1) {  // (s - t0) (t2 - s) / ((t2 - t0) w) + (t3 - s) (s - t1) / ((t3 - t1) w), w = t2 - t1
    pbvr_real w = t2 - t1;
    q.a = t1;
    q.c0 = (t1 - t0) / (t2 - t0);
    q.c1 = (w - (t1 - t0)) / ((t2 - t0) * w) + pbvr_real(1.0) / w;
    q.c2 = -pbvr_real(1.0) / ((t2 - t0) * w) - pbvr_real(1.0) / ((t3 - t1) * w);
  } else {  // (t3 - s)^2 / ((t3 - t1) (t3 - t2))
    pbvr_real d = t3 - t2;
    q.a = t2;
    q.c0 = d / (t3 - t1);
    q.c1 = -pbvr_real(2.0) / (t3 - t1);
    q.c2 = pbvr_real(1.0) / ((t3 - t1) * d);
  }
  return q;
}

PBVR_SHARED pbvr_real piece_at(KnotPiece q, pbvr_real x) { return q.c0 + x * (q.c1 + x * q.c2); }

// Table node k's scalar.
PBVR_SHARED pbvr_real table_node(uint k) {
  return params.table_lo + (params.table_hi - params.table_lo) * pbvr_real(k) / pbvr_real(params.table_size - 1u);
}

// max sigma over [lo, hi]: at the ends or at a table node inside (alpha is linear between nodes),
// those from the sigma table's sparse levels: two reads whatever the number of nodes.
PBVR_SHARED pbvr_real sigma_max_over(pbvr_real lo, pbvr_real hi) {
  pbvr_real m = max(sigma_at(lo), sigma_at(hi));
  pbvr_real span = params.table_hi - params.table_lo;
  if (!(span > pbvr_real(0.0))) return m;
  uint n = params.table_size - 1u;
  pbvr_real last = pbvr_real(n);
  int k0 = int(ceil(clamp((lo - params.table_lo) / span, pbvr_real(0.0), pbvr_real(1.0)) * last));
  int k1 = int(floor(clamp((hi - params.table_lo) / span, pbvr_real(0.0), pbvr_real(1.0)) * last));
  if (k1 < k0) return m;
  uint level = uint(findMSB(uint(k1 - k0 + 1)));
  uint slot = sigma_levels_slot(n, level);
  uint c = level & 3u;
  return max(m, max(sigma_slot(slot + uint(k0))[c], sigma_slot(slot + uint(k1) + 1u - (1u << level))[c]));
}

// Integral of sigma(s) q(s) ds over [from, to] inside table segment k, where alpha is linear:
// 3-point Gauss-Legendre, alpha interpolated between the segment's two entries (as tf_lookup
// does), so each piece reads the table twice.
PBVR_SHARED pbvr_real segment_piece(pbvr_real from, pbvr_real to, KnotPiece q, int k) {
  if (!(to > from)) return pbvr_real(0.0);
  pbvr_real a0 = table_entry(uint(k)).w;
  pbvr_real a1 = table_entry(uint(k + 1)).w;
  pbvr_real per_s = pbvr_real(params.table_size - 1u) / (params.table_hi - params.table_lo);
  // The Gauss points in x = s - q.a (a cell's scalar range may be far narrower than the float
  // spacing of s allows to place them), the table coordinate from the segment's start.
  pbvr_real start = (q.a - table_node(uint(k))) * per_s;
  pbvr_real u = from - q.a;
  pbvr_real v = to - q.a;
  pbvr_real mid = pbvr_real(0.5) * (u + v);
  pbvr_real half_width = pbvr_real(0.5) * (v - u);
  pbvr_real xl = mid - kGaussNode * half_width;
  pbvr_real xr = mid + kGaussNode * half_width;
  pbvr_real gl = sigma_from_alpha(mix(a0, a1, start + xl * per_s), params.dt);
  pbvr_real gm = sigma_from_alpha(mix(a0, a1, start + mid * per_s), params.dt);
  pbvr_real gr = sigma_from_alpha(mix(a0, a1, start + xr * per_s), params.dt);
  return half_width * (pbvr_real(5.0 / 9.0) * gl * piece_at(q, xl) +
                       pbvr_real(8.0 / 9.0) * gm * piece_at(q, mid) +
                       pbvr_real(5.0 / 9.0) * gr * piece_at(q, xr));
}

// Integral of sigma q(s) ds over [from, to] for a constant sigma (outside the table's range):
// q's integral in closed form.
PBVR_SHARED pbvr_real constant_piece(pbvr_real from, pbvr_real to, KnotPiece q, pbvr_real sigma) {
  if (!(to > from)) return pbvr_real(0.0);
  pbvr_real u = from - q.a;
  pbvr_real v = to - q.a;
  return sigma * ((v - u) * q.c0 + pbvr_real(0.5) * (v * v - u * u) * q.c1 + (v * v * v - u * u * u) * q.c2 / pbvr_real(3.0));
}

// Integral of sigma(s) q(s) ds over the whole table segments [ka, kb) inside q's knot interval,
// q a quadratic: q = f0 + e1 u + e2 u^2 in u = t / d, t = (s -
// s_ka) / h the position in segments from node ka, d = kb - ka. The moments of sigma t^m over the
// run are differences of the sigma table's fixed-point prefix sums, exact in integers: with k the
// segment and w its local coordinate, t = k - ka + w.
PBVR_SHARED pbvr_real whole_segments(int ka, int kb, KnotPiece q) {
  if (kb <= ka) return pbvr_real(0.0);
  uint n = params.table_size - 1u;
  pbvr_real x0 = table_node(uint(ka));
  pbvr_real x1 = table_node(uint(kb));
  pbvr_real f0 = piece_at(q, x0 - q.a);
  pbvr_real fm = piece_at(q, pbvr_real(0.5) * (x0 + x1) - q.a);
  pbvr_real f1 = piece_at(q, x1 - q.a);
  pbvr_real e2 = pbvr_real(2.0) * (f0 - pbvr_real(2.0) * fm + f1);
  pbvr_real e1 = f1 - f0 - e2;
  pbvr_real d = pbvr_real(kb - ka);
  uint lo = sigma_prefix_slot(n, uint(ka));
  uint hi = sigma_prefix_slot(n, uint(kb));
  i64vec2 a0a1 = sigma_wide(hi) - sigma_wide(lo);       // m0, k m0
  i64vec2 a2b0 = sigma_wide(hi + 1u) - sigma_wide(lo + 1u);  // k^2 m0, m1
  i64vec2 b1c0 = sigma_wide(hi + 2u) - sigma_wide(lo + 2u);  // k m1, m2
  int64_t k = int64_t(ka);
  int64_t s0 = a0a1.x;
  int64_t s1 = a0a1.y - k * a0a1.x + a2b0.y;
  int64_t s2 = a2b0.x - int64_t(2) * k * a0a1.y + k * k * a0a1.x + int64_t(2) * (b1c0.x - k * a2b0.y) + b1c0.y;
  return sigma_slot(0u).x * (f0 * pbvr_real(s0) + e1 / d * pbvr_real(s1) + e2 / (d * d) * pbvr_real(s2));
}

PBVR_SHARED pbvr_real tet_sigma_integral(pbvr_real t0, pbvr_real t1, pbvr_real t2, pbvr_real t3) {
  // Integral of sigma(s) f(s) ds, f = 3 N(s) / (t3 - t0) the density of S. Per knot interval:
  // outside the table (constant alpha) in closed form, Gauss-Legendre on the partial table
  // segments at its ends, and on the whole segments in between the sigma table's prefix sums
  // (whole_segments: six reads whatever the number of segments).
  pbvr_real span = params.table_hi - params.table_lo;
  pbvr_real last = pbvr_real(params.table_size - 1u);
  pbvr_real total = pbvr_real(0.0);
  for (int j = 0; j < 3; ++j) {
    pbvr_real a = j == 0 ? t0 : (j == 1 ? t1 : t2);
    pbvr_real b = j == 0 ? t1 : (j == 1 ? t2 : t3);
    if (!(b > a)) continue;
    KnotPiece q = knot_piece(t0, t1, t2, t3, j);
    if (!(span > pbvr_real(0.0))) {
      total += constant_piece(a, b, q, sigma_at(a));
      continue;
    }
    // Below and above the table: constant alpha.
    total += constant_piece(a, min(b, params.table_lo), q, sigma_at(params.table_lo));
    total += constant_piece(max(a, params.table_hi), b, q, sigma_at(params.table_hi));
    pbvr_real from = max(a, params.table_lo);
    pbvr_real to = min(b, params.table_hi);
    if (!(to > from)) continue;
    int first = min(int(floor((from - params.table_lo) / span * last)), int(params.table_size) - 2);
    int final_segment = min(int(floor((to - params.table_lo) / span * last)), int(params.table_size) - 2);
    if (first == final_segment) {
      total += segment_piece(from, to, q, first);
      continue;
    }
    total += segment_piece(from, table_node(uint(first + 1)), q, first);
    total += segment_piece(table_node(uint(final_segment)), to, q, final_segment);
    total += whole_segments(first + 1, final_segment, q);
  }
  return total * pbvr_real(3.0) / (t3 - t0);
}

PBVR_SHARED pbvr_real cube_sigma_integral(CellNodes c) {
  pbvr_real total = pbvr_real(0.0);
  pbvr_real x[3];
  x[0] = pbvr_real(0.5) - pbvr_real(0.5) * kGaussNode;
  x[1] = pbvr_real(0.5);
  x[2] = pbvr_real(0.5) + pbvr_real(0.5) * kGaussNode;
  pbvr_real wt[3];
  wt[0] = pbvr_real(5.0 / 18.0);
  wt[1] = pbvr_real(8.0 / 18.0);
  wt[2] = pbvr_real(5.0 / 18.0);
  for (int box = 0; box < 8; ++box) {
    pbvr_vec3 base = pbvr_vec3(pbvr_real(box & 1), pbvr_real((box >> 1) & 1), pbvr_real((box >> 2) & 1)) * pbvr_real(0.5);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        for (int k = 0; k < 3; ++k) {
          pbvr_vec3 q = base + pbvr_vec3(x[i], x[j], x[k]) * pbvr_real(0.5);
          pbvr_vec3 pc = q;
          pbvr_real extra = pbvr_real(1.0);
          if (c.type == kWedge) {
            // Duffy: (u, v) in the square to (u (1 - v), u v) in the triangle, Jacobian u.
            pc = pbvr_vec3(q.x * (pbvr_real(1.0) - q.y), q.x * q.y, q.z);
            extra = q.x;
          }
          total += wt[i] * wt[j] * wt[k] * pbvr_real(0.125) * extra * cell_jacobian(c, pc) * sigma_at(cell_scalar(c, pc));
        }
      }
    }
  }
  return total;
}

PBVR_SHARED CellCount count_cell(CellParticleRecord rec) {
  CellCount result;
  result.sigma_volume = pbvr_real(0.0);
  result.sigma_max = pbvr_real(0.0);
  result.burn_in = 0u;
  result.pad = 0u;
  if (rec.usable == 0u) return result;
  if (params.cell_field != 0u) {
    result.sigma_max = sigma_at(rec.scalar);
    result.sigma_volume = rec.volume * result.sigma_max;
    return result;
  }
  CellNodes c = load_cell(rec);
  pbvr_real lo = min(min(min(c.s0, c.s1), min(c.s2, c.s3)), min(min(c.s4, c.s5), min(c.s6, c.s7)));
  pbvr_real hi = max(max(max(c.s0, c.s1), max(c.s2, c.s3)), max(max(c.s4, c.s5), max(c.s6, c.s7)));
  result.sigma_max = sigma_max_over(lo, hi);
  if (!(result.sigma_max > pbvr_real(0.0))) return result;
  if (!(hi > lo)) {
    result.sigma_volume = rec.volume * result.sigma_max;
    return result;
  }
  if (c.type == kTetra) {
    // Sort the four values (a sorting network).
    pbvr_real a = c.s0;
    pbvr_real b = c.s1;
    pbvr_real d = c.s2;
    pbvr_real e = c.s3;
    pbvr_real t;
    if (a > b) { t = a; a = b; b = t; }
    if (d > e) { t = d; d = e; e = t; }
    if (a > d) { t = a; a = d; d = t; }
    if (b > e) { t = b; b = e; e = t; }
    if (b > d) { t = b; b = d; d = t; }
    result.sigma_volume = rec.volume * tet_sigma_integral(a, b, d, e);
  } else {
    result.sigma_volume = cube_sigma_integral(c);
  }
  // Metropolis burn-in: the independence sampler's distance to its target after n steps is at
  // most (1 - mean / max)^n (Mengersen and Tweedie 1996).
  pbvr_real q = result.sigma_volume / (rec.volume * result.sigma_max);
  if (q < pbvr_real(0.999)) {
    pbvr_real steps = log(pbvr_real(1e-3)) / log(pbvr_real(1.0) - max(q, pbvr_real(1e-6)));
    result.burn_in = uint(min(steps + pbvr_real(1.0), pbvr_real(64.0)));
  }
  return result;
}

// The number of particles of a cell in one repetition: Poisson with mean N_E = (integral of sigma)
// / (pi r^2) (docs/method.md §4.2), drawn afresh in every repetition; at most params.max_per_cell.
// A Poisson count makes the cell's particles a Poisson process, so a ray that meets each of them
// with probability q keeps E[(1 - q)^N] = exp(-N_E q), the transmittance of §2.1; a count fixed
// near N_E would give (1 - q)^N_E, too opaque wherever a particle's tube is a sizeable part of
// its cell. Below kPoissonInversion by inversion of one uniform; above, the normal law of the
// same mean and variance, rounded (its transmittance differs from Poisson's by N_E q^3 / 6).
// `key` names the cell's random stream (its index, or its global id in a distributed run); the
// count uses draws 0 and 1 of hash_u32(draw 0), apart from the particles' streams (draws 1...).
PBVR_CONST pbvr_real kPoissonInversion = pbvr_real(64.0);

PBVR_SHARED uint poisson_count(pbvr_real mean, uint stream, uint cap) {
  pbvr_real u = uniform_open(random_draw(stream, 0u));
  if (mean < kPoissonInversion) {
    pbvr_real p = exp(-mean);
    pbvr_real cdf = p;
    uint n = 0u;
    // The cdf reaches u within mean + 12 sqrt(mean) + 24 terms unless float rounding holds it
    // just below a u near 1; the bound stops the search there.
    uint last = min(cap, uint(mean + pbvr_real(12.0) * sqrt(mean) + pbvr_real(24.0)));
    while (u > cdf && n < last) {
      n += 1u;
      p *= mean / pbvr_real(n);
      cdf += p;
    }
    return n;
  }
  pbvr_real v = uniform_open(random_draw(stream, 1u));
  pbvr_real z = sqrt(pbvr_real(-2.0) * log(u)) * cos(pbvr_real(2.0) * kPi * v);
  pbvr_real n = floor(mean + sqrt(mean) * z + pbvr_real(0.5));
  return n < pbvr_real(cap) ? uint(max(n, pbvr_real(0.0))) : cap;
}

PBVR_SHARED uint cell_particle_count(CellCount count, uint key, uint repetition) {
  pbvr_real expected = expected_cell_particles(count.sigma_volume, params.cell_radius);
  if (!(expected < pbvr_real(params.max_per_cell))) return params.max_per_cell;
  uint stream = hash_u32(random_draw(random_stream(key, repetition, params.seed), 0u));
  return poisson_count(expected, stream, params.max_per_cell);
}

struct CellParticle {
  pbvr_vec3 center;
  pbvr_real scalar;
};

// Particle `index` of a cell in one repetition: its stream is draw index + 1 of the cell's
// stream (draw 0 rounds the count).
PBVR_SHARED CellParticle cell_particle(CellNodes c, CellParticleRecord rec, CellCount count, uint key, uint repetition,
                                       uint index) {
  Draws d;
  d.stream = random_draw(random_stream(key, repetition, params.seed), index + 1u);
  d.next = 0u;
  pbvr_vec3 pc = cell_particle_position(c, rec, count, d);
  // Position and scalar from one evaluation of the shape functions.
  ShapeWeights w = shape_weights(c.type, pc);
  CellParticle p;
  p.center = w.n[0] * c.p0 + w.n[1] * c.p1 + w.n[2] * c.p2 + w.n[3] * c.p3 + w.n[4] * c.p4 + w.n[5] * c.p5 + w.n[6] * c.p6 +
             w.n[7] * c.p7;
  p.scalar = params.cell_field != 0u ? rec.scalar
                                     : w.n[0] * c.s0 + w.n[1] * c.s1 + w.n[2] * c.s2 + w.n[3] * c.s3 + w.n[4] * c.s4 + w.n[5] * c.s5 +
                                           w.n[6] * c.s6 + w.n[7] * c.s7;
  return p;
}
