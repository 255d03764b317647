#pragma once
// OpenCL platforms and devices, and which one baresa uses.
#include <CL/cl.h>
#include <string>
#include <vector>

namespace baresa::cl {

struct DeviceInfo {
  int index = -1;  // position in enumerate_devices(), across all platforms
  cl_platform_id platform = nullptr;
  cl_device_id id = nullptr;
  std::string platform_name;
  std::string name;
  std::string vendor;
  std::string version;         // CL_DEVICE_VERSION
  std::string driver_version;  // CL_DRIVER_VERSION
  cl_device_type type = 0;
  cl_uint compute_units = 0;
  cl_ulong global_memory = 0;
  cl_ulong local_memory = 0;
  size_t max_work_group_size = 0;
  bool fp64 = false;  // cl_khr_fp64 or a non-zero CL_DEVICE_DOUBLE_FP_CONFIG

  bool is_gpu() const { return (type & CL_DEVICE_TYPE_GPU) != 0; }
  bool is_cpu() const { return (type & CL_DEVICE_TYPE_CPU) != 0; }
  std::string type_name() const;  // "GPU", "CPU", "accelerator", ...
  std::string label() const;      // "<index>: <name> (<platform>)"
};

// All devices of all platforms. Throws DeviceError when there is no OpenCL platform or no
// device at all.
std::vector<DeviceInfo> enumerate_devices();

// The device chosen by `spec`: a decimal index into `devices`, or a case-insensitive substring
// of the device or platform name. An empty spec falls back to the BARESA_DEVICE environment
// variable, then to the first GPU, then to the first CPU, then to device 0. Throws
// UsageError (the caller's input: CLI exit 2) naming the spec when nothing matches.
const DeviceInfo& select_device(const std::vector<DeviceInfo>& devices, const std::string& spec);

}  // namespace baresa::cl
