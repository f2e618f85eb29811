/* pbvr in situ: the C ABI a solver calls to render its unstructured mesh every time step by
 * particle-based volume rendering. C99; no MPI or Vulkan include.
 *
 *   pbvr_options options = PBVR_OPTIONS_INIT;
 *   options.output_dir = "out/run1";
 *   pbvr_handle* pbvr = NULL;
 *   if (pbvr_initialize(&options, &pbvr) != PBVR_OK) fprintf(stderr, "%s\n", pbvr_last_error(pbvr));
 *   for (each step) {
 *     pbvr_mesh mesh = PBVR_MESH_INIT;  ... describe the solver's arrays (borrowed) ...
 *     pbvr_state state = PBVR_STATE_INIT; state.cycle = step; state.time = t;
 *     if (pbvr_execute(pbvr, &mesh, &state) != PBVR_OK) log(pbvr_last_error(pbvr));  // solver goes on
 *   }
 *   pbvr_finalize(pbvr);
 *
 * ABI rules (checked by tests/insitu/abi_test.cpp and pbvr.symbols.txt): enum values never
 * change, new ones are only appended; structs passed in start with struct_size (set it with the
 * PBVR_*_INIT macros), new fields are only appended, and the library reads only the bytes that
 * struct_size covers, so a solver built against an older header keeps working. A struct larger
 * than this library knows is accepted when the unknown bytes are zero (PBVR_UNSUPPORTED
 * otherwise). In every struct, 0 (or NULL) selects the documented default.
 *
 * Version 2 appended pbvr_options.use_communicator, .communicator, .node_tf_at_node and
 * .linear_colors (until 0.1.x the reserved field reserved2, 0) and pbvr_mesh.global_node_ids and
 * .global_cell_ids; a version-1 struct_size is accepted (those fields are then 0).
 *
 * Ownership: every pointer passed in (arrays, strings, structs) is borrowed and read only during
 * the call; nothing is kept after it returns. Strings returned stay valid until the next call on
 * the same handle.
 *
 * Threading: calls on one handle must not overlap (one solver thread drives it); different
 * handles are independent. The library runs one thread of its own per handle, the TF watcher
 * (see pbvr_options.steering_interval_s), which it starts in pbvr_initialize and joins in
 * pbvr_finalize, and which takes the handle's lock, so it never runs during another call.
 *
 * MPI: with pbvr_options.use_communicator set, the handle renders collectively over the solver's
 * communicator (pbvr duplicates it, so its messages never meet the solver's): each rank passes its
 * own piece of the mesh, the ranks composite each repetition by depth, and rank 0 alone writes the
 * images, the Cinema index and the log. pbvr_initialize, pbvr_execute, pbvr_steer and
 * pbvr_finalize are then collective: every rank of the communicator calls each of them, in the
 * same order (a rank with nothing to draw passes an empty mesh). A failure on one rank is agreed
 * on: every rank returns the same status, with "rank R: " and that rank's message, and the
 * failure count, max_failures and disabling stay the same on every rank. pbvr calls MPI only from
 * the thread that calls it (MPI_THREAD_FUNNELED or more is not needed beyond what the solver
 * uses); under a communicator there is no watcher thread: rank 0 alone checks the TF file, at
 * each pbvr_execute and pbvr_steer, and broadcasts a change. Without use_communicator nothing is
 * collective and each rank renders its own piece alone (give each its own output_dir).
 *
 * Failures: no call exits, aborts, throws or calls MPI_Abort. Each returns a status; the text of
 * the last failure is pbvr_last_error(). After pbvr_options.max_failures consecutive failed steps
 * rendering disables itself (one message in the log) and pbvr_execute returns PBVR_DISABLED at no
 * cost from then on. */
#ifndef PBVR_H
#define PBVR_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define PBVR_ABI_VERSION 2

