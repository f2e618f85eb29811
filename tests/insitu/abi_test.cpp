// The C ABI pinned (style.md §5): enum values, struct sizes and field offsets may only be added
// to, never changed. The same numbers are checked as a strict C99 compiler sees them
// (abi_c99.c) and as the Fortran module declares them (fortran_abi.f90).
#include <gtest/gtest.h>

#include <cstddef>
#include <map>
#include <sstream>
#include <string>

#include "insitu/pbvr.h"
#include "tests/core/test_util.h"

extern "C" {
size_t pbvr_c99_size(int which);
uint32_t pbvr_c99_init_size(int which);
}

namespace {

#define PBVR_C_VALUE(name) {#name, static_cast<long long>(name)}
#define PBVR_C_OFFSET(type, field) {"offsetof(" #type ", " #field ")", static_cast<long long>(offsetof(type, field))}

// Every value the Fortran module mirrors, from the C header.
const std::map<std::string, long long>& c_values() {
  static const std::map<std::string, long long> values = {
      PBVR_C_VALUE(PBVR_ABI_VERSION), PBVR_C_VALUE(PBVR_MAX_COMPONENTS),
      PBVR_C_VALUE(PBVR_OK), PBVR_C_VALUE(PBVR_INVALID_ARGUMENT), PBVR_C_VALUE(PBVR_IO_ERROR),
      PBVR_C_VALUE(PBVR_UNSUPPORTED), PBVR_C_VALUE(PBVR_OUT_OF_MEMORY), PBVR_C_VALUE(PBVR_DEVICE_ERROR),
      PBVR_C_VALUE(PBVR_INTERNAL), PBVR_C_VALUE(PBVR_DISABLED),
      PBVR_C_VALUE(PBVR_TYPE_NONE), PBVR_C_VALUE(PBVR_FLOAT32), PBVR_C_VALUE(PBVR_FLOAT64), PBVR_C_VALUE(PBVR_INT32),
      PBVR_C_VALUE(PBVR_INT64), PBVR_C_VALUE(PBVR_UINT8),
      PBVR_C_VALUE(PBVR_SHAPE_MIXED), PBVR_C_VALUE(PBVR_SHAPE_LINE), PBVR_C_VALUE(PBVR_SHAPE_TRIANGLE),
      PBVR_C_VALUE(PBVR_SHAPE_QUAD), PBVR_C_VALUE(PBVR_SHAPE_TET), PBVR_C_VALUE(PBVR_SHAPE_HEX),
      PBVR_C_VALUE(PBVR_SHAPE_WEDGE), PBVR_C_VALUE(PBVR_SHAPE_PYRAMID),
      PBVR_C_VALUE(PBVR_ASSOCIATION_VERTEX), PBVR_C_VALUE(PBVR_ASSOCIATION_ELEMENT),
      PBVR_C_VALUE(PBVR_MODE_NODE), PBVR_C_VALUE(PBVR_MODE_CELL),
      PBVR_C_VALUE(PBVR_SAMPLER_UNIFORM), PBVR_C_VALUE(PBVR_SAMPLER_METROPOLIS), PBVR_C_VALUE(PBVR_SAMPLER_REJECTION),
      PBVR_C_VALUE(PBVR_OUTPUT_PNG), PBVR_C_VALUE(PBVR_OUTPUT_EXR),
      PBVR_C_VALUE(PBVR_CAMERA_EYE), PBVR_C_VALUE(PBVR_CAMERA_TARGET), PBVR_C_VALUE(PBVR_CAMERA_UP),
      PBVR_C_VALUE(PBVR_CAMERA_FOVY), PBVR_C_VALUE(PBVR_CAMERA_ORTHO),
      {"sizeof(pbvr_array)", sizeof(pbvr_array)}, {"sizeof(pbvr_field)", sizeof(pbvr_field)},
      {"sizeof(pbvr_mesh)", sizeof(pbvr_mesh)}, {"sizeof(pbvr_state)", sizeof(pbvr_state)},
      {"sizeof(pbvr_options)", sizeof(pbvr_options)},
      {"pbvr_field.struct_size", sizeof(pbvr_field)}, {"pbvr_mesh.struct_size", sizeof(pbvr_mesh)},
      {"pbvr_state.struct_size", sizeof(pbvr_state)}, {"pbvr_options.struct_size", sizeof(pbvr_options)},
      PBVR_C_OFFSET(pbvr_array, count), PBVR_C_OFFSET(pbvr_array, offset), PBVR_C_OFFSET(pbvr_array, stride),
      PBVR_C_OFFSET(pbvr_array, type), PBVR_C_OFFSET(pbvr_array, reserved),
      PBVR_C_OFFSET(pbvr_field, association), PBVR_C_OFFSET(pbvr_field, name),
      PBVR_C_OFFSET(pbvr_field, component_count), PBVR_C_OFFSET(pbvr_field, reserved),
      PBVR_C_OFFSET(pbvr_field, components), PBVR_C_OFFSET(pbvr_mesh, shape),
      PBVR_C_OFFSET(pbvr_mesh, topology_version), PBVR_C_OFFSET(pbvr_mesh, node_count),
      PBVR_C_OFFSET(pbvr_mesh, cell_count), PBVR_C_OFFSET(pbvr_mesh, coords),
      PBVR_C_OFFSET(pbvr_mesh, connectivity), PBVR_C_OFFSET(pbvr_mesh, shapes),
      PBVR_C_OFFSET(pbvr_mesh, offsets), PBVR_C_OFFSET(pbvr_mesh, ghost_cells),
      PBVR_C_OFFSET(pbvr_mesh, node_owner), PBVR_C_OFFSET(pbvr_mesh, fields),
      PBVR_C_OFFSET(pbvr_mesh, field_count), PBVR_C_OFFSET(pbvr_mesh, reserved),
      PBVR_C_OFFSET(pbvr_mesh, global_node_ids), PBVR_C_OFFSET(pbvr_mesh, global_cell_ids),
      PBVR_C_OFFSET(pbvr_state, communicator), PBVR_C_OFFSET(pbvr_state, cycle),
      PBVR_C_OFFSET(pbvr_state, time), PBVR_C_OFFSET(pbvr_state, solver_step_s),
      PBVR_C_OFFSET(pbvr_options, mode), PBVR_C_OFFSET(pbvr_options, output_dir),
      PBVR_C_OFFSET(pbvr_options, file_template), PBVR_C_OFFSET(pbvr_options, field),
      PBVR_C_OFFSET(pbvr_options, tf), PBVR_C_OFFSET(pbvr_options, device), PBVR_C_OFFSET(pbvr_options, width),
      PBVR_C_OFFSET(pbvr_options, height), PBVR_C_OFFSET(pbvr_options, repetitions),
      PBVR_C_OFFSET(pbvr_options, subpixel_level), PBVR_C_OFFSET(pbvr_options, outputs),
      PBVR_C_OFFSET(pbvr_options, save_data), PBVR_C_OFFSET(pbvr_options, overwrite),
      PBVR_C_OFFSET(pbvr_options, max_failures), PBVR_C_OFFSET(pbvr_options, seed),
      PBVR_C_OFFSET(pbvr_options, camera_fields), PBVR_C_OFFSET(pbvr_options, range_from_data),
      PBVR_C_OFFSET(pbvr_options, validation), PBVR_C_OFFSET(pbvr_options, time_budget_s),
      PBVR_C_OFFSET(pbvr_options, dt), PBVR_C_OFFSET(pbvr_options, range), PBVR_C_OFFSET(pbvr_options, eye),
      PBVR_C_OFFSET(pbvr_options, target), PBVR_C_OFFSET(pbvr_options, up),
      PBVR_C_OFFSET(pbvr_options, fovy_degrees), PBVR_C_OFFSET(pbvr_options, ortho_height),
      PBVR_C_OFFSET(pbvr_options, background), PBVR_C_OFFSET(pbvr_options, steering_interval_s),
      PBVR_C_OFFSET(pbvr_options, sampler), PBVR_C_OFFSET(pbvr_options, reserved),
      PBVR_C_OFFSET(pbvr_options, cell_radius), PBVR_C_OFFSET(pbvr_options, cell_radius_pixels),
      PBVR_C_OFFSET(pbvr_options, max_particles), PBVR_C_OFFSET(pbvr_options, use_communicator),
      PBVR_C_OFFSET(pbvr_options, communicator), PBVR_C_OFFSET(pbvr_options, node_tf_at_node),
      PBVR_C_OFFSET(pbvr_options, linear_colors)};
  return values;
}

TEST(Abi, EnumValuesArePinned) {
  EXPECT_EQ(PBVR_ABI_VERSION, 2);
  EXPECT_EQ(PBVR_MAX_COMPONENTS, 9);
  const int status[] = {PBVR_OK, PBVR_INVALID_ARGUMENT, PBVR_IO_ERROR, PBVR_UNSUPPORTED,
                        PBVR_OUT_OF_MEMORY, PBVR_DEVICE_ERROR, PBVR_INTERNAL, PBVR_DISABLED};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(status[i], i);
  const int types[] = {PBVR_TYPE_NONE, PBVR_FLOAT32, PBVR_FLOAT64, PBVR_INT32, PBVR_INT64, PBVR_UINT8};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(types[i], i);
  EXPECT_EQ(PBVR_SHAPE_MIXED, 0);
  EXPECT_EQ(PBVR_SHAPE_LINE, 3);
  EXPECT_EQ(PBVR_SHAPE_TRIANGLE, 5);
  EXPECT_EQ(PBVR_SHAPE_QUAD, 9);
  EXPECT_EQ(PBVR_SHAPE_TET, 10);
  EXPECT_EQ(PBVR_SHAPE_HEX, 12);
  EXPECT_EQ(PBVR_SHAPE_WEDGE, 13);
  EXPECT_EQ(PBVR_SHAPE_PYRAMID, 14);
  EXPECT_EQ(PBVR_ASSOCIATION_VERTEX, 0);
  EXPECT_EQ(PBVR_ASSOCIATION_ELEMENT, 1);
  EXPECT_EQ(PBVR_MODE_NODE, 0);
  EXPECT_EQ(PBVR_MODE_CELL, 1);
  EXPECT_EQ(PBVR_SAMPLER_UNIFORM, 0);
  EXPECT_EQ(PBVR_SAMPLER_METROPOLIS, 1);
  EXPECT_EQ(PBVR_SAMPLER_REJECTION, 2);
  EXPECT_EQ(PBVR_OUTPUT_PNG, 1);
  EXPECT_EQ(PBVR_OUTPUT_EXR, 2);
  EXPECT_EQ(PBVR_CAMERA_EYE, 1);
  EXPECT_EQ(PBVR_CAMERA_TARGET, 2);
  EXPECT_EQ(PBVR_CAMERA_UP, 4);
  EXPECT_EQ(PBVR_CAMERA_FOVY, 8);
  EXPECT_EQ(PBVR_CAMERA_ORTHO, 16);
}

TEST(Abi, StructLayoutsArePinned) {
  EXPECT_EQ(sizeof(pbvr_array), 40u);
  EXPECT_EQ(offsetof(pbvr_array, count), 8u);
  EXPECT_EQ(offsetof(pbvr_array, offset), 16u);
  EXPECT_EQ(offsetof(pbvr_array, stride), 24u);
  EXPECT_EQ(offsetof(pbvr_array, type), 32u);

  EXPECT_EQ(sizeof(pbvr_field), 384u);
  EXPECT_EQ(offsetof(pbvr_field, association), 4u);
  EXPECT_EQ(offsetof(pbvr_field, name), 8u);
  EXPECT_EQ(offsetof(pbvr_field, component_count), 16u);
  EXPECT_EQ(offsetof(pbvr_field, components), 24u);

  EXPECT_EQ(sizeof(pbvr_mesh), 448u);
  EXPECT_EQ(offsetof(pbvr_mesh, shape), 4u);
  EXPECT_EQ(offsetof(pbvr_mesh, topology_version), 8u);
  EXPECT_EQ(offsetof(pbvr_mesh, node_count), 16u);
  EXPECT_EQ(offsetof(pbvr_mesh, cell_count), 24u);
  EXPECT_EQ(offsetof(pbvr_mesh, coords), 32u);
  EXPECT_EQ(offsetof(pbvr_mesh, connectivity), 152u);
  EXPECT_EQ(offsetof(pbvr_mesh, shapes), 192u);
  EXPECT_EQ(offsetof(pbvr_mesh, offsets), 232u);
  EXPECT_EQ(offsetof(pbvr_mesh, ghost_cells), 272u);
  EXPECT_EQ(offsetof(pbvr_mesh, node_owner), 312u);
  EXPECT_EQ(offsetof(pbvr_mesh, fields), 352u);
  EXPECT_EQ(offsetof(pbvr_mesh, field_count), 360u);
  EXPECT_EQ(offsetof(pbvr_mesh, reserved), 364u);
  EXPECT_EQ(offsetof(pbvr_mesh, global_node_ids), 368u);  // ABI version 2
  EXPECT_EQ(offsetof(pbvr_mesh, global_cell_ids), 408u);

  EXPECT_EQ(sizeof(pbvr_state), 32u);
  EXPECT_EQ(offsetof(pbvr_state, communicator), 4u);
  EXPECT_EQ(offsetof(pbvr_state, cycle), 8u);
  EXPECT_EQ(offsetof(pbvr_state, time), 16u);
  EXPECT_EQ(offsetof(pbvr_state, solver_step_s), 24u);

  EXPECT_EQ(sizeof(pbvr_options), 296u);
  EXPECT_EQ(offsetof(pbvr_options, mode), 4u);
  EXPECT_EQ(offsetof(pbvr_options, output_dir), 8u);
  EXPECT_EQ(offsetof(pbvr_options, file_template), 16u);
  EXPECT_EQ(offsetof(pbvr_options, field), 24u);
  EXPECT_EQ(offsetof(pbvr_options, tf), 32u);
  EXPECT_EQ(offsetof(pbvr_options, device), 40u);
  EXPECT_EQ(offsetof(pbvr_options, width), 48u);
  EXPECT_EQ(offsetof(pbvr_options, height), 52u);
  EXPECT_EQ(offsetof(pbvr_options, repetitions), 56u);
  EXPECT_EQ(offsetof(pbvr_options, subpixel_level), 60u);
  EXPECT_EQ(offsetof(pbvr_options, outputs), 64u);
  EXPECT_EQ(offsetof(pbvr_options, save_data), 68u);
  EXPECT_EQ(offsetof(pbvr_options, overwrite), 72u);
  EXPECT_EQ(offsetof(pbvr_options, max_failures), 76u);
  EXPECT_EQ(offsetof(pbvr_options, seed), 80u);
  EXPECT_EQ(offsetof(pbvr_options, camera_fields), 84u);
  EXPECT_EQ(offsetof(pbvr_options, range_from_data), 88u);
  EXPECT_EQ(offsetof(pbvr_options, validation), 92u);
  EXPECT_EQ(offsetof(pbvr_options, time_budget_s), 96u);
  EXPECT_EQ(offsetof(pbvr_options, dt), 104u);
  EXPECT_EQ(offsetof(pbvr_options, range), 112u);
  EXPECT_EQ(offsetof(pbvr_options, eye), 128u);
  EXPECT_EQ(offsetof(pbvr_options, target), 152u);
  EXPECT_EQ(offsetof(pbvr_options, up), 176u);
  EXPECT_EQ(offsetof(pbvr_options, fovy_degrees), 200u);
  EXPECT_EQ(offsetof(pbvr_options, ortho_height), 208u);
  EXPECT_EQ(offsetof(pbvr_options, background), 216u);
  EXPECT_EQ(offsetof(pbvr_options, steering_interval_s), 240u);
  EXPECT_EQ(offsetof(pbvr_options, sampler), 248u);
  EXPECT_EQ(offsetof(pbvr_options, cell_radius), 256u);
  EXPECT_EQ(offsetof(pbvr_options, cell_radius_pixels), 264u);
  EXPECT_EQ(offsetof(pbvr_options, max_particles), 272u);
  EXPECT_EQ(offsetof(pbvr_options, use_communicator), 280u);  // ABI version 2
  EXPECT_EQ(offsetof(pbvr_options, communicator), 284u);
  EXPECT_EQ(offsetof(pbvr_options, node_tf_at_node), 288u);
  EXPECT_EQ(offsetof(pbvr_options, linear_colors), 292u);
}

TEST(Abi, C99SeesTheSameStructs) {
  const std::size_t sizes[] = {sizeof(pbvr_array), sizeof(pbvr_field), sizeof(pbvr_mesh), sizeof(pbvr_state), sizeof(pbvr_options)};
  for (int i = 0; i < 5; ++i) EXPECT_EQ(pbvr_c99_size(i), sizes[i]) << "struct " << i;
  for (int i = 1; i < 5; ++i) EXPECT_EQ(pbvr_c99_init_size(i), sizes[i]) << "PBVR_*_INIT of struct " << i;
  const pbvr_options cxx = PBVR_OPTIONS_INIT;
  EXPECT_EQ(cxx.struct_size, sizeof(pbvr_options));
  EXPECT_EQ(cxx.width, 0);
}

TEST(Abi, FortranModuleMatchesTheHeader) {
#ifndef PBVR_FORTRAN_ABI
  GTEST_SKIP() << "no Fortran compiler was found when configuring";
#else
  const auto run = pbvr::test::run_command(PBVR_FORTRAN_ABI);
  ASSERT_EQ(run.status, 0) << run.err;
  std::map<std::string, long long> fortran;
  // "NAME VALUE" per line; a name may hold spaces ("offsetof(pbvr_mesh, shape)").
  std::istringstream in(run.out);
  for (std::string line; std::getline(in, line);) {
    const std::size_t space = line.find_last_of(' ');
    if (space == std::string::npos) continue;
    std::size_t end = space;
    while (end > 0 && line[end - 1] == ' ') --end;
    fortran[line.substr(line.find_first_not_of(' '), end - line.find_first_not_of(' '))] = std::stoll(line.substr(space + 1));
  }
  for (const auto& [key, c] : c_values()) {
    ASSERT_TRUE(fortran.count(key)) << key << " is missing from the Fortran module's report";
    EXPECT_EQ(fortran[key], c) << key;
  }
  EXPECT_EQ(fortran.size(), c_values().size());
#endif
}

}  // namespace
