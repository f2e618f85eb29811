#include "core/mesh/mesh.h"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace pbvr::core {

std::string_view association_name(Association association) {
  return association == Association::node ? "node" : "cell";
}

int MeshView::cell_nodes(std::int64_t cell, std::span<std::int64_t, kMaxCellNodes> ids) const {
  const int n = nodes_per_cell(cell_type(cell));
  const std::int64_t start = cell_offset(cell);
  connectivity.visit([&](auto span) {
    for (int k = 0; k < n; ++k) ids[k] = static_cast<std::int64_t>(span[start + k]);
  });
  return n;
}

PackedCells pack_cells(const MeshView& mesh) {
  PackedCells out;
  out.first.resize(mesh.cell_count);
  std::uint64_t total = 0;
  for (std::int64_t e = 0; e < mesh.cell_count; ++e) {
    out.first[e] = static_cast<std::uint32_t>(total);
    total += static_cast<std::uint64_t>(nodes_per_cell(mesh.cell_type(e)));
  }
  out.connectivity.resize(total);
  tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, mesh.cell_count, 4096), [&](const auto& range) {
    std::array<std::int64_t, kMaxCellNodes> ids{};
    for (std::int64_t e = range.begin(); e != range.end(); ++e) {
      const int n = mesh.cell_nodes(e, ids);
      for (int k = 0; k < n; ++k) out.connectivity[out.first[e] + k] = static_cast<std::uint32_t>(ids[k]);
    }
  });
  return out;
}

DataLoc MeshView::cell_loc(std::int64_t cell, std::string file) const {
  DataLoc loc;
  loc.file = std::move(file);
  loc.cell = cell;
  const auto vtk = shape ? vtk_id(*shape) : static_cast<int>(types.as_int(cell));
  if (auto type = cell_type_from_vtk(vtk)) loc.cell_type = std::string(cell_type_name(*type));
  else loc.cell_type = cat("VTK type ", vtk);
  if (!source_cells.empty()) loc.cell_type += cat(", file cell ", source_cells.as_int(cell));
  return loc;
}