/* Every call's result. */
typedef enum pbvr_status {
  PBVR_OK = 0,
  PBVR_INVALID_ARGUMENT = 1, /* bad options, mesh, field or state; the text names the data */
  PBVR_IO_ERROR = 2,         /* an output could not be written, or would replace an earlier run's */
  PBVR_UNSUPPORTED = 3,      /* a feature this build or device does not have */
  PBVR_OUT_OF_MEMORY = 4,    /* host or device memory ran out */
  PBVR_DEVICE_ERROR = 5,     /* Vulkan failed (no device, device lost, time-out) */
  PBVR_INTERNAL = 6,         /* a bug in pbvr: please report the text */
  PBVR_DISABLED = 7          /* rendering disabled itself after max_failures failures in a row */
} pbvr_status;

/* Element types of borrowed arrays. */
typedef enum pbvr_type {
  PBVR_TYPE_NONE = 0, /* no array */
  PBVR_FLOAT32 = 1,
  PBVR_FLOAT64 = 2,
  PBVR_INT32 = 3,
  PBVR_INT64 = 4,
  PBVR_UINT8 = 5
} pbvr_type;

/* Cell shapes: VTK cell type ids, nodes in VTK order. */
typedef enum pbvr_shape {
  PBVR_SHAPE_MIXED = 0, /* per-cell ids in pbvr_mesh.shapes */
  PBVR_SHAPE_LINE = 3,
  PBVR_SHAPE_TRIANGLE = 5,
  PBVR_SHAPE_QUAD = 9,
  PBVR_SHAPE_TET = 10,
  PBVR_SHAPE_HEX = 12,
  PBVR_SHAPE_WEDGE = 13,
  PBVR_SHAPE_PYRAMID = 14
} pbvr_shape;

/* Where a field lives (Conduit Mesh Blueprint names). */
typedef enum pbvr_association {
  PBVR_ASSOCIATION_VERTEX = 0,
  PBVR_ASSOCIATION_ELEMENT = 1
} pbvr_association;

/* The particle process (docs/method.md). */
typedef enum pbvr_mode {
  PBVR_MODE_NODE = 0, /* node particles: the preview; a TF change is a table upload */
  PBVR_MODE_CELL = 1  /* cell particles: the quality image; a TF change re-counts the cells */
} pbvr_mode;

/* How cell particles are placed in their cell (pbvr_options.sampler; docs/method.md §4). */
typedef enum pbvr_sampler {
  PBVR_SAMPLER_UNIFORM = 0,    /* uniform in the cell, the node-interpolated scalar at the point */
  PBVR_SAMPLER_METROPOLIS = 1, /* density following sigma(S(x)) within the cell */
  PBVR_SAMPLER_REJECTION = 2   /* the same density by rejection (a check of the Metropolis chain) */
} pbvr_sampler;

/* Image files per step, as bits of pbvr_options.outputs. */
typedef enum pbvr_output {
  PBVR_OUTPUT_PNG = 1, /* 8-bit sRGB */
  PBVR_OUTPUT_EXR = 2  /* linear float RGBA + Z */
} pbvr_output;

/* Which camera parameters pbvr_options sets, as bits of pbvr_options.camera_fields; the rest
 * come from the default camera (looking down -z, +y up, 30 degrees, fitting the bounds of the
 * first step), frozen after the first step so images do not jump. */
typedef enum pbvr_camera_field {
  PBVR_CAMERA_EYE = 1,
  PBVR_CAMERA_TARGET = 2,
  PBVR_CAMERA_UP = 4,
  PBVR_CAMERA_FOVY = 8,
  PBVR_CAMERA_ORTHO = 16 /* orthographic, ortho_height high; excludes PBVR_CAMERA_FOVY */
} pbvr_camera_field;

/* A borrowed array of `count` values of `type`, the first `offset` bytes after `data`, the next
 * `stride` bytes apart (0: packed). Interleaved x y z coordinates are three arrays on one
 * pointer with offsets 0, 8, 16 and stride 24 (float64). Frozen: this struct never grows. */
typedef struct pbvr_array {
  const void* data; /* NULL: absent (count must be 0) */
  int64_t count;
  int64_t offset; /* bytes */
  int64_t stride; /* bytes; 0: the size of type */
  int32_t type;   /* pbvr_type */
  int32_t reserved;
} pbvr_array;

#define PBVR_MAX_COMPONENTS 9

/* A node (vertex) or cell (element) field: one array per component, so split and interleaved
 * layouts are both zero-copy. */
