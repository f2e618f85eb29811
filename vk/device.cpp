#include "vk/device.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cstdlib>
#include <cstring>

#include "core/io/parse.h"
#include "vk/status.h"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

namespace pbvr::vk {

namespace {

using core::Code;
using core::cat;
using core::error;

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

// The driver's one-time initialisation, entered by instance creation and physical-device
// enumeration, keeps allocations for the life of the process: Mesa 22.3's CPU detection
// (util_cpu_detect, run once under pthread_once) reallocs one 128-byte affinity mask per L3 cache
// on AMD Zen and never frees it. The ICD is unloaded before LeakSanitizer looks, so no suppression
// can name its frames. In sanitizer builds, allocations made on this thread inside these calls are
// not reported; every other allocation still is (tests/sanitizer proves both).
#if defined(__SANITIZE_ADDRESS__)
using DriverInitAllocations = __lsan::ScopedDisabler;
#else
struct DriverInitAllocations {};
#endif

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int type_rank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

// A Vulkan two-call enumeration (the count, then the items), checked, and retried while the
// count grew in between (VK_INCOMPLETE).
template <typename T, typename Call>
core::Result<std::vector<T>> enumerate(const char* what, Call&& call) {
  while (true) {
    std::uint32_t count = 0;
    PBVR_TRY(vk_status(call(&count, static_cast<T*>(nullptr)), what));
    std::vector<T> items(count);
    const VkResult r = call(&count, items.data());
    if (r == VK_INCOMPLETE) continue;
    PBVR_TRY(vk_status(r, what));
    items.resize(count);
    return items;
  }
}

// An extension or layer that cannot be listed counts as absent.
bool has_extension(VkPhysicalDevice physical, const char* name) {
  const auto extensions = enumerate<VkExtensionProperties>("vkEnumerateDeviceExtensionProperties", [&](std::uint32_t* n, auto* p) {
    return vkEnumerateDeviceExtensionProperties(physical, nullptr, n, p);
  });
  return extensions.ok() && std::any_of(extensions->begin(), extensions->end(),
                                        [&](const auto& e) { return std::strcmp(e.extensionName, name) == 0; });
}

bool has_layer(const char* name) {
  const auto layers = enumerate<VkLayerProperties>("vkEnumerateInstanceLayerProperties",
                                                   [](std::uint32_t* n, auto* p) { return vkEnumerateInstanceLayerProperties(n, p); });
  return layers.ok() &&
         std::any_of(layers->begin(), layers->end(), [&](const auto& l) { return std::strcmp(l.layerName, name) == 0; });
}

std::int64_t compute_family(VkPhysicalDevice physical) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  for (std::uint32_t f = 0; f < count; ++f) {
    if (families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) return f;
  }
  return -1;
}

PhysicalDeviceInfo describe(VkPhysicalDevice physical, std::uint32_t index) {
  PhysicalDeviceInfo info;
  info.index = index;
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(physical, &props);
  info.name = props.deviceName;
  info.type = props.deviceType;
  info.api_version = props.apiVersion;
  VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
  if (VK_API_VERSION_MINOR(props.apiVersion) >= 2 || VK_API_VERSION_MAJOR(props.apiVersion) > 1) {
    vkGetPhysicalDeviceFeatures2(physical, &features);
  } else {
    info.missing.push_back("Vulkan 1.2");
  }
  if (!features.features.shaderInt64) info.missing.push_back("shaderInt64");
  if (!v12.shaderBufferInt64Atomics) info.missing.push_back("shaderBufferInt64Atomics");
  if (!v12.bufferDeviceAddress) info.missing.push_back("bufferDeviceAddress");
  if (!has_extension(physical, VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME)) info.missing.push_back(VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME);
  if (compute_family(physical) < 0) info.missing.push_back("a compute queue");
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &subgroup};
  vkGetPhysicalDeviceProperties2(physical, &props2);
  if (!(subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) || !(subgroup.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT)) {
    info.missing.push_back("subgroup arithmetic in compute shaders");
  }
  return info;
}

core::Result<VkInstance> create_instance(bool validation) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "pbvr";
  app.pEngineName = "pbvr";
  app.apiVersion = VK_API_VERSION_1_2;
  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  const char* layers[] = {kValidationLayer};
  const char* extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
  if (validation) {
    if (!has_layer(kValidationLayer)) {
      return error(Code::unsupported, cat("validation requested but ", kValidationLayer,
                                          " is not installed (Debian package vulkan-validationlayers)"));
    }
    info.enabledLayerCount = 1;
    info.ppEnabledLayerNames = layers;
    info.enabledExtensionCount = 1;
    info.ppEnabledExtensionNames = extensions;
  }
  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = VK_SUCCESS;
  {
    [[maybe_unused]] const DriverInitAllocations driver_init;
    r = vkCreateInstance(&info, nullptr, &instance);
  }
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER) {
    return error(Code::device_error, "no Vulkan driver found (install mesa-vulkan-drivers for the software device lavapipe)");
  }
  PBVR_TRY(vk_status(r, "vkCreateInstance"));
  return instance;
}

