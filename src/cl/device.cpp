#include <algorithm>
#include <baresa/cl/device.hpp>
#include <baresa/cl/error.hpp>
#include <cctype>
#include <cstdlib>

namespace baresa::cl {
namespace {

// A string query of clGetPlatformInfo or clGetDeviceInfo (`get`, named `call` in errors):
// its size first, then the text, without the trailing NULs and blanks drivers leave.
template <class Object, class Info, class Get>
std::string info_string(Get get, const char* call, Object object, Info what) {
  size_t n = 0;
  check(get(object, what, 0, nullptr, &n), call);
  std::string s(n, '\0');
  check(get(object, what, n, s.data(), nullptr), call);
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string platform_string(cl_platform_id p, cl_platform_info what) {
  return info_string(clGetPlatformInfo, "clGetPlatformInfo", p, what);
}

std::string device_string(cl_device_id d, cl_device_info what) {
  return info_string(clGetDeviceInfo, "clGetDeviceInfo", d, what);
}

template <class T>
T device_value(cl_device_id d, cl_device_info what) {
  T value{};
  check(clGetDeviceInfo(d, what, sizeof(T), &value, nullptr), "clGetDeviceInfo");
  return value;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::string DeviceInfo::type_name() const {
  if (type & CL_DEVICE_TYPE_GPU) return "GPU";
  if (type & CL_DEVICE_TYPE_CPU) return "CPU";
  if (type & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

std::string DeviceInfo::label() const {
  return std::to_string(index) + ": " + name + " (" + platform_name + ")";
}

std::vector<DeviceInfo> enumerate_devices() {
  cl_uint num_platforms = 0;
  cl_int status = clGetPlatformIDs(0, nullptr, &num_platforms);
  if (status == -1001 /* CL_PLATFORM_NOT_FOUND_KHR */ || (status == CL_SUCCESS && num_platforms == 0))
    throw DeviceError(
        "no OpenCL platform found (install an OpenCL driver, e.g. Debian's pocl-opencl-icd for "
        "CPUs)");
  check(status, "clGetPlatformIDs");
  std::vector<cl_platform_id> platforms(num_platforms);
  check(clGetPlatformIDs(num_platforms, platforms.data(), nullptr), "clGetPlatformIDs");

  std::vector<DeviceInfo> devices;
  for (cl_platform_id p : platforms) {
    cl_uint n = 0;
    status = clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &n);
    if (status == CL_DEVICE_NOT_FOUND || n == 0) continue;
    check(status, "clGetDeviceIDs");
    std::vector<cl_device_id> ids(n);
    check(clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, n, ids.data(), nullptr), "clGetDeviceIDs");
    const std::string pname = platform_string(p, CL_PLATFORM_NAME);
    for (cl_device_id id : ids) {
      DeviceInfo d;
      d.index = static_cast<int>(devices.size());
      d.platform = p;
      d.id = id;
      d.platform_name = pname;
      d.name = device_string(id, CL_DEVICE_NAME);
      d.vendor = device_string(id, CL_DEVICE_VENDOR);
      d.version = device_string(id, CL_DEVICE_VERSION);
      d.driver_version = device_string(id, CL_DRIVER_VERSION);
      d.type = device_value<cl_device_type>(id, CL_DEVICE_TYPE);
      d.compute_units = device_value<cl_uint>(id, CL_DEVICE_MAX_COMPUTE_UNITS);
      d.global_memory = device_value<cl_ulong>(id, CL_DEVICE_GLOBAL_MEM_SIZE);
      d.local_memory = device_value<cl_ulong>(id, CL_DEVICE_LOCAL_MEM_SIZE);
      d.max_work_group_size = device_value<size_t>(id, CL_DEVICE_MAX_WORK_GROUP_SIZE);
      const std::string ext = device_string(id, CL_DEVICE_EXTENSIONS);
      cl_device_fp_config fp = 0;
      clGetDeviceInfo(id, CL_DEVICE_DOUBLE_FP_CONFIG, sizeof(fp), &fp, nullptr);
      d.fp64 = ext.find("cl_khr_fp64") != std::string::npos || fp != 0;
      devices.push_back(std::move(d));
    }
  }
  if (devices.empty()) throw DeviceError("no OpenCL device found on any platform");
  return devices;
}

const DeviceInfo& select_device(const std::vector<DeviceInfo>& devices, const std::string& spec_in) {
  if (devices.empty()) throw DeviceError("no OpenCL device found on any platform");
  std::string spec = spec_in;
  std::string source = "device";  // the spec given (CLI --device, Python device=)
  if (spec.empty()) {
    if (const char* env = std::getenv("BARESA_DEVICE"); env && *env) {
      spec = env;
      source = "BARESA_DEVICE";
    }
  }
  if (spec.empty()) {
    for (const auto& d : devices)
      if (d.is_gpu()) return d;
    for (const auto& d : devices)
      if (d.is_cpu()) return d;
    return devices.front();
  }
  if (std::all_of(spec.begin(), spec.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    const long i = std::strtol(spec.c_str(), nullptr, 10);
    if (i >= 0 && i < static_cast<long>(devices.size())) return devices[static_cast<size_t>(i)];
    throw UsageError(source + " " + spec + ": no such device (there are " +
                      std::to_string(devices.size()) + "; see `baresa devices`)");
  }
  const std::string needle = lower(spec);
  for (const auto& d : devices)
    if (lower(d.name).find(needle) != std::string::npos) return d;
  for (const auto& d : devices)
    if (lower(d.platform_name).find(needle) != std::string::npos) return d;
  throw UsageError(source + " '" + spec + "' matches no OpenCL device (see `baresa devices`)");
}

}  // namespace baresa::cl