typedef struct pbvr_field {
  uint32_t struct_size; /* PBVR_FIELD_INIT; every field of one mesh has the same */
  int32_t association;  /* pbvr_association */
  const char* name;
  int32_t component_count; /* 1 .. PBVR_MAX_COMPONENTS */
  int32_t reserved;
  pbvr_array components[PBVR_MAX_COMPONENTS]; /* float32 or float64 */
} pbvr_field;

/* An unstructured mesh, as the Conduit Mesh Blueprint's explicit coordset and unstructured
 * topology. */
typedef struct pbvr_mesh {
  uint32_t struct_size; /* PBVR_MESH_INIT */
  int32_t shape;        /* pbvr_shape: every cell's, or PBVR_SHAPE_MIXED */
  /* Same value as the previous step: same coordinates and cells, only fields changed; node
   * volumes and device buffers are kept (no pass over the cells). Change it whenever the
   * coordinates or the connectivity change. */
  int64_t topology_version;
  int64_t node_count;
  int64_t cell_count;
  pbvr_array coords[3];     /* x, y, z (float32 or float64, node_count each); z absent: z = 0 */
  pbvr_array connectivity;  /* int32 or int64 node ids per cell, VTK node order */
  pbvr_array shapes;        /* mixed: VTK type id per cell (uint8, int32 or int64) */
  /* mixed: where each cell starts in connectivity, cell_count (sizes from the shapes) or
   * cell_count + 1 entries (int32 or int64); optional for one shape */
  pbvr_array offsets;
  /* optional, vtkGhostType per cell (uint8): bit 0 = DUPLICATECELL, another rank's cell. Without
   * a communicator ghost cells are dropped; with one they complete the node volumes of this
   * rank's nodes and carry no cell particles. */
  pbvr_array ghost_cells;
  /* optional, with a communicator: the rank (in it) that draws each node's particle (int32).
   * Without it a node is drawn by the rank that has its lowest-global-id cell as its own (needs
   * global_cell_ids with ghost cells), or, with no ghost cells, by every rank that has it. */
  pbvr_array node_owner;
  const pbvr_field* fields; /* field_count fields */
  int32_t field_count;
  int32_t reserved;
  /* ABI version 2. Optional global ids (int32 or int64, 0 .. 2^32-1), the keys of the particles'
   * random streams: with both, and each node's cells all on the rank that draws it (a ghost
   * layer), N ranks render the image one rank renders, bit for bit, in any order of a rank's
   * cells. Without them the keys are this rank's indices: the image is then one of the same
   * distribution, but depends on the decomposition. */
  pbvr_array global_node_ids;
  pbvr_array global_cell_ids;
} pbvr_mesh;

/* One step of the solver. */
typedef struct pbvr_state {
  uint32_t struct_size; /* PBVR_STATE_INIT */
  int32_t communicator; /* reserved, not read: the communicator is pbvr_options.communicator */
  int64_t cycle;        /* step number: in file names ({cycle}) and the Cinema index */
  double time;          /* simulation time */
  double solver_step_s; /* wall seconds the solver spent on this step (the log's share); 0: unknown */
} pbvr_state;