const FieldView* MeshView::find_field(std::string_view name) const {
  for (const auto& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

void Mesh::add_cell(CellType type, std::span<const std::int64_t> nodes) {
  cell_types.push_back(type);
  connectivity.insert(connectivity.end(), nodes.begin(), nodes.end());
  offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
}

const Field* Mesh::find_field(std::string_view name) const {
  for (const auto& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

Field* Mesh::find_field(std::string_view name) {
  for (auto& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

MeshView Mesh::view() const {
  MeshView v;
  for (int c = 0; c < 3; ++c) v.coords[c] = points.component(c);
  v.node_count = node_count();
  v.cell_count = cell_count();
  v.types = {reinterpret_cast<const std::byte*>(cell_types.data()), ScalarType::uint8, cell_count(), 1};
  v.offsets = view_of(offsets);
  v.connectivity = view_of(connectivity);
  for (const auto& f : fields) {
    FieldView fv{f.name, f.association, {}};
    for (int c = 0; c < f.data.components; ++c) fv.components.push_back(f.data.component(c));
    v.fields.push_back(std::move(fv));
  }
  if (!ghost_cells.empty()) v.ghost_cells = view_of(ghost_cells);
  if (!source_cells.empty()) v.source_cells = view_of(source_cells);
  return v;
}

Mesh to_mesh(const MeshView& view) {
  Mesh m;
  const bool single = view.coords[0].type == ScalarType::float32 && view.coords[1].type == ScalarType::float32 &&
                      (view.coords[2].empty() || view.coords[2].type == ScalarType::float32);
  m.points = DataArray::make(single ? ScalarType::float32 : ScalarType::float64, 3, view.node_count);
  for (std::int64_t i = 0; i < view.node_count; ++i) {
    const glm::dvec3 p = view.point(i);
    for (int c = 0; c < 3; ++c) {
      if (single) m.points.data_as<float>()[3 * i + c] = static_cast<float>(p[c]);
      else m.points.data_as<double>()[3 * i + c] = p[c];
    }
  }
  m.cell_types.reserve(view.cell_count);
  std::array<std::int64_t, kMaxCellNodes> ids{};
  for (std::int64_t e = 0; e < view.cell_count; ++e) {
    const int n = view.cell_nodes(e, ids);
    m.add_cell(view.cell_type(e), std::span(ids.data(), n));
  }
  for (const auto& f : view.fields) {
    const ScalarType type = f.components.empty() ? ScalarType::float64 : f.components.front().type;
    Field out{f.name, f.association, DataArray::make(type, f.component_count(), f.tuples())};
    const std::size_t size = scalar_size(type);
    for (std::int64_t i = 0; i < f.tuples(); ++i) {
      for (int c = 0; c < f.component_count(); ++c) {
        const ArrayView& a = f.components[c];
        std::memcpy(out.data.bytes.data() + (i * f.component_count() + c) * size, a.data + i * a.byte_stride(), size);
      }
    }
    m.fields.push_back(std::move(out));
  }
  if (!view.ghost_cells.empty()) {
    for (std::int64_t e = 0; e < view.cell_count; ++e) m.ghost_cells.push_back(static_cast<std::uint8_t>(view.ghost_cells.as_int(e)));
  }
  if (!view.source_cells.empty()) {
    for (std::int64_t e = 0; e < view.cell_count; ++e) m.source_cells.push_back(view.source_cells.as_int(e));
  }
  return m;
}

std::string FieldSelector::to_string() const {
  if (component == kMagnitude) return name;
  return cat(name, ":", component);
}

Result<FieldSelector> parse_field_selector(std::string_view text) {
  if (text.empty()) return error(Code::invalid_argument, "empty field name");
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos) return FieldSelector{std::string(text), FieldSelector::kMagnitude};
  const std::string_view name = text.substr(0, colon);
  const std::string_view sel = text.substr(colon + 1);
  if (name.empty()) return error(Code::invalid_argument, cat("field selector '", text, "' has no field name"));
  if (sel == "mag" || sel == "magnitude") return FieldSelector{std::string(name), FieldSelector::kMagnitude};
  if (sel == "x" || sel == "X") return FieldSelector{std::string(name), 0};
  if (sel == "y" || sel == "Y") return FieldSelector{std::string(name), 1};
  if (sel == "z" || sel == "Z") return FieldSelector{std::string(name), 2};
  int component = -1;
  const auto [end, ec] = std::from_chars(sel.data(), sel.data() + sel.size(), component);
  if (ec != std::errc() || end != sel.data() + sel.size() || component < 0) {
    return error(Code::invalid_argument,
                 cat("field selector '", text, "': component '", sel, "' is not an index, x, y, z or mag"));
  }
  return FieldSelector{std::string(name), component};
}

double field_value(const FieldView& field, std::int64_t i, int c) {
  if (c != FieldSelector::kMagnitude) return field.components[c].as_double(i);
  if (field.components.size() == 1) return field.components[0].as_double(i);
  double sum = 0.0;
  for (const auto& comp : field.components) {
    const double v = comp.as_double(i);
    sum += v * v;
  }
  return std::sqrt(sum);
}

Result<ScalarField> select_scalar(const MeshView& mesh, const FieldSelector& selector) {
  const FieldView* field = mesh.find_field(selector.name);
  if (field == nullptr) {
    std::string names;
    for (const auto& f : mesh.fields) names += (names.empty() ? "" : ", ") + f.name;
    return error(Code::invalid_argument, DataLoc{.field = selector.name},
                 cat("no such field; the mesh has: ", names.empty() ? "(none)" : names));
  }
  if (selector.component >= field->component_count()) {
    return error(Code::invalid_argument, DataLoc{.field = selector.name},
                 cat("component ", selector.component, " requested, the field has ", field->component_count()));
  }
  ScalarField out;
  out.association = field->association;
  const std::int64_t n = field->tuples();
  out.values.resize(n);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::int64_t i = 0; i < n; ++i) {
    const double v = field_value(*field, i, selector.component);
    out.values[i] = v;
    if (!std::isfinite(v)) {
      ++out.nan_count;
      continue;
    }
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (lo <= hi) {
    out.min = lo;
    out.max = hi;
  }
  return out;
}

}  // namespace pbvr::core
