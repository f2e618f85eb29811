// pbvr_heat_mfem: MFEM's example 16 (nonlinear heat conduction) rendered every step in situ
// through pbvr. The solver is MFEM's; pbvr sees MFEM's own arrays through the C ABI's wrapper
// (pbvr.hpp), as a solver built on MFEM would couple it.
//
//   pbvr_heat_mfem [--mesh FILE | --cells N] [--refine N] [--out DIR] [--steps N] [--size WxH]
//                  [--repetitions R] [--save-data] [--force]
//
// The problem is ex16's: du/dt = div((kappa + alpha u) grad u) with ex16's constants, natural
// (zero-flux) boundaries, u = 2 inside the ball |x| < 0.5 and 1 outside, SDIRK33 in time with the
// conductivity frozen over each ODE step. The mesh is an MFEM mesh file refined --refine times
// (default: fichera-mixed-16.mesh from MFEM's data, hexahedra, prisms, pyramids and tetrahedra,
// refined 3 times: the mesh of the saved fichera16 series), or with --cells an N^3 hexahedral box
// (not refined unless --refine says). The space is order-1 H1, so the solution vector is the
// temperature at the mesh's vertices and goes to pbvr as it is. Each pbvr step is `kSubsteps` ODE
// steps; the mesh never changes, so every step after the first is fields-only (one mesh set-up in
// pbvr's log).
//
// The exit status is 1 when any pbvr call failed (the run goes on) or MFEM failed.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "mfem.hpp"
#include "pbvr.hpp"

namespace {

// ex16's defaults: dt, the conductivity kappa + alpha u, and vis_steps (ODE steps per output).
constexpr double kDt = 1e-2;
constexpr double kKappa = 0.5;
constexpr double kAlpha = 1e-2;
constexpr int kSubsteps = 5;

struct Args {
  std::string mesh = PBVR_MFEM_DEFAULT_MESH;  // "" when MFEM has no data folder: --cells
  int cells = 0;
  // < 0: 3 for a mesh file (fichera-mixed-16.mesh: the 10,856 cells of the saved series), 0 for --cells
  int refine = -1;
  std::string out = "out/heat_mfem";
  int steps = 10;  // ex16's t_final = 0.5; by then the ball has spread to a nearly uniform field
  int width = 256, height = 256;
  int repetitions = 16;
  bool save_data = false;
  bool force = false;
};

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : nullptr;
    auto number = [&](int& out) {
      if (value == nullptr) return false;
      out = std::atoi(value);
      ++i;
      return true;
    };
    bool ok = true;
    if (flag == "--mesh" && value != nullptr) {
      a.mesh = argv[++i];
      a.cells = 0;
    } else if (flag == "--cells") ok = number(a.cells) && a.cells >= 1 && a.cells <= 128;
    else if (flag == "--refine") ok = number(a.refine) && a.refine >= 0 && a.refine <= 5;
    else if (flag == "--out" && value != nullptr) a.out = argv[++i];
    else if (flag == "--steps") ok = number(a.steps) && a.steps > 0;
    else if (flag == "--repetitions") ok = number(a.repetitions) && a.repetitions > 0;
    else if (flag == "--size" && value != nullptr) ok = std::sscanf(argv[++i], "%dx%d", &a.width, &a.height) == 2;
    else if (flag == "--save-data") a.save_data = true;
    else if (flag == "--force") a.force = true;
    else ok = false;
    if (!ok) {
      std::cerr << "pbvr_heat_mfem: bad argument '" << flag << "'\n"
                << "usage: pbvr_heat_mfem [--mesh FILE | --cells N] [--refine N] [--out DIR] [--steps N] "
                   "[--size WxH] [--repetitions R] [--save-data] [--force]\n";
      return false;
    }
  }
  if (a.mesh.empty() && a.cells == 0) a.cells = 8;
  return true;
}

// ex16's ConductionOperator: M du/dt = -K(u) u, M the mass matrix and K(u) the stiffness matrix of
// the conductivity kappa + alpha u. The ODE solver asks for du/dt (Mult) or, in its implicit
// stages, for k solving M k = -K (u + gamma k), linearized as (M + gamma K) k = -K u.
class Conduction : public mfem::TimeDependentOperator {
 public:
  Conduction(mfem::FiniteElementSpace& space, const mfem::Vector& u)
      : TimeDependentOperator(space.GetTrueVSize(), 0.0),
        space_(space),
        mass_form_(&space),
        conductivity_(&space),
        conductivity_coefficient_(&conductivity_),
        z_(height) {
    mass_form_.AddDomainIntegrator(new mfem::MassIntegrator);
    mass_form_.Assemble();
    mass_form_.FormSystemMatrix(no_essential_dofs_, mass_);
    configure(mass_solver_, mass_smoother_, 30);
    mass_solver_.SetOperator(mass_);
    configure(implicit_solver_, implicit_smoother_, 100);
    set_conductivity(u);
  }

