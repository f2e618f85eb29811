// The reference integrator (docs/method.md §1): a CPU ray caster that evaluates the
// emission-absorption integral directly, the oracle every accuracy number is measured with.
//
// Each ray (one per pixel, or per sub-sample of an L x L grid) collects, through a BVH over the
// cells, every interval of the ray inside a cell: exact plane clipping for tetrahedra, and for
// hexahedra, wedges and pyramids the crossings of their faces (bilinear patches solved exactly)
// with the pieces between crossings classified by inverse-mapping their midpoints. Intervals
// are swept in order and each part of the ray is integrated once, so a ray along a shared face,
// through a vertex, starting inside the mesh, or leaving and re-entering a non-convex mesh is
// handled the same way. The scalar is linear along the ray in tetrahedra (pieces are split where
// it crosses a transfer-function control point) and is the cell's own interpolation elsewhere
// (core/geometry/cell_map.h, trilinear in hexahedra).
//
// Along each piece the state (I_r, I_g, I_b, tau, D) obeys
//     dI/dt = c sigma e^-tau,  dtau/dt = sigma,  dD/dt = z sigma e^-tau
// (z the view depth; D / (1 - T) is the expected depth of the first hit), integrated with the
// Dormand-Prince 5(4) pair under local error control: each step's error estimate is at most
// tolerance * step / scene diagonal (errors in tau weighted by the transmittance they scale), so
// the sum of local errors along a ray is at most tolerance * (length in the mesh / diagonal).
// Integration stops once the transmittance is below tolerance / 100.
//
// Cells that are skipped (transparent): zero-volume cells, cells with a non-finite scalar at a
// node (or as their cell value), and 2-D/1-D cells (they have no volume; the particle modes draw
// them as slabs and rods, docs/method.md §5, which need the particle radius the integral doesn't have).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "core/color/transfer_function.h"
#include "core/image/camera.h"
#include "core/image/image.h"
#include "core/mesh/mesh.h"
#include "core/reference/bvh.h"

namespace pbvr::core {

struct ReferenceOptions {
  double dt = 0.0;                  // the TF's segment length (docs/method.md §1), > 0
  glm::dvec3 background{0.0};       // linear RGB
  int subpixel_level = 1;           // L: L x L rays per pixel, averaged
  double tolerance = 1e-5;          // see above
};

struct ReferenceStats {
  std::int64_t rays = 0;
  std::int64_t cell_intervals = 0;  // pieces integrated
  std::int64_t steps = 0;           // accepted integrator steps
  double seconds = 0.0;
};

class ReferenceScene {
 public:
  // Prepares the cells of `mesh` with the scalar (node or cell values, as select_scalar gives).
  static Result<ReferenceScene> build(const MeshView& mesh, const ScalarField& scalar);

  Result<Image> render(const TransferFunction& tf, const Camera& camera, const ReferenceOptions& options,
                       ReferenceStats* stats = nullptr) const;
  // The same integral at the listed pixels only (index j * width + i): RGBA per pixel, in order.
  // pbvr render --auto measures a particle image's error on a random subset of pixels with it.
  Result<std::vector<glm::vec4>> render_pixels(const TransferFunction& tf, const Camera& camera, const ReferenceOptions& options,
                                               std::span<const std::int64_t> pixels) const;

  std::int64_t cells() const { return static_cast<std::int64_t>(types_.size()); }
  const Bounds& bounds() const { return bounds_; }

 private:
  friend class ReferenceRay;
  static Status check(const Camera& camera, const ReferenceOptions& options);
  struct Plane {
    glm::dvec3 normal;  // unit, outward
    double offset;      // inside: normal . x <= offset
  };

  std::vector<CellType> types_;
  std::vector<std::int64_t> start_;        // per cell: first corner in points_/values_
  std::vector<glm::dvec3> points_;         // corner positions, cell by cell
  std::vector<double> values_;             // corner scalars (node fields) ...
  std::vector<double> cell_values_;        // ... or one scalar per cell (cell fields)
  std::vector<double> sizes_;              // longest edge per cell
  std::vector<Plane> planes_;              // 4 per tetrahedron, indexed by tet_index_
  std::vector<std::int64_t> tet_index_;    // per cell: index into planes_ / 4, or -1
  std::vector<glm::dvec3> gradient_;       // per tetrahedron with node scalars: grad S
  Bvh bvh_;
  Bounds bounds_;
};

}  // namespace pbvr::core