core::Result<std::vector<VkPhysicalDevice>> physical_devices(VkInstance instance) {
  [[maybe_unused]] const DriverInitAllocations driver_init;
  return enumerate<VkPhysicalDevice>("vkEnumeratePhysicalDevices",
                                     [&](std::uint32_t* n, auto* p) { return vkEnumeratePhysicalDevices(instance, n, p); });
}

std::string listing(const std::vector<PhysicalDeviceInfo>& devices) {
  std::string s;
  for (const auto& d : devices) {
    s += cat(s.empty() ? "" : "; ", d.index, ": ", d.name, " (", d.type_name(), d.usable() ? "" : ", lacks ", "");
    for (std::size_t k = 0; k < d.missing.size(); ++k) s += cat(k ? ", " : "", d.missing[k]);
    s += ")";
  }
  return s.empty() ? "(none)" : s;
}

}  // namespace

std::string PhysicalDeviceInfo::type_name() const {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

Device::~Device() {
  if (device != VK_NULL_HANDLE) {
    vkDeviceWaitIdle(device);
    if (command_pool != VK_NULL_HANDLE) vkDestroyCommandPool(device, command_pool, nullptr);
    vkDestroyDevice(device, nullptr);
  }
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy != nullptr) destroy(instance, messenger_, nullptr);
  }
  if (instance != VK_NULL_HANDLE) vkDestroyInstance(instance, nullptr);
}

VkBool32 Device::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
                            const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) return VK_FALSE;
  auto* self = static_cast<Device*>(user);
  self->validation_count_.fetch_add(1);
  const std::lock_guard lock(self->log_mutex_);
  if (self->log_.size() < 64) self->log_.emplace_back(data->pMessage != nullptr ? data->pMessage : "(no message)");
  return VK_FALSE;
}

std::vector<std::string> Device::validation_log() const {
  const std::lock_guard lock(log_mutex_);
  return log_;
}

core::Result<std::uint32_t> Device::memory_type(std::uint32_t bits, VkMemoryPropertyFlags required,
                                                VkMemoryPropertyFlags preferred) const {
  VkPhysicalDeviceMemoryProperties props{};
  vkGetPhysicalDeviceMemoryProperties(physical, &props);
  std::int64_t fallback = -1;
  for (std::uint32_t t = 0; t < props.memoryTypeCount; ++t) {
    if (!(bits & (1u << t))) continue;
    const VkMemoryPropertyFlags flags = props.memoryTypes[t].propertyFlags;
    if ((flags & required) != required) continue;
    if ((flags & preferred) == preferred) return t;
    if (fallback < 0) fallback = t;
  }
  if (fallback >= 0) return static_cast<std::uint32_t>(fallback);
  return error(Code::unsupported, cat("no memory type with properties 0x", std::hex, required, " on ", info.name));
}

core::Result<std::vector<PhysicalDeviceInfo>> enumerate_devices() {
  PBVR_ASSIGN_OR_RETURN(VkInstance instance, create_instance(false));
  const auto devices = physical_devices(instance);
  std::vector<PhysicalDeviceInfo> out;
  if (devices.ok()) {
    for (std::uint32_t i = 0; i < devices->size(); ++i) out.push_back(describe((*devices)[i], i));
  }
  vkDestroyInstance(instance, nullptr);
  if (!devices.ok()) return devices.status();
  return out;
}

