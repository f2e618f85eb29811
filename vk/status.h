// VkResult -> Status, with the call and our source line.
#pragma once

#include <source_location>
#include <string_view>

#include <vulkan/vulkan.h>

#include "core/status.h"

namespace pbvr::vk {

std::string_view result_name(VkResult result);

// ok for VK_SUCCESS (and other non-negative results); device_error naming the call, the result
// and where we made it otherwise (out_of_memory for the two out-of-memory results).
core::Status vk_status(VkResult result, std::string_view call,
                       std::source_location where = std::source_location::current());

}  // namespace pbvr::vk

// Returns the Status of a failing Vulkan call from the enclosing function.
#define PBVR_VK_TRY(call_expr) PBVR_TRY(::pbvr::vk::vk_status((call_expr), #call_expr))
