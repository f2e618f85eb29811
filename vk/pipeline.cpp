#include "vk/pipeline.h"

#include <utility>

#include "vk/status.h"

namespace pbvr::vk {

ComputePipeline::ComputePipeline(ComputePipeline&& other) noexcept { *this = std::move(other); }

ComputePipeline& ComputePipeline::operator=(ComputePipeline&& other) noexcept {
  if (this != &other) {
    release();
    device_ = std::exchange(other.device_, VK_NULL_HANDLE);
    set_layout_ = std::exchange(other.set_layout_, VK_NULL_HANDLE);
    layout_ = std::exchange(other.layout_, VK_NULL_HANDLE);
    pipeline_ = std::exchange(other.pipeline_, VK_NULL_HANDLE);
    buffer_count_ = other.buffer_count_;
    push_bytes_ = other.push_bytes_;
  }
  return *this;
}

ComputePipeline::~ComputePipeline() { release(); }

void ComputePipeline::release() {
  if (device_ == VK_NULL_HANDLE) return;
  if (pipeline_ != VK_NULL_HANDLE) vkDestroyPipeline(device_, pipeline_, nullptr);
  if (layout_ != VK_NULL_HANDLE) vkDestroyPipelineLayout(device_, layout_, nullptr);
  if (set_layout_ != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(device_, set_layout_, nullptr);
  device_ = VK_NULL_HANDLE;
}

core::Result<ComputePipeline> create_compute_pipeline(const Device& device, std::span<const std::uint32_t> spirv,
                                                      std::uint32_t buffer_count, std::uint32_t push_constant_bytes,
                                                      std::span<const SpecializationConstant> constants) {
  if (push_constant_bytes > device.caps.max_push_constants) {
    return core::error(core::Code::unsupported, core::cat("push constants of ", push_constant_bytes, " bytes > maxPushConstantsSize ",
                                                          device.caps.max_push_constants));
  }
  ComputePipeline p;
  p.device_ = device.device;
  p.buffer_count_ = buffer_count;
  p.push_bytes_ = push_constant_bytes;
  std::vector<VkDescriptorSetLayoutBinding> bindings(buffer_count);
  for (std::uint32_t b = 0; b < buffer_count; ++b) {
    bindings[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  }
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
  set_info.bindingCount = buffer_count;
  set_info.pBindings = bindings.data();
  PBVR_VK_TRY(vkCreateDescriptorSetLayout(device.device, &set_info, nullptr, &p.set_layout_));
  const VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_constant_bytes};
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &p.set_layout_;
  layout_info.pushConstantRangeCount = push_constant_bytes > 0 ? 1 : 0;
  layout_info.pPushConstantRanges = &range;
  PBVR_VK_TRY(vkCreatePipelineLayout(device.device, &layout_info, nullptr, &p.layout_));

  VkShaderModuleCreateInfo module_info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  module_info.codeSize = spirv.size_bytes();
  module_info.pCode = spirv.data();
  VkShaderModule module = VK_NULL_HANDLE;
  PBVR_VK_TRY(vkCreateShaderModule(device.device, &module_info, nullptr, &module));
  std::vector<VkSpecializationMapEntry> entries;
  std::vector<std::uint32_t> values;
  for (const auto& c : constants) {
    entries.push_back({c.id, static_cast<std::uint32_t>(values.size() * 4), 4});
    values.push_back(c.value);
  }
  const VkSpecializationInfo spec{static_cast<std::uint32_t>(entries.size()), entries.data(), values.size() * 4, values.data()};
  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module;
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = entries.empty() ? nullptr : &spec;
  info.layout = p.layout_;
  const VkResult created = vkCreateComputePipelines(device.device, VK_NULL_HANDLE, 1, &info, nullptr, &p.pipeline_);
  vkDestroyShaderModule(device.device, module, nullptr);
  PBVR_TRY(vk_status(created, "vkCreateComputePipelines"));
  return p;
}

void ComputePipeline::bind(const Device& device, VkCommandBuffer cmd, std::span<const Buffer* const> buffers,
                           const void* constants, std::uint32_t constants_size) const {
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  std::vector<VkDescriptorBufferInfo> infos(buffers.size());
  std::vector<VkWriteDescriptorSet> writes(buffers.size());
  for (std::size_t b = 0; b < buffers.size(); ++b) {
    infos[b] = {buffers[b]->handle, 0, VK_WHOLE_SIZE};
    writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[b].dstBinding = static_cast<std::uint32_t>(b);
    writes[b].descriptorCount = 1;
    writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[b].pBufferInfo = &infos[b];
  }
  device.push_descriptor_set(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_, 0, static_cast<std::uint32_t>(writes.size()), writes.data());
  if (constants_size > 0) vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, constants_size, constants);
}

void ComputePipeline::dispatch(const Device& device, VkCommandBuffer cmd, std::span<const Buffer* const> buffers,
                               const void* constants, std::uint32_t constants_size, std::uint32_t groups_x,
                               std::uint32_t groups_y) const {
  bind(device, cmd, buffers, constants, constants_size);
  if (groups_x > 0 && groups_y > 0) vkCmdDispatch(cmd, groups_x, groups_y, 1);
}

void ComputePipeline::dispatch_indirect(const Device& device, VkCommandBuffer cmd, std::span<const Buffer* const> buffers,
                                        const void* constants, std::uint32_t constants_size, const Buffer& args,
                                        VkDeviceSize offset) const {
  bind(device, cmd, buffers, constants, constants_size);
  vkCmdDispatchIndirect(cmd, args.handle, offset);
}

}  // namespace pbvr::vk