  void Mult(const mfem::Vector& u, mfem::Vector& du_dt) const override {
    stiffness_.Mult(u, z_);
    z_.Neg();
    mass_solver_.Mult(z_, du_dt);
  }

  void ImplicitSolve(const mfem::real_t gamma, const mfem::Vector& u, mfem::Vector& k) override {
    // SDIRK33's stages share one gamma: M + gamma K is built once per conductivity.
    if (!implicit_ || gamma != implicit_gamma_) {
      implicit_.reset(mfem::Add(1.0, mass_, gamma, stiffness_));
      implicit_gamma_ = gamma;
      implicit_solver_.SetOperator(*implicit_);
    }
    stiffness_.Mult(u, z_);
    z_.Neg();
    implicit_solver_.Mult(z_, k);
  }

  // K for the conductivity of the current u (after every ODE step, as ex16 does).
  void set_conductivity(const mfem::Vector& u) {
    conductivity_.SetFromTrueDofs(u);
    for (int i = 0; i < conductivity_.Size(); ++i) conductivity_(i) = kKappa + kAlpha * conductivity_(i);
    stiffness_form_ = std::make_unique<mfem::BilinearForm>(&space_);
    stiffness_form_->AddDomainIntegrator(new mfem::DiffusionIntegrator(conductivity_coefficient_));
    stiffness_form_->Assemble();
    stiffness_form_->FormSystemMatrix(no_essential_dofs_, stiffness_);
    implicit_.reset();
  }

 private:
  static void configure(mfem::CGSolver& solver, mfem::DSmoother& smoother, int max_iterations) {
    solver.iterative_mode = false;
    solver.SetRelTol(1e-8);
    solver.SetAbsTol(0.0);
    solver.SetMaxIter(max_iterations);
    solver.SetPrintLevel(0);
    solver.SetPreconditioner(smoother);
  }

  mfem::FiniteElementSpace& space_;
  mfem::Array<int> no_essential_dofs_;  // natural boundaries everywhere
  // The forms own the matrices; mass_ and stiffness_ are views of them (FormSystemMatrix).
  mfem::BilinearForm mass_form_;
  std::unique_ptr<mfem::BilinearForm> stiffness_form_;
  mfem::GridFunction conductivity_;  // kappa + alpha u at the dofs
  mfem::GridFunctionCoefficient conductivity_coefficient_;
  mfem::SparseMatrix mass_, stiffness_;
  std::unique_ptr<mfem::SparseMatrix> implicit_;
  mfem::real_t implicit_gamma_ = 0.0;
  mfem::DSmoother mass_smoother_, implicit_smoother_;
  mutable mfem::CGSolver mass_solver_;
  mfem::CGSolver implicit_solver_;
  mutable mfem::Vector z_;
};

// MFEM keeps each element's vertex ids in the element; pbvr takes one connectivity array, so the
// cells are copied once (the mesh never changes), as VTK shape ids and VTK node order: MFEM's
// prisms list each triangle the other way round (VTKGeometry::VertexPermutation says so).
struct VtkCells {
  std::vector<std::uint8_t> shapes;
  std::vector<std::int32_t> offsets{0};
  std::vector<std::int32_t> connectivity;
};

VtkCells vtk_cells(const mfem::Mesh& mesh) {
  VtkCells cells;
  mfem::Array<int> vertices;
  for (int e = 0; e < mesh.GetNE(); ++e) {
    const mfem::Geometry::Type geometry = mesh.GetElementGeometry(e);
    const int* permutation = mfem::VTKGeometry::VertexPermutation[geometry];
    mesh.GetElementVertices(e, vertices);
    for (int k = 0; k < vertices.Size(); ++k) cells.connectivity.push_back(vertices[permutation ? permutation[k] : k]);
    cells.shapes.push_back(static_cast<std::uint8_t>(mfem::VTKGeometry::Map[geometry]));
    cells.offsets.push_back(static_cast<std::int32_t>(cells.connectivity.size()));
  }
  return cells;
}

mfem::Mesh make_mesh(const Args& args) {
  mfem::Mesh mesh = args.cells > 0
                        ? mfem::Mesh::MakeCartesian3D(args.cells, args.cells, args.cells, mfem::Element::HEXAHEDRON)
                        : mfem::Mesh(args.mesh.c_str(), 1, 1);
  const int levels = args.refine >= 0 ? args.refine : args.cells > 0 ? 0 : 3;
  for (int level = 0; level < levels; ++level) mesh.UniformRefinement();
  return mesh;
}

