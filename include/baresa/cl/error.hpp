#pragma once
// OpenCL status codes as exceptions.
#include <CL/cl.h>
#include <baresa/core/error.hpp>
#include <string>

namespace baresa::cl {

// "CL_INVALID_KERNEL_ARGS" for -52, "CL_UNKNOWN_ERROR(-9999)" for codes it does not know.
std::string error_name(cl_int status);

// Throws DeviceError("<call> failed: <CL name>[ (<what>)]") unless status == CL_SUCCESS.
void check(cl_int status, const char* call, const std::string& what = {});

}  // namespace baresa::cl
