#include "insitu/distributed.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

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
};
bool built_with_mpi() { return true; }
#else
struct Ranks::Impl {};
bool built_with_mpi() { return false; }
#endif

Ranks::Ranks() : impl_(std::make_unique<Impl>()) {}

Ranks::~Ranks() {
#ifdef PBVR_HAVE_MPI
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
  MPI_Bcast(header, 2, MPI_INT, first, impl_->comm);
  std::string message = rank_ == first ? local.message.substr(0, static_cast<std::size_t>(header[1]))
                                       : std::string(static_cast<std::size_t>(header[1]), ' ');
  MPI_Bcast(message.data(), header[1], MPI_CHAR, first, impl_->comm);
  failure_ = error(static_cast<Code>(header[0]), cat("rank ", first, ": ", message));
  return failure_;
#else
  return local;
#endif
}

core::Status Ranks::composite(const core::Status& local, const vk::SamplePass& pass) {
  PBVR_TRY(agree(local));
  if (size_ == 1) return core::Status::success();
#ifdef PBVR_HAVE_MPI
  const auto started = std::chrono::steady_clock::now();
  // Rank r's slice: its pixel rows (L sample rows each) of all the pass's repetitions, one range
  // (a sample's repetitions are interleaved, vk::SamplePass), in rank order: one reduce-scatter
  // of the whole buffer hands each rank its slice.
  const std::size_t band = std::size_t{pass.width} * pass.subpixel * pass.subpixel * pass.count;  // samples per pixel row
  std::vector<int> counts(static_cast<std::size_t>(size_));
  for (int r = 0; r < size_; ++r) {
    const auto [first, last] = rows(r, size_, static_cast<int>(pass.height));
    const std::size_t length = static_cast<std::size_t>(last - first) * band;
    if (length > static_cast<std::size_t>(INT_MAX)) {
      return failure_ = error(Code::unsupported, cat("a slice of ", length, " samples exceeds one MPI count"));
    }
    counts[r] = static_cast<int>(length);
  }
  std::vector<std::uint64_t> mine(static_cast<std::size_t>(counts[rank_]));
  if (auto s = mpi_status(MPI_Reduce_scatter(pass.samples.data(), mine.data(), counts.data(), MPI_UINT64_T, MPI_MIN, impl_->comm),
                          "MPI_Reduce_scatter");
      !s.ok()) {
    return failure_ = s;
  }
  const int first = rows(rank_, size_, static_cast<int>(pass.height)).first;
  std::copy(mine.begin(), mine.end(), pass.samples.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(first) * band));
  ++stats_.passes;
  stats_.sample_bytes += pass.samples.size() * 8;
  stats_.composite_s += since(started);
  return core::Status::success();
#else
  (void)pass;
  return core::Status::success();
#endif
}

void Ranks::attach(vk::RenderOptions& options, int height) {
  if (size_ == 1) return;
  options.composite = [this](const core::Status& local, const vk::SamplePass& pass) { return composite(local, pass); };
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

core::Status Ranks::all_sum(const void* value, void* total, bool real) {
#ifdef PBVR_HAVE_MPI
  if (auto s = mpi_status(MPI_Allreduce(value, total, 1, real ? MPI_DOUBLE : MPI_UINT64_T, MPI_SUM, impl_->comm), "MPI_Allreduce");
      !s.ok()) {
    return failure_ = s;
  }
#else
  std::memcpy(total, value, 8);
  (void)real;
#endif
  return core::Status::success();
}

core::Result<std::uint64_t> Ranks::sum(const core::Status& local, std::uint64_t value) {
  PBVR_TRY(agree(local));
  std::uint64_t total = value;
  if (size_ > 1) PBVR_TRY(all_sum(&value, &total, false));
  return total;
}

core::Result<double> Ranks::sum(const core::Status& local, double value) {
  PBVR_TRY(agree(local));
  double total = value;
  if (size_ > 1) PBVR_TRY(all_sum(&value, &total, true));
  return total;
}

}  // namespace pbvr::insitu
