// What the depth composite of a distributed render costs, per repetition and per frame,
// against the number of ranks and the image size. Run under mpirun, once per rank count:
//
//   for n in 1 2 4; do mpirun --oversubscribe -np $n build/bin/pbvr_bench_composite REPORT.json; done
//
// Each run appends its rows to REPORT.json (rank 0 writes). One pass of K = 1 repetition at
// subpixel level L = 1 is timed (the composite hook as the projector calls it: status check, then
// each method of insitu/distributed.h: the covered rectangles exchanged with MPI_Alltoallv, the
// whole buffer through MPI_Reduce_scatter with MPI_MIN, or the adaptive choice between them), then the gather of the final image's
// rows (RGBA + depth floats) to rank 0, warm-up then the median of 7. A frame of R repetitions
// composites R such buffers (in R / K passes): frame = R x repetition.
// Two coverages: "compact", each rank's particles in a square of side W N^(-1/3) (a compact part
// of a mesh split N ways covers about N^(-2/3) of the screen), the squares spread along the
// diagonal; "full", every rank over the whole screen (slabs seen along their normal). Covered
// samples are random with a third empty, as a sparse volume leaves them.
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <random>

#include "examples/bench/bench_util.h"
#include "insitu/distributed.h"

namespace {

using pbvr::insitu::Ranks;

using Clock = std::chrono::steady_clock;
constexpr int kFrameRepetitions = 16;  // R of the default render

nlohmann::json measure(Ranks& ranks, std::uint32_t size, pbvr::insitu::CompositeMethod method, bool compact) {
  const std::size_t count = std::size_t{size} * size;
  std::vector<std::uint64_t> samples(count, pbvr::vk::kEmptySample), scratch(count);
  std::mt19937_64 random(static_cast<std::uint64_t>(ranks.rank()) + 1);
  const int n = ranks.size();
  const auto side = compact ? static_cast<std::uint32_t>(std::ceil(size * std::pow(n, -1.0 / 3.0))) : size;
  const std::uint32_t at = n > 1 ? (size - side) * static_cast<std::uint32_t>(ranks.rank()) / static_cast<std::uint32_t>(n - 1) : 0;
  for (std::uint32_t y = at; y < at + side; ++y) {
    for (std::uint32_t x = at; x < at + side; ++x) samples[std::size_t{y} * size + x] = random() % 3 == 0 ? pbvr::vk::kEmptySample : random();
  }
  ranks.set_composite_method(method);
  std::uint64_t sent = 0;  // bytes this rank sent in the last composite
  bool ok = true;
  double elapsed = 0.0;  // the last timed call's seconds
  // The copies that restore the inputs stay outside the timed region.
  const auto timed = [&](const std::function<bool()>& prepare_and_run) {
    pbvr::bench::Timing t;
    for (int run = -2; run < 7; ++run) {
      const double seconds = prepare_and_run() ? elapsed : -1.0;
      ok = ok && seconds >= 0.0;
      if (run >= 0) t.seconds.push_back(seconds);
    }
    return t;
  };
  const pbvr::bench::Timing composite = timed([&] {
    scratch = samples;
    ranks.reset_stats();
    const auto started = Clock::now();
    const bool done = ranks.composite(pbvr::core::Status::success(), {scratch, size, size, 1, 1}).ok();
    elapsed = std::chrono::duration<double>(Clock::now() - started).count();
    sent = ranks.stats().sample_bytes;
    return done;
  });
  const pbvr::core::Image image = pbvr::core::Image::make(static_cast<int>(size), static_cast<int>(size), true);
  const pbvr::bench::Timing gather = timed([&] {
    pbvr::core::Image copy = image;
    const auto started = Clock::now();
    const bool done = ranks.gather(std::move(copy)).ok();
    elapsed = std::chrono::duration<double>(Clock::now() - started).count();
    return done;
  });
  const double buffer_bytes = static_cast<double>(count) * 8.0;
  // Bytes sent, summed over the ranks (the network's load) and the most any rank sent. Gather:
  // rank 0 receives every other rank's rows, 20 bytes per pixel.
  std::array<std::uint64_t, 2> total_and_max = {sent, sent};
  (void)ranks.reduce(pbvr::core::Status::success(), std::span(total_and_max.data(), 1), pbvr::insitu::Reduction::sum);
  (void)ranks.reduce(pbvr::core::Status::success(), std::span(total_and_max.data() + 1, 1), pbvr::insitu::Reduction::max);
  const double gather_bytes = static_cast<double>(count) * 20.0 * (n - 1) / n;
  return {{"ranks", n},
          {"size", {size, size}},
          {"method", method == pbvr::insitu::CompositeMethod::adaptive     ? "adaptive"
                     : method == pbvr::insitu::CompositeMethod::rectangles ? "rectangles"
                                                                           : "reduce_scatter"},
          {"coverage", compact ? "compact" : "full"},
          {"ok", ok},
          {"sample_buffer_bytes_per_repetition", buffer_bytes},
          {"bytes_sent_all_ranks_per_repetition", total_and_max[0]},
          {"bytes_sent_max_rank_per_repetition", total_and_max[1]},
          {"gather_bytes_to_rank0_per_frame", gather_bytes},
          {"composite_s_per_repetition", composite.to_json()},
          {"gather_s_per_frame", gather.to_json()},
          {"frame_repetitions", kFrameRepetitions},
          {"composite_s_per_frame", composite.median() * kFrameRepetitions + gather.median()},
          {"bytes_sent_max_rank_per_frame", static_cast<double>(total_and_max[1]) * kFrameRepetitions}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: mpirun -np N pbvr_bench_composite REPORT.json (rows are appended)\n";
    return 2;
  }
  auto launched = Ranks::from_launcher();
  if (!launched.ok()) {
    std::cerr << launched.status().message << "\n";
    return 1;
  }
  Ranks& ranks = **launched;
  std::vector<nlohmann::json> rows;
  for (const std::uint32_t size : {256u, 512u, 1024u}) {
    for (const bool compact : {true, false}) {
      for (const auto method : {pbvr::insitu::CompositeMethod::adaptive, pbvr::insitu::CompositeMethod::rectangles,
                                pbvr::insitu::CompositeMethod::reduce_scatter}) {
        rows.push_back(measure(ranks, size, method, compact));
      }
    }
  }
  if (!ranks.root()) return 0;
  const std::filesystem::path path = argv[1];
  nlohmann::json report = {{"benchmark", "depth composite across MPI ranks"},
                           {"machine", pbvr::bench::machine()},
                           {"mpi", "Debian 12 OpenMPI 4.1.4, one node, shared-memory transport, --oversubscribe"},
                           {"rows", nlohmann::json::array()}};
  if (std::filesystem::exists(path)) {
    std::ifstream in(path);
    report = nlohmann::json::parse(in, nullptr, false);
    if (report.is_discarded() || !report.contains("rows")) {
      std::cerr << path.string() << ": not a report of this benchmark\n";
      return 1;
    }
  }
  for (auto& row : rows) {
    std::cout << row.dump() << "\n";
    report["rows"].push_back(std::move(row));
  }
  return pbvr::bench::write_report(report, path.string(), true);
}