/* How and what to render; 0/NULL everywhere gives the defaults. */
typedef struct pbvr_options {
  uint32_t struct_size; /* PBVR_OPTIONS_INIT */
  int32_t mode;         /* pbvr_mode */
  /* Required. Created if missing; holds pbvr.cdb/ (the Cinema database: data.csv and the images
   * in image/), pbvr_log.jsonl and, with save_data, pbvr.pvd and data/. */
  const char* output_dir;
  /* Image (and .vtu) file name without extension; must contain {cycle}. Placeholders: {cycle},
   * {cycle:06d} (printf-style width, zero padding), {time}, {time:.3f} ({time:.Ne}, {time:g}).
   * NULL: "pbvr_{cycle:06d}". */
  const char* file_template;
  const char* field; /* NAME, NAME:2, NAME:x|y|z, NAME:mag; NULL: the first vertex field */
  /* ParaView preset JSON file (FILE or FILE#Preset), watched for changes (steering), or a
   * built-in preset name (viridis, inferno, cool to warm, grayscale). NULL: viridis. */
  const char* tf;
  const char* device; /* Vulkan device index or name substring; NULL: $PBVR_DEVICE or the best */
  int32_t width, height;  /* image size in pixels; 0: 512 */
  int32_t repetitions;    /* R; 0: 16 */
  int32_t subpixel_level; /* L; 0: 1 */
  int32_t outputs;        /* pbvr_output bits; 0: PBVR_OUTPUT_PNG */
  int32_t save_data;      /* 1: also write each step as .vtu in the pbvr.pvd series */
  int32_t overwrite;      /* 1: replace the output of an earlier run in output_dir */
  int32_t max_failures;   /* consecutive failed steps before rendering disables itself; 0: 3 */
  uint32_t seed;          /* random seed: same seed and data, same image */
  int32_t camera_fields;  /* pbvr_camera_field bits: which of the camera values below are set */
  int32_t range_from_data; /* 1: fit the TF to the field's range at the first step */
  int32_t validation;      /* 1: Vulkan validation layer on (slow; messages go to the log) */
  double time_budget_s;    /* per step, for the particle projection; 0: none (all R repetitions) */
  double dt;               /* ray segment length of the TF opacity; 0: the first step's mean edge */
  /* range[0] < range[1]: the TF is rescaled onto it; else built-in presets are fitted to the
   * first step's field range and preset files keep their own values */
  double range[2];
  double eye[3], target[3], up[3];
  double fovy_degrees;
  double ortho_height;
  double background[3]; /* linear RGB behind the volume */
  /* How often the watcher thread checks the TF file between steps; 0: 1 s; < 0: no thread (the
   * file is then checked by pbvr_execute and pbvr_steer only). */
  double steering_interval_s;
  /* Cell particles (mode PBVR_MODE_CELL); the node mode refuses non-zero values. */
  int32_t sampler;           /* pbvr_sampler */
  int32_t reserved;
  double cell_radius;        /* particle radius in world units; 0: cell_radius_pixels */
  double cell_radius_pixels; /* radius in pixels at the camera's focal distance; 0: 1 */
  int64_t max_particles;     /* per repetition: above it the radius grows to keep sigma; 0: 16 per
                                sample of the image (more cannot show) */
  /* ABI version 2. 1: render collectively over `communicator` (see MPI above); 0 cannot mean
   * "no communicator" by itself, since 0 is MPI_COMM_WORLD's Fortran handle in OpenMPI. */
  int32_t use_communicator;
  int32_t communicator; /* MPI_Fint of the solver's communicator: MPI_Comm_c2f(comm) in C */
  /* ABI version 2. Node particles (and the steering preview): 1 reads the TF at each node's own
   * scalar; 0 at each particle's, interpolated in its cell where it lands (docs/method.md §3.2). */
  int32_t node_tf_at_node;
  /* ABI version 2 (was reserved, 0). 0: a preset's colours are composited as given, as ParaView
   * does, and PNG holds those values; 1: composited in linear light (decoded from sRGB), PNG
   * encoded back to sRGB (docs/method.md §1). */
  int32_t linear_colors;
} pbvr_options;

/* Initializers: struct_size set, everything else 0 (the defaults), without warnings under
 * -Wextra in C (designated) and C++ (a value-initialized copy). */
#ifdef __cplusplus
#define PBVR_INIT_STRUCT_(type) ([] { type s_{}; s_.struct_size = static_cast<uint32_t>(sizeof(type)); return s_; }())
#else
#define PBVR_INIT_STRUCT_(type) {.struct_size = (uint32_t)sizeof(type)}
#endif
#define PBVR_OPTIONS_INIT PBVR_INIT_STRUCT_(pbvr_options)
#define PBVR_MESH_INIT PBVR_INIT_STRUCT_(pbvr_mesh)
#define PBVR_FIELD_INIT PBVR_INIT_STRUCT_(pbvr_field)
#define PBVR_STATE_INIT PBVR_INIT_STRUCT_(pbvr_state)

typedef struct pbvr_handle pbvr_handle;

