// Process 2 on the device: the cell-particle renderer (docs/method.md §4; patent claims 4, 5).
// create() uploads the cells once. A TF change uploads the table and re-runs the count pass (the
// integral of sigma over every cell). Every repetition then (1) draws each cell's count afresh
// (randomised rounding) with its prefix in its run of cells, (2) scans the run totals and writes the
// repetition's particle count as an indirect dispatch and an index of the runs by particle, and (3) generates and splats one particle
// per thread from (cell, repetition, index, seed): the regeneration the node mode avoids, with
// nothing stored between repetitions beyond one repetition's per-cell prefixes.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

#include "core/color/transfer_function.h"
#include "core/particles/cell_particles.h"
#include "vk/array.h"
#include "vk/node_renderer.h"
#include "vk/projector.h"

namespace pbvr::vk {

enum class Sampler : std::uint32_t { uniform = 0, metropolis = 1, rejection = 2 };

// The default particle budget per repetition, per sample (W L x H L): a sample behind 16
// particles of one repetition is covered with probability 1 - e^-16, so more cannot show (they
// would only cost: zoomed far in, the radius of 1 pixel makes cells hold millions).
inline constexpr double kAutoParticlesPerSample = 16.0;

// One renderer's bounds: cell_scan_blocks.comp counts a repetition's particles in 32 bits, and
// they number at most the expected count (the budget) plus one per cell (randomised rounding).
inline constexpr std::uint64_t kMaxCells = std::uint64_t{1} << 30;
inline constexpr std::uint64_t kMaxCellParticles = std::uint64_t{1} << 31;
// Cells one submission of the count pass handles at most.
inline constexpr std::uint64_t kCellsPerSubmission = std::uint64_t{1} << 20;

struct CellSettings {
  Sampler sampler = Sampler::uniform;
  double radius = 0.0;         // world units; 0: radius_pixels
  double radius_pixels = 1.0;  // the particle's radius in pixels at the camera's focal distance
  // Per repetition; 0: kAutoParticlesPerSample per sample of the image. Above it the radius
  // grows so that sigma = rho pi r^2 holds with fewer particles. At most kMaxCellParticles.
  std::uint64_t max_particles = 0;
  std::uint32_t max_per_cell = 1u << 16;
  // Distributed rendering (collective): the sum over all ranks of this rank's value, so that the
  // budget compares the whole mesh's expected particles with max_particles. Unset: one rank.
  std::function<core::Result<double>(double)> sum_over_ranks;
};

struct CellRenderStats : RenderStats {
  double count_s = 0.0;             // the count pass (after a TF or dt change)
  double expected_particles = 0.0;  // per repetition, after the budget
  double radius = 0.0;              // world radius used (the budget enlarges it)
  bool budget_applied = false;
};

class CellRenderer {
 public:
  static core::Result<std::unique_ptr<CellRenderer>> create(Device& device, const core::CellParticles& particles);

  // A new time step on the same mesh: node scalars and cell flags go to the device.
  core::Status update_scalars(const core::CellParticles& particles);

  // The TF change: the table, and the counts are recomputed at the next render.
  core::Status set_transfer_function(const core::TransferTable& table);

  core::Result<core::Image> render(const core::Camera& camera, const RenderOptions& options, const CellSettings& cells,
                                   CellRenderStats* stats = nullptr);

  // Integral of sigma over the mesh under the current TF and dt (after a render).
  double sigma_volume() const { return sigma_volume_; }
  // Bytes of device memory held: the mesh arrays, the per-cell counts and prefixes, and the
  // projection's buffers.
  std::uint64_t device_bytes() const;

 private:
  CellRenderer() = default;
  core::Status count(const gpu::RenderParams& params, double* seconds);

  std::unique_ptr<Projector> projector_;
  ComputePipeline count_, rep_count_, scan_blocks_, generate_;
  DeviceArray nodes_, cells_, connectivity_, counts_, prefix_, blocks_, keys_;
  ArrayTable arrays_;
  Buffer dispatch_, buckets_, sigma_table_;
  std::uint64_t cell_count_ = 0;
  std::uint32_t cell_type_ = 0;  // the passes' specialisation: the cells' one VTK type, or 0
  bool cell_field_ = false;
  bool counts_valid_ = false;
  float counted_dt_ = 0.0f;
  double sigma_volume_ = 0.0;
};

}  // namespace pbvr::vk
