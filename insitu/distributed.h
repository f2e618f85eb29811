// Distributed rendering across MPI ranks. Each rank projects its own particles; per pass
// of K repetitions the ranks composite their sample buffers by depth (the element-wise minimum of
// the packed (depth, payload) values), each rank accumulates and resolves its slice of pixel rows,
// and rank 0 gathers every rank's rows of the final image.
// Never after averaging (docs/method.md §2): the min is the depth test, so N ranks composite to
// exactly the sample buffer one rank fills.
//
// The composite sends only what a rank covers: the rectangle of its samples that a particle hit,
// cut by the receivers' slices of rows (MPI_Alltoallv), instead of the whole buffer
// (MPI_Reduce_scatter with MPI_MIN), unless the rectangles cover most of the screen
// (CompositeMethod). A compact part of a mesh split N ways covers about N^(-2/3) of the screen.
//
// No mpi.h here (style.md §1). Without MPI in the build, or when pbvr was not started by an MPI
// launcher, Ranks is the one rank of a serial run and every call is local.
//
// Every collective is preceded by a collective status check (agree): an error on one rank makes
// every rank return it instead of waiting for it. A failure agreed on is sticky: later calls
// return it at once without communicating, so ranks that reach different calls after a failure
// never wait for each other, until every rank starts the next operation (begin_operation).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>

#include "core/image/image.h"
#include "core/status.h"
#include "vk/projector.h"

namespace pbvr::insitu {

// True when this build was compiled against MPI.
bool built_with_mpi();

// Bytes and seconds of the collectives, summed over a render (this rank's side).
struct CompositeStats {
  std::uint64_t passes = 0;
  std::uint64_t sample_bytes = 0;  // samples this rank sent to the others (reduce-scatter: its whole buffer)
  std::uint64_t gather_bytes = 0;  // this rank's rows of the final image sent to rank 0
  double composite_s = 0.0;        // finding the rectangle, packing, the exchange, the minimum
  double gather_s = 0.0;
};

enum class CompositeMethod {
  // Rectangles, unless they would send more than half of what a reduce-scatter sends (the ranks
  // cover most of the screen, as slabs seen along their normal): there MPI's reduce-scatter is
  // the faster of the two (docs/mpi.md). Every rank decides alike, from the same rectangles.
  adaptive,
  rectangles,      // each rank sends the samples of its covered rectangle
  reduce_scatter,  // each rank hands its whole buffer to MPI_Reduce_scatter
};

// Reductions of Ranks::reduce.
enum class Reduction { sum, min, max };

class Ranks {
 public:
  // MPI_COMM_WORLD when pbvr was started by an MPI launcher (mpirun sets OMPI_COMM_WORLD_SIZE,
  // PMIX_RANK or PMI_SIZE): MPI is initialised here and finalised when the Ranks goes. Else, and
  // in a build without MPI, the single rank of a serial run.
  static core::Result<std::unique_ptr<Ranks>> from_launcher();
  // The ranks of a solver's communicator, given by its Fortran handle (MPI_Comm_c2f), which is
  // duplicated (collective) so that pbvr's messages never match the solver's; MPI must be
  // initialised, and is not finalised here. unsupported in a build without MPI.
  static core::Result<std::unique_ptr<Ranks>> from_communicator(int fortran_handle);
  static std::unique_ptr<Ranks> serial();
  ~Ranks();
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }

  // Every rank at the same point, before an operation's first collective (an in-situ step):
  // forgets the failure the previous operation agreed on.
  void begin_operation() { failure_ = {}; }

  // Collective status check: every rank passes its own status and gets back the status of the
  // lowest failing rank (its message prefixed with "rank R: " on more than one rank), or success.
  core::Status agree(const core::Status& local);
  // Collective, after agree: rank 0's text on every rank.
  core::Status broadcast(const core::Status& local, std::string& text);
  // Collective, after agree: every element reduced over the ranks, on every rank (exact for min
  // and max and integer sums; a double sum's rounding depends on N).
  core::Status reduce(const core::Status& local, std::span<double> values, Reduction op);
  core::Status reduce(const core::Status& local, std::span<std::uint64_t> values, Reduction op);

  // The composite hook of vk::RenderOptions (collective): agree, then the element-wise minimum of
  // every rank's samples. Rank r receives its slice of pixel rows (rows(r)); the other rows keep
  // its own samples, which its accumulate does not read (see attach).
  core::Status composite(const core::Status& local, const vk::SamplePass& pass);
  // Makes a render distributed: the composite as its hook, the agreement on a time budget, and
  // this rank's rows as the rows it accumulates and resolves. Nothing changes on one rank.
  void attach(vk::RenderOptions& options, int height);
  void set_composite_method(CompositeMethod method) { method_ = method; }

  // After a render with the hook (collective): agree on each rank's image, then rank 0 gets the
  // whole image from every rank's rows; the other ranks get their own image back.
  core::Result<core::Image> gather(core::Result<core::Image> local);

  // One value summed over the ranks (reduce).
  template <class T>
  core::Result<T> sum(const core::Status& local, T value) {
    PBVR_TRY(reduce(local, std::span<T>(&value, 1), Reduction::sum));
    return value;
  }

  // The pixel rows [first, last) rank r composites and sends to rank 0: contiguous, in rank order.
  static std::pair<int, int> rows(int rank, int size, int height);

  const CompositeStats& stats() const { return stats_; }
  void reset_stats() { stats_ = {}; }

 private:
  struct Impl;
  Ranks();
  core::Status reduce_words(const core::Status& local, void* values, std::size_t count, bool real, Reduction op);
  core::Status composite_rectangles(const vk::SamplePass& pass);
  core::Status composite_reduce_scatter(const vk::SamplePass& pass);
  std::unique_ptr<Impl> impl_;
  int rank_ = 0, size_ = 1;
  core::Status failure_;  // sticky, once agreed
  CompositeMethod method_ = CompositeMethod::adaptive;
  CompositeStats stats_;
};

}  // namespace pbvr::insitu
