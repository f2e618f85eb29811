#include "insitu/distributed.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#ifdef PBVR_HAVE_MPI
#include <mpi.h>
#endif

namespace pbvr::insitu {

namespace {

using core::cat;
using core::Code;
using core::error;

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

#ifdef PBVR_HAVE_MPI
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

core::Status mpi_status(int rc, const char* call) {
  if (rc == MPI_SUCCESS) return core::Status::success();
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(rc, text, &length);
  return error(Code::internal, cat(call, ": ", std::string(text, static_cast<std::size_t>(length))));
}
#endif

}  // namespace

#ifdef PBVR_HAVE_MPI
struct Ranks::Impl {
  MPI_Comm comm = MPI_COMM_NULL;
  bool finalize = false;  // MPI was initialised here
  bool free = false;      // comm is pbvr's duplicate of a solver's communicator
};
bool built_with_mpi() { return true; }
#else
struct Ranks::Impl {};
bool built_with_mpi() { return false; }
#endif

Ranks::Ranks() : impl_(std::make_unique<Impl>()) {}

Ranks::~Ranks() {
#ifdef PBVR_HAVE_MPI
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (impl_->free && !finalized) MPI_Comm_free(&impl_->comm);
  if (impl_->finalize) MPI_Finalize();
#endif
}

std::unique_ptr<Ranks> Ranks::serial() { return std::unique_ptr<Ranks>(new Ranks()); }

core::Result<std::unique_ptr<Ranks>> Ranks::from_launcher() {
  std::unique_ptr<Ranks> r = serial();
  if (!launched_by_mpi()) return r;
#ifdef PBVR_HAVE_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    if (MPI_Init(nullptr, nullptr) != MPI_SUCCESS) return error(Code::internal, "MPI_Init failed");
    r->impl_->finalize = true;
  }
  r->impl_->comm = MPI_COMM_WORLD;
  // Errors come back as codes (turned into Status), never abort the job.
  PBVR_TRY(mpi_status(MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler"));
  MPI_Comm_rank(MPI_COMM_WORLD, &r->rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &r->size_);
  return r;
#else
  return error(Code::unsupported, "pbvr was started by an MPI launcher, but this build has no MPI (install libopenmpi-dev and rebuild)");
#endif
}

core::Result<std::unique_ptr<Ranks>> Ranks::from_communicator(int fortran_handle) {
#ifdef PBVR_HAVE_MPI
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (!initialized || finalized) {
    return error(Code::invalid_argument, "options.use_communicator is set, but MPI is not initialised (call MPI_Init first)");
  }
  const MPI_Comm solver = MPI_Comm_f2c(static_cast<MPI_Fint>(fortran_handle));
  if (solver == MPI_COMM_NULL) return error(Code::invalid_argument, cat("options.communicator ", fortran_handle, " is MPI_COMM_NULL"));
  std::unique_ptr<Ranks> r = serial();
  PBVR_TRY(mpi_status(MPI_Comm_dup(solver, &r->impl_->comm), "MPI_Comm_dup"));
  r->impl_->free = true;
  // Errors come back as codes (turned into Status), never abort the solver.
  PBVR_TRY(mpi_status(MPI_Comm_set_errhandler(r->impl_->comm, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler"));
  MPI_Comm_rank(r->impl_->comm, &r->rank_);
  MPI_Comm_size(r->impl_->comm, &r->size_);
  return r;
#else
  (void)fortran_handle;
  return error(Code::unsupported, "options.use_communicator is set, but this pbvr library was built without MPI (install libopenmpi-dev and rebuild)");
#endif
}

std::pair<int, int> Ranks::rows(int rank, int size, int height) {
  const auto cut = [&](int r) { return static_cast<int>(static_cast<std::int64_t>(height) * r / size); };
  return {cut(rank), cut(rank + 1)};
}

core::Status Ranks::agree(const core::Status& local) {
  if (!failure_.ok()) return failure_;
  if (size_ == 1) {
    if (!local.ok()) failure_ = local;
    return local;
  }
#ifdef PBVR_HAVE_MPI
  // The lowest failing rank (size_ when none), then its code and message from it.
  int mine = local.ok() ? size_ : rank_, first = size_;
  if (auto s = mpi_status(MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, impl_->comm), "MPI_Allreduce"); !s.ok()) {
    return failure_ = s;
  }
  if (first == size_) return core::Status::success();
  int header[2] = {static_cast<int>(local.code), static_cast<int>(std::min<std::size_t>(local.message.size(), 1 << 16))};
  if (auto s = mpi_status(MPI_Bcast(header, 2, MPI_INT, first, impl_->comm), "MPI_Bcast"); !s.ok()) return failure_ = s;
  std::string message = rank_ == first ? local.message.substr(0, static_cast<std::size_t>(header[1]))
                                       : std::string(static_cast<std::size_t>(header[1]), ' ');
  if (auto s = mpi_status(MPI_Bcast(message.data(), header[1], MPI_CHAR, first, impl_->comm), "MPI_Bcast"); !s.ok()) return failure_ = s;
  failure_ = error(static_cast<Code>(header[0]), cat("rank ", first, ": ", message));
  return failure_;
#else
  return local;
#endif
}

core::Status Ranks::composite(const core::Status& local, const vk::SamplePass& pass) {
  PBVR_TRY(agree(local));
  if (size_ == 1) return core::Status::success();
  const auto started = std::chrono::steady_clock::now();
  core::Status s = method_ == CompositeMethod::reduce_scatter ? composite_reduce_scatter(pass) : composite_rectangles(pass);
  if (!s.ok()) return failure_ = s;
  ++stats_.passes;
  stats_.composite_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return core::Status::success();
}

#ifdef PBVR_HAVE_MPI
namespace {

// Samples [x0, x1) x [y0, y1) of the (W L) x (H L) grid; empty when x0 >= x1 or y0 >= y1.
struct Rect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x0 >= x1 || y0 >= y1; }
  // The rows of the rectangle in [first, last).
  Rect rows(int first, int last) const {
    Rect r = *this;
    r.y0 = std::max(y0, first);
    r.y1 = std::min(y1, last);
    return r;
  }
  std::size_t samples() const { return empty() ? 0 : static_cast<std::size_t>(x1 - x0) * static_cast<std::size_t>(y1 - y0); }
};

// The smallest rectangle holding every sample of the pass a particle hit (any repetition).
Rect covered(const vk::SamplePass& pass) {
  const int columns = static_cast<int>(pass.width * pass.subpixel), rows = static_cast<int>(pass.height * pass.subpixel);
  const std::size_t row_words = static_cast<std::size_t>(columns) * pass.count;
  return tbb::parallel_reduce(
      tbb::blocked_range<int>(0, rows, 16), Rect{columns, rows, 0, 0},
      [&](const tbb::blocked_range<int>& range, Rect r) {
        for (int y = range.begin(); y != range.end(); ++y) {
          const std::uint64_t* row = pass.samples.data() + static_cast<std::size_t>(y) * row_words;
          const std::uint64_t* end = row + row_words;
          const std::uint64_t* hit = std::find_if(row, end, [](std::uint64_t v) { return v != vk::kEmptySample; });
          if (hit == end) continue;
          const auto last = std::find_if(std::make_reverse_iterator(end), std::make_reverse_iterator(hit),
                                         [](std::uint64_t v) { return v != vk::kEmptySample; });
          r.x0 = std::min(r.x0, static_cast<int>((hit - row) / pass.count));
          r.x1 = std::max(r.x1, static_cast<int>((last.base() - 1 - row) / pass.count) + 1);
          r.y0 = std::min(r.y0, y);
          r.y1 = std::max(r.y1, y + 1);
        }
        return r;
      },
      [](Rect a, const Rect& b) {
        return Rect{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
      });
}

}  // namespace
#endif

core::Status Ranks::composite_rectangles(const vk::SamplePass& pass) {
#ifdef PBVR_HAVE_MPI
  // Every rank's covered rectangle, then to each rank the part of this rank's that lies in its
  // slice of rows, and from each rank the part of its rectangle in this rank's slice.
  const Rect mine = covered(pass);
  std::vector<Rect> rects(static_cast<std::size_t>(size_));
  PBVR_TRY(mpi_status(MPI_Allgather(&mine, 4, MPI_INT, rects.data(), 4, MPI_INT, impl_->comm), "MPI_Allgather"));
  const int L = static_cast<int>(pass.subpixel);
  const std::size_t row_words = std::size_t{pass.width} * pass.subpixel * pass.count;
  const auto slice = [&](int r) {
    const auto [first, last] = rows(r, size_, static_cast<int>(pass.height));
    return std::pair{first * L, last * L};
  };
  if (method_ == CompositeMethod::adaptive) {
    // What all ranks would send: each rectangle less its part in its own rank's slice, against
    // the (N - 1) / N of every buffer a reduce-scatter moves.
    std::size_t outside = 0;
    for (int r = 0; r < size_; ++r) {
      const auto [first, last] = slice(r);
      outside += rects[r].samples() - rects[r].rows(first, last).samples();
    }
    const std::size_t samples = std::size_t{pass.width} * pass.height * pass.subpixel * pass.subpixel;
    if (2 * outside > samples * static_cast<std::size_t>(size_ - 1)) return composite_reduce_scatter(pass);
  }
  // The words of rectangle `r` (rows already cut), row by row, out of or into the samples.
  const auto each_run = [&](const Rect& r, auto&& f) {
    if (r.empty()) return;
    const std::size_t length = static_cast<std::size_t>(r.x1 - r.x0) * pass.count;
    for (int y = r.y0; y < r.y1; ++y) f(pass.samples.data() + static_cast<std::size_t>(y) * row_words + static_cast<std::size_t>(r.x0) * pass.count, length);
  };
  std::vector<int> send_counts(rects.size()), send_at(rects.size()), receive_counts(rects.size()), receive_at(rects.size());
  std::size_t send_total = 0, receive_total = 0;
  const auto [my_first, my_last] = slice(rank_);
  for (int r = 0; r < size_; ++r) {
    const auto [first, last] = slice(r);
    const std::size_t out = r == rank_ ? 0 : mine.rows(first, last).samples() * pass.count;
    const std::size_t in = r == rank_ ? 0 : rects[r].rows(my_first, my_last).samples() * pass.count;
    if (send_total + out > static_cast<std::size_t>(INT_MAX) || receive_total + in > static_cast<std::size_t>(INT_MAX)) {
      return error(Code::unsupported, cat("a composite of ", send_total + out, " samples exceeds one MPI count"));
    }
    send_at[r] = static_cast<int>(send_total);
    send_counts[r] = static_cast<int>(out);
    receive_at[r] = static_cast<int>(receive_total);
    receive_counts[r] = static_cast<int>(in);
    send_total += out;
    receive_total += in;
  }
  std::vector<std::uint64_t> sent(send_total), received(receive_total);
  for (int r = 0; r < size_; ++r) {
    if (r == rank_) continue;
    const auto [first, last] = slice(r);
    std::uint64_t* at = sent.data() + send_at[r];
    each_run(mine.rows(first, last), [&](const std::uint64_t* run, std::size_t length) { at = std::copy(run, run + length, at); });
  }
  PBVR_TRY(mpi_status(MPI_Alltoallv(sent.data(), send_counts.data(), send_at.data(), MPI_UINT64_T, received.data(), receive_counts.data(),
                                    receive_at.data(), MPI_UINT64_T, impl_->comm),
                      "MPI_Alltoallv"));
  for (int r = 0; r < size_; ++r) {
    if (r == rank_) continue;
    const std::uint64_t* from = received.data() + receive_at[r];
    each_run(rects[r].rows(my_first, my_last), [&](std::uint64_t* run, std::size_t length) {
      for (std::size_t i = 0; i < length; ++i) run[i] = std::min(run[i], from[i]);
      from += length;
    });
  }
  stats_.sample_bytes += send_total * 8;
  return core::Status::success();
#else
  (void)pass;
  return core::Status::success();
#endif
}

core::Status Ranks::composite_reduce_scatter(const vk::SamplePass& pass) {
#ifdef PBVR_HAVE_MPI
  // Rank r's slice: its pixel rows (L sample rows each) of all the pass's repetitions, one range
  // (a sample's repetitions are interleaved, vk::SamplePass), in rank order: one reduce-scatter
  // of the whole buffer hands each rank its slice.
  const std::size_t band = std::size_t{pass.width} * pass.subpixel * pass.subpixel * pass.count;  // samples per pixel row
  std::vector<int> counts(static_cast<std::size_t>(size_));
  for (int r = 0; r < size_; ++r) {
    const auto [first, last] = rows(r, size_, static_cast<int>(pass.height));
    const std::size_t length = static_cast<std::size_t>(last - first) * band;
    if (length > static_cast<std::size_t>(INT_MAX)) return error(Code::unsupported, cat("a slice of ", length, " samples exceeds one MPI count"));
    counts[r] = static_cast<int>(length);
  }
  std::vector<std::uint64_t> mine(static_cast<std::size_t>(counts[rank_]));
  PBVR_TRY(mpi_status(MPI_Reduce_scatter(pass.samples.data(), mine.data(), counts.data(), MPI_UINT64_T, MPI_MIN, impl_->comm),
                      "MPI_Reduce_scatter"));
  const int first = rows(rank_, size_, static_cast<int>(pass.height)).first;
  std::copy(mine.begin(), mine.end(), pass.samples.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(first) * band));
  stats_.sample_bytes += pass.samples.size() * 8;
  return core::Status::success();
#else
  (void)pass;
  return core::Status::success();
#endif
}

void Ranks::attach(vk::RenderOptions& options, int height) {
  if (size_ == 1) return;
  options.composite = [this](const core::Status& local, const vk::SamplePass& pass) { return composite(local, pass); };
  options.agree_stop = [this](bool over_budget) -> core::Result<bool> {
    std::uint64_t any = over_budget ? 1 : 0;
    PBVR_TRY(reduce(core::Status::success(), std::span(&any, 1), Reduction::max));
    return any != 0;
  };
  const auto [first, last] = rows(rank_, size_, height);
  options.first_row = static_cast<std::uint32_t>(first);
  options.last_row = static_cast<std::uint32_t>(last);
}

core::Result<core::Image> Ranks::gather(core::Result<core::Image> local) {
  PBVR_TRY(agree(local.status()));
  if (size_ == 1) return local;
#ifdef PBVR_HAVE_MPI
  const auto started = std::chrono::steady_clock::now();
  core::Image& image = local.value();
  const int w = image.width, h = image.height;
  const bool depth = !image.depth.empty();
  std::vector<int> rgba_counts(static_cast<std::size_t>(size_)), rgba_at(rgba_counts.size());
  std::vector<int> depth_counts(rgba_counts.size()), depth_at(rgba_counts.size());
  for (int r = 0; r < size_; ++r) {
    const auto [first, last] = rows(r, size_, h);
    depth_at[r] = first * w;
    depth_counts[r] = (last - first) * w;
    rgba_at[r] = 4 * depth_at[r];
    rgba_counts[r] = 4 * depth_counts[r];
  }
  // Rank 0 receives in place (its own rows are already where they belong).
  const bool root_rank = rank_ == 0;
  core::Status s = mpi_status(
      MPI_Gatherv(root_rank ? MPI_IN_PLACE : image.rgba.data() + rgba_at[rank_], rgba_counts[rank_], MPI_FLOAT, image.rgba.data(),
                  rgba_counts.data(), rgba_at.data(), MPI_FLOAT, 0, impl_->comm),
      "MPI_Gatherv");
  if (s.ok() && depth) {
    s = mpi_status(MPI_Gatherv(root_rank ? MPI_IN_PLACE : image.depth.data() + depth_at[rank_], depth_counts[rank_], MPI_FLOAT,
                               image.depth.data(), depth_counts.data(), depth_at.data(), MPI_FLOAT, 0, impl_->comm),
                   "MPI_Gatherv");
  }
  if (!s.ok()) return failure_ = s;
  if (!root_rank) stats_.gather_bytes += static_cast<std::uint64_t>(rgba_counts[rank_] + (depth ? depth_counts[rank_] : 0)) * 4;
  stats_.gather_s += since(started);
  return local;
#else
  return local;
#endif
}

core::Status Ranks::reduce_words(const core::Status& local, void* values, std::size_t count, bool real, Reduction op) {
  PBVR_TRY(agree(local));
  if (size_ == 1 || count == 0) return core::Status::success();
#ifdef PBVR_HAVE_MPI
  const MPI_Op mpi_op = op == Reduction::sum ? MPI_SUM : op == Reduction::min ? MPI_MIN : MPI_MAX;
  if (auto s = mpi_status(MPI_Allreduce(MPI_IN_PLACE, values, static_cast<int>(count), real ? MPI_DOUBLE : MPI_UINT64_T, mpi_op, impl_->comm),
                          "MPI_Allreduce");
      !s.ok()) {
    return failure_ = s;
  }
#else
  (void)values;
  (void)real;
  (void)op;
#endif
  return core::Status::success();
}

core::Status Ranks::reduce(const core::Status& local, std::span<double> values, Reduction op) {
  return reduce_words(local, values.data(), values.size(), true, op);
}

core::Status Ranks::reduce(const core::Status& local, std::span<std::uint64_t> values, Reduction op) {
  return reduce_words(local, values.data(), values.size(), false, op);
}

core::Status Ranks::broadcast(const core::Status& local, std::string& text) {
  PBVR_TRY(agree(local));
  if (size_ == 1) return core::Status::success();
#ifdef PBVR_HAVE_MPI
  if (text.size() > static_cast<std::size_t>(INT_MAX)) return failure_ = error(Code::unsupported, "a broadcast text exceeds one MPI count");
  int length = static_cast<int>(text.size());
  if (auto s = mpi_status(MPI_Bcast(&length, 1, MPI_INT, 0, impl_->comm), "MPI_Bcast"); !s.ok()) return failure_ = s;
  text.resize(static_cast<std::size_t>(length));
  if (auto s = mpi_status(MPI_Bcast(text.data(), length, MPI_CHAR, 0, impl_->comm), "MPI_Bcast"); !s.ok()) return failure_ = s;
#endif
  return core::Status::success();
}

}  // namespace pbvr::insitu