// pbvr gets the vertices as the cells' corners and u as their values: straight-sided,
// conforming, 3D meshes only. Returns why not, or nullptr.
const char* unsupported(const mfem::Mesh& mesh) {
  if (mesh.Dimension() != 3) return "the mesh is not 3D";
  if (mesh.GetNodes() != nullptr) return "curved (high-order or NURBS) meshes are not supported here";
  if (mesh.Nonconforming()) return "nonconforming meshes are not supported here";
  return nullptr;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse(argc, argv, args)) return 2;
  // MFEM reports its errors as mfem::ErrorException (the wheel is built with MFEM_USE_EXCEPTIONS);
  // pbvr never throws.
  try {
    mfem::Mesh mesh = make_mesh(args);
    if (const char* why = unsupported(mesh)) {
      std::cerr << "pbvr_heat_mfem: " << why << "\n";
      return 1;
    }
    const mfem::H1_FECollection collection(1, mesh.Dimension());
    mfem::FiniteElementSpace space(&mesh, &collection);
    mfem::GridFunction u_gf(&space);
    mfem::FunctionCoefficient initial([](const mfem::Vector& x) { return x.Norml2() < 0.5 ? 2.0 : 1.0; });
    u_gf.ProjectCoefficient(initial);
    // Conforming order-1 H1: true dofs = dofs = vertices, in the mesh's vertex order.
    mfem::Vector& u = u_gf;
    Conduction conduction(space, u);
    mfem::SDIRK33Solver ode;
    ode.Init(conduction);

    mfem::Vector low, high;
    mesh.GetBoundingBox(low, high);
    pbvr_options options = PBVR_OPTIONS_INIT;
    options.output_dir = args.out.c_str();
    options.field = "T";
    options.tf = "inferno";
    options.range[0] = 1.0;  // u's initial values; it then stays about within them
    options.range[1] = 2.0;
    options.width = args.width;
    options.height = args.height;
    options.repetitions = args.repetitions;
    options.save_data = args.save_data ? 1 : 0;
    options.overwrite = args.force ? 1 : 0;
    // From the box's (+x, +y, +z) side; for fichera the view of the saved series' renders.
    options.camera_fields = PBVR_CAMERA_EYE | PBVR_CAMERA_TARGET;
    const double view[3] = {1.5, 1.25, 2.0};
    for (int c = 0; c < 3; ++c) {
      options.target[c] = 0.5 * (low(c) + high(c));
      options.eye[c] = options.target[c] + view[c] * (high(c) - low(c));
    }
    pbvr::Adaptor adaptor(options);
    if (adaptor.status() != PBVR_OK) {
      // The solver would run on without pictures; this example has nothing else to show.
      std::cerr << "pbvr_heat_mfem: pbvr_initialize: " << adaptor.last_error() << "\n";
      return 1;
    }

    // Zero-copy: MFEM's vertices are {x, y, z} records back to back, and u is the vertex values.
    static_assert(sizeof(mfem::Vertex) == 3 * sizeof(mfem::real_t), "mfem::Vertex is not three coordinates");
    const VtkCells cells = vtk_cells(mesh);
    pbvr::Mesh view_of_mesh;
    view_of_mesh.interleaved_coords(mesh.GetVertex(0), mesh.GetNV())
        .mixed_cells(cells.shapes.data(), cells.offsets.data(), cells.connectivity.data(), mesh.GetNE())
        .node_field("T", u.GetData())
        .topology_version(1);

    int failures = 0;
    mfem::real_t t = 0.0;
    for (int step = 0; step < args.steps; ++step) {
      const auto started = std::chrono::steady_clock::now();
      for (int s = 0; s < kSubsteps; ++s) {
        mfem::real_t dt = kDt;
        ode.Step(u, t, dt);
        conduction.set_conductivity(u);
      }
      const double solver_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      // The ODE solver updates u in place: the field still points at this step's values.
      if (adaptor.execute(view_of_mesh, step, t, solver_s) != PBVR_OK) {
        ++failures;
        std::cerr << "pbvr_heat_mfem: step " << step << ": " << adaptor.last_error() << "\n";
      }
    }
    std::cout << "pbvr_heat_mfem: " << args.steps << " steps, t = " << t << ", " << mesh.GetNE() << " cells, "
              << mesh.GetNV() << " vertices, T in [" << u.Min() << ", " << u.Max() << "]; pbvr: " << adaptor.about()
              << "\noutput in " << args.out << "/pbvr.cdb (images, data.csv) and " << args.out << "/pbvr_log.jsonl\n";
    return failures == 0 ? 0 : 1;
  } catch (const mfem::ErrorException&) {
    // MFEM has printed the message already (mfem_error writes it before throwing).
    std::cerr << "pbvr_heat_mfem: stopped by the MFEM error above\n";
    return 1;
  }
}