core::Result<std::uint32_t> choose_device(const std::vector<PhysicalDeviceInfo>& devices, const std::string& request) {
  std::string selector = request;
  const char* env = std::getenv("PBVR_DEVICE");
  if (selector.empty() && env != nullptr) selector = env;
  if (!selector.empty()) {
    // All digits: an index (one too large for any device matches none; no exception leaves here).
    std::int64_t index = -1;
    if (std::all_of(selector.begin(), selector.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
      std::uint64_t value = 0;
      index = core::io::parse_number(selector, value) && value < std::uint64_t{1} << 32 ? static_cast<std::int64_t>(value)
                                                                                       : std::int64_t{1} << 32;
    }
    for (const auto& d : devices) {
      const bool match = index >= 0 ? d.index == index : lower(d.name).find(lower(selector)) != std::string::npos;
      if (!match) continue;
      if (!d.usable()) return error(Code::unsupported, cat("device '", selector, "' selects ", d.name, ", which lacks what pbvr needs; devices: ", listing(devices)));
      return d.index;
    }
    return error(Code::invalid_argument, cat("no Vulkan device matches '", selector, "'; devices: ", listing(devices)));
  }
  const PhysicalDeviceInfo* best = nullptr;
  for (const auto& d : devices) {
    if (d.usable() && (best == nullptr || type_rank(d.type) < type_rank(best->type))) best = &d;
  }
  if (best == nullptr) return error(Code::unsupported, cat("no usable Vulkan device; devices: ", listing(devices)));
  return best->index;
}

core::Result<std::unique_ptr<Device>> create_device(const DeviceRequest& request) {
  auto dev = std::make_unique<Device>();
  PBVR_ASSIGN_OR_RETURN(dev->instance, create_instance(request.validation));
  if (request.validation) {
    VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
    info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    info.pfnUserCallback = &Device::on_message;
    info.pUserData = dev.get();
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(vkGetInstanceProcAddr(dev->instance, "vkCreateDebugUtilsMessengerEXT"));
    if (create == nullptr) return error(Code::unsupported, "VK_EXT_debug_utils is not available for validation messages");
    PBVR_VK_TRY(create(dev->instance, &info, nullptr, &dev->messenger_));
  }
  PBVR_ASSIGN_OR_RETURN(const auto physicals, physical_devices(dev->instance));
  std::vector<PhysicalDeviceInfo> infos;
  for (std::uint32_t i = 0; i < physicals.size(); ++i) infos.push_back(describe(physicals[i], i));
  PBVR_ASSIGN_OR_RETURN(const std::uint32_t chosen, choose_device(infos, request.selector));
  dev->physical = physicals[chosen];
  dev->info = infos[chosen];
  dev->queue_family = static_cast<std::uint32_t>(compute_family(dev->physical));

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue.queueFamilyIndex = dev->queue_family;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  v12.shaderBufferInt64Atomics = VK_TRUE;
  v12.bufferDeviceAddress = VK_TRUE;
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
  features.features.shaderInt64 = VK_TRUE;
  // Free to enable where offered; a point-rasterising pass needs it for points wider than 1.
  VkPhysicalDeviceFeatures offered{};
  vkGetPhysicalDeviceFeatures(dev->physical, &offered);
  features.features.largePoints = offered.largePoints;
  dev->caps.large_points = offered.largePoints == VK_TRUE;
  const char* extensions[] = {VK_KHR_PUSH_DESCRIPTOR_EXTENSION_NAME};
  VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
  info.queueCreateInfoCount = 1;
  info.pQueueCreateInfos = &queue;
  info.enabledExtensionCount = 1;
  info.ppEnabledExtensionNames = extensions;
  PBVR_VK_TRY(vkCreateDevice(dev->physical, &info, nullptr, &dev->device));
  vkGetDeviceQueue(dev->device, dev->queue_family, 0, &dev->queue);
  dev->push_descriptor_set = reinterpret_cast<PFN_vkCmdPushDescriptorSetKHR>(vkGetDeviceProcAddr(dev->device, "vkCmdPushDescriptorSetKHR"));
  if (dev->push_descriptor_set == nullptr) return error(Code::unsupported, "vkCmdPushDescriptorSetKHR is not available");

  VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool.queueFamilyIndex = dev->queue_family;
  PBVR_VK_TRY(vkCreateCommandPool(dev->device, &pool, nullptr, &dev->command_pool));

  VkPhysicalDeviceMaintenance4Properties maintenance4{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_4_PROPERTIES};
  VkPhysicalDeviceMaintenance3Properties maintenance3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  const bool has_maintenance4 = VK_API_VERSION_MINOR(dev->info.api_version) >= 3 || VK_API_VERSION_MAJOR(dev->info.api_version) > 1;
  if (has_maintenance4) maintenance3.pNext = &maintenance4;
  VkPhysicalDeviceProperties2 props2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &maintenance3};
  vkGetPhysicalDeviceProperties2(dev->physical, &props2);
  const VkPhysicalDeviceProperties& props = props2.properties;
  dev->caps.max_storage_buffer_range = props.limits.maxStorageBufferRange;
  dev->caps.pass_sample_bytes = std::min<std::uint64_t>(std::uint64_t{64} << 20, props.limits.maxStorageBufferRange);
  // Vulkan guarantees 2^30 for both limits (maxBufferSize since 1.3; before, 2^30 is safe).
  const std::uint64_t segment_most = std::min<std::uint64_t>(
      {maintenance3.maxMemoryAllocationSize, has_maintenance4 ? maintenance4.maxBufferSize : std::uint64_t{1} << 30,
       std::uint64_t{1} << 31});
  dev->caps.segment_log2 = static_cast<std::uint32_t>(std::max(static_cast<int>(std::bit_width(segment_most)) - 1, 30));
  for (int a = 0; a < 3; ++a) dev->caps.max_workgroup_count[a] = props.limits.maxComputeWorkGroupCount[a];
  dev->caps.max_push_constants = props.limits.maxPushConstantsSize;
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(dev->physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(dev->physical, &count, families.data());
  if (props.limits.timestampComputeAndGraphics && families[dev->queue_family].timestampValidBits > 0) {
    dev->caps.timestamp_period_ns = props.limits.timestampPeriod;
  }
  return dev;
}

}  // namespace pbvr::vk
