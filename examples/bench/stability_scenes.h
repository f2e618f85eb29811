// The stability suite's scenes (docs/accuracy.md, "Where the methods fail"), shared by its
// tests (tests/vk/stability_test.cpp) and by pbvr_bench_stability, which writes them as files
// for the command-line benchmarks (auto_bench.py --stability).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "core/color/transfer_function.h"
#include "core/image/camera.h"
#include "core/mesh/mesh.h"
#include "core/status.h"

namespace pbvr::bench {

// A mesh with node field "T", a TF over [0, 1] (as given: not rescaled to the data), a camera
// and the ray segment dt.
struct StabilityScene {
  core::Mesh mesh;
  core::TransferFunction tf = *core::builtin_preset("viridis");
  core::Camera camera;
  double dt = 0.0;
};

// The suite's field: a Gaussian blob in the unit cube, in (0, 1].
double stability_blob(glm::dvec3 p);

// Sets T from f at every node, the default camera at pixels x pixels and dt = the mean edge
// (0.1 for a mesh without cells).
void finish_scene(StabilityScene& scene, const std::function<double(glm::dvec3)>& f, int pixels);

// The scenes with an image to compare, in the suite's order.
const std::vector<std::string>& stability_scene_names();

// One of them at pixels x pixels; another name: invalid_argument listing them.
core::Result<StabilityScene> stability_scene(std::string_view name, int pixels);

}  // namespace pbvr::bench
