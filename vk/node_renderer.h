// Process 1 on the device: the node-particle renderer. create() uploads the per-mesh data once;
// set_transfer_function() uploads only the TF table; render() runs the shared projection
// (vk/projector.h) with the node-particle splat.
#pragma once

#include <cstdint>
#include <memory>

#include "core/color/transfer_function.h"
#include "core/image/camera.h"
#include "core/image/image.h"
#include "core/particles/node_particles.h"
#include "vk/array.h"
#include "vk/projector.h"
namespace pbvr::vk {

class NodeRenderer {
 public:
  // Uploads the mesh data; `device` must outlive the renderer.
  static core::Result<std::unique_ptr<NodeRenderer>> create(Device& device, const core::NodeParticles& particles);

  // A new time step on the same mesh: only the node records (scalars) go to the device.
  core::Status update_nodes(const core::NodeParticles& particles);

  // The TF change: only the table goes to the device.
  core::Status set_transfer_function(const core::TransferTable& table) { return projector_->set_table(table); }

  core::Result<core::Image> render(const core::Camera& camera, const RenderOptions& options, RenderStats* stats = nullptr);

  std::uint64_t node_count() const { return node_count_; }
  // Bytes of device memory held: the mesh arrays and the projection's buffers.
  std::uint64_t device_bytes() const;
  // Bytes uploaded by the last set_transfer_function (what a TF change costs in transfers).
  std::uint64_t last_upload_bytes() const { return projector_->last_upload_bytes(); }

 private:
  NodeRenderer() = default;
  std::unique_ptr<Projector> projector_;
  ComputePipeline splat_;
  DeviceArray nodes_, corners_, cells_, connectivity_, gradients_, keys_, order_;
  ArrayTable arrays_;
  std::uint64_t node_count_ = 0;
  bool has_gradients_ = false;
};

// A storage buffer holding `data` (device-local, uploaded through staging where needed).
template <class T>
core::Result<Buffer> device_buffer(Device& device, const std::vector<T>& data) {
  PBVR_ASSIGN_OR_RETURN(Buffer b, create_buffer(device, data.size() * sizeof(T), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryUse::device));
  PBVR_TRY(upload(device, b, as_bytes(data)));
  return b;
}

}  // namespace pbvr::vk