/* Checks the options, creates output_dir and the Vulkan device, loads the TF and starts the TF
 * watcher. Nothing is rendered until the first pbvr_execute.
 * *out receives a handle whenever memory allows, also on failure (as sqlite3_open does), so
 * that pbvr_last_error(*out) can say why; a failed handle answers every call with the same
 * status. Always pass it to pbvr_finalize.
 * Returns PBVR_OK; PBVR_INVALID_ARGUMENT (NULL options or out, struct_size too small, a value
 * out of range, an unknown template placeholder, an unreadable or invalid TF); PBVR_IO_ERROR
 * (output_dir cannot be created, or holds an earlier run's output and overwrite is 0);
 * PBVR_UNSUPPORTED (a struct with unknown non-zero fields);
 * PBVR_DEVICE_ERROR (no usable Vulkan device); PBVR_OUT_OF_MEMORY; PBVR_INTERNAL. */
/* Collective over options.communicator when use_communicator is 1 (it duplicates it). */
pbvr_status pbvr_initialize(const pbvr_options* options, pbvr_handle** out);

/* Renders one step: checks the mesh (a new topology_version: every cell; the same: only the
 * sizes), applies a changed TF file, renders, writes the images, the Cinema row, the log line
 * and, with save_data, the .vtu and the .pvd. The first successful step fixes the camera, dt and
 * the TF range. A failed step changes nothing of what later steps see.
 * Returns PBVR_OK; PBVR_INVALID_ARGUMENT (mesh or field problems, naming array, cell or node;
 * a topology_version kept while node_count or cell_count changed); PBVR_IO_ERROR (an output
 * file); PBVR_UNSUPPORTED; PBVR_OUT_OF_MEMORY; PBVR_DEVICE_ERROR (the device is then recreated
 * at the next step); PBVR_DISABLED; PBVR_INTERNAL. */
/* Collective under a communicator: each rank passes its piece (an empty one included). */
pbvr_status pbvr_execute(pbvr_handle* handle, const pbvr_mesh* mesh, const pbvr_state* state);

/* Checks the TF file now (the watcher thread does the same every steering_interval_s). When it
 * changed and parses, it is applied and the latest step is re-rendered with node particles (the
 * preview; also in mode PBVR_MODE_CELL, unless the field is a cell field) at
 * once and written as its own image (NAME_tfK, K = the TF's revision); when it is torn or invalid
 * the old TF is kept and the problem returned. No TF file (a preset) or no step yet: PBVR_OK.
 * Returns PBVR_OK; PBVR_INVALID_ARGUMENT (invalid TF file); PBVR_IO_ERROR; PBVR_OUT_OF_MEMORY;
 * PBVR_DEVICE_ERROR; PBVR_DISABLED; PBVR_INTERNAL. */
/* Collective under a communicator: rank 0 checks the file and broadcasts a change, and all ranks
 * re-render the latest step together. */
pbvr_status pbvr_steer(pbvr_handle* handle);

/* Stops the watcher, waits for the device, closes the log and frees the handle (NULL: nothing).
 * Outputs already written stay. Returns PBVR_OK, or PBVR_INTERNAL.
 * A handle given to pbvr_finalize, or not from pbvr_initialize, is refused by every call:
 * PBVR_INVALID_ARGUMENT (pbvr_finalize included), a fixed text from pbvr_last_error, the
 * library's own text from pbvr_about. It must not be finalized while another call on it runs. */
/* Collective under a communicator (it frees the duplicate). */
pbvr_status pbvr_finalize(pbvr_handle* handle);

/* The last failure's text on this handle, from any call or the watcher (a rejected TF file);
 * "" when there was none, a fixed text for NULL. */
/* Not collective. */
const char* pbvr_last_error(const pbvr_handle* handle);

/* Not collective. One JSON object: "version", "abi_version", "mpi" (whether the library was built
 * with MPI, so use_communicator works), "shader_build_id" and, for a handle, "device", "ranks"
 * (the communicator's size; 1 without one) and "stats" (steps, failures, mesh_setups, scalar_updates, renders, steering_renders,
 * tf_changes, validation_messages, disabled). NULL handle: the library alone (a static text). */
const char* pbvr_about(const pbvr_handle* handle);

#ifdef __cplusplus
}
#endif

#endif /* PBVR_H */
