// Node particles through their CPU twin (core::NodeKernel, shaders/shared/node_particle_body.h):
// where the TF is read, at each particle's interpolated scalar or at its node's.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "core/color/transfer_function.h"
#include "core/geometry/geometry.h"
#include "core/image/camera.h"
#include "core/mesh/generate.h"
#include "core/particles/node_particles.h"
#include "core/particles/render_params.h"
#include "core/particles/splat_cpu.h"

namespace pbvr::core {
namespace {

// One cube in Kuhn's six tetrahedra, all of which hold corner 0; a TF transparent at 0 whose
// opacity grows to 0.5 at 1, blue to red.
struct Cube {
  Mesh mesh = box_mesh({1, 1, 1}, glm::dvec3(0.0), glm::dvec3(1.0), BoxCells::tetrahedra);
  TransferTable table = tabulate(*parse_transfer_function(
      R"([{"Name": "ramp", "RGBPoints": [0, 0, 0, 1, 1, 1, 0, 0], "Points": [0, 0, 0.5, 0, 1, 0.5, 0.5, 0]}])", "ramp", ""));
  Camera camera = default_camera(bounds(mesh.view()), 32, 32);

  NodeParticles particles(const std::vector<double>& values) const {
    ScalarField s;
    s.values = values;
    s.min = *std::min_element(values.begin(), values.end());
    s.max = *std::max_element(values.begin(), values.end());
    auto built = build_node_particles(mesh.view(), s, NodeVolume::dual, false);
    EXPECT_TRUE(built.ok()) << built.status().message;
    return std::move(built).value();
  }
  gpu::RenderParams params(bool at_particle) const {
    ParticleSettings settings;
    settings.dt = 0.2;
    settings.node_tf_at_particle = at_particle;
    return render_params(camera, table, settings);
  }
};

// Node 0's scalar is 0, where the TF is transparent, and every other node's is 1. Read at the
// node, node 0 never has a particle; read at each particle, it has some, whose scalar (so colour
// and radius) varies with where in its share they land, never reaching 0's transparency.
TEST(NodeParticles, TheTfAtEachParticleFollowsTheScalarAcrossTheShare) {
  const Cube cube;
  const std::vector<double> values = {0, 1, 1, 1, 1, 1, 1, 1};
  const NodeParticles particles = cube.particles(values);
  const NodeKernel at_node(particles, cube.table.entries, cube.params(false));
  const NodeKernel at_particle(particles, cube.table.entries, cube.params(true));
  std::set<std::uint32_t> colours;
  std::set<float> radii;
  int drawn = 0;
  for (std::uint32_t r = 0; r < 200; ++r) {
    EXPECT_FALSE(at_node.particle(0, r).has_value());
    if (auto p = at_particle.particle(0, r)) {
      ++drawn;
      colours.insert(p->payload);
      radii.insert(p->radius);
    }
  }
  EXPECT_GT(drawn, 150);  // transparent only where the point lands exactly on node 0
  EXPECT_GT(colours.size(), 50u);
  EXPECT_GT(radii.size(), 50u);
  // Node 7 (scalar 1, every cell of it at 1 but node 0's corner): read at the node, one radius.
  std::set<float> node_radii;
  for (std::uint32_t r = 0; r < 50; ++r) node_radii.insert(at_node.particle(7, r)->radius);
  EXPECT_EQ(node_radii.size(), 1u);
}

// Where the TF is transparent over every scalar of a node's cells, neither way places a particle.
TEST(NodeParticles, NodesWhoseCellsAreAllTransparentHaveNone) {
  const Cube cube;
  const NodeParticles particles = cube.particles(std::vector<double>(8, 0.0));
  for (const bool at_particle : {false, true}) {
    const NodeKernel kernel(particles, cube.table.entries, cube.params(at_particle));
    for (std::uint32_t node = 0; node < 8; ++node) EXPECT_FALSE(kernel.particle(node, 0).has_value()) << node;
  }
}

}  // namespace
}  // namespace pbvr::core
