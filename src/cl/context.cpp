#include <baresa/cl/context.hpp>
#include <cstdlib>
#include <cstring>
#include <iostream>

namespace baresa::cl {
namespace {

bool show_kernels() {
  const char* env = std::getenv("BARESA_SHOW_KERNELS");
  return env && *env && std::strcmp(env, "0") != 0;
}

std::string build_log(cl_program program, cl_device_id device) {
  size_t n = 0;
  if (clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n) != CL_SUCCESS)
    return {};
  std::string log(n, '\0');
  clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n' || log.back() == ' '))
    log.pop_back();
  return log;
}

}  // namespace

// --- Buffer ---------------------------------------------------------------------------------

Buffer::Buffer(Context& context, size_t bytes, cl_mem_flags flags)
    : context_(&context), bytes_(bytes) {
  cl_int status = CL_SUCCESS;
  // OpenCL rejects zero-sized buffers; keep one byte so empty inputs stay valid arguments.
  cl_mem mem = clCreateBuffer(context.context(), flags, bytes ? bytes : 1, nullptr, &status);
  check(status, "clCreateBuffer", std::to_string(bytes) + " bytes on " + context.device().name);
  mem_ = MemHandle(mem);
}

void Buffer::write(const void* data, size_t bytes, size_t offset) {
  if (bytes == 0) return;
  if (offset + bytes > bytes_) throw DeviceError("Buffer::write past the end of a buffer");
  check(clEnqueueWriteBuffer(context_->queue(), mem_.get(), CL_TRUE, offset, bytes, data, 0,
                             nullptr, nullptr),
        "clEnqueueWriteBuffer");
}

void Buffer::read(void* data, size_t bytes, size_t offset) const {
  if (bytes == 0) return;
  if (offset + bytes > bytes_) throw DeviceError("Buffer::read past the end of a buffer");
  check(clEnqueueReadBuffer(context_->queue(), mem_.get(), CL_TRUE, offset, bytes, data, 0,
                            nullptr, nullptr),
        "clEnqueueReadBuffer");
}

// --- Kernel / Program -----------------------------------------------------------------------

void Kernel::set_arg(cl_uint index, const Buffer& buffer) {
  cl_mem mem = buffer.get();
  check(clSetKernelArg(kernel_.get(), index, sizeof(cl_mem), &mem), "clSetKernelArg",
        name_ + " argument " + std::to_string(index));
}

Kernel Program::kernel(const std::string& name) const {
  cl_int status = CL_SUCCESS;
  cl_kernel k = clCreateKernel(program_.get(), name.c_str(), &status);
  check(status, "clCreateKernel", name + " in " + label_);
  return Kernel(k, name);
}

// --- Context --------------------------------------------------------------------------------

Context::Context(const DeviceInfo& device) : device_(device) {
  cl_int status = CL_SUCCESS;
  cl_context_properties props[] = {CL_CONTEXT_PLATFORM,
                                   reinterpret_cast<cl_context_properties>(device.platform), 0};
  cl_context ctx = clCreateContext(props, 1, &device.id, nullptr, nullptr, &status);
  check(status, "clCreateContext", device.name);
  context_ = ContextHandle(ctx);
  // clCreateCommandQueue is deprecated in OpenCL 2 but present everywhere (1.2 target).
  cl_command_queue q = clCreateCommandQueue(ctx, device.id, 0, &status);
  check(status, "clCreateCommandQueue", device.name);
  queue_ = QueueHandle(q);
}

Context& Context::get(const DeviceInfo& device) {
  static std::mutex registry_mutex;
  static std::map<cl_device_id, std::unique_ptr<Context>> registry;
  std::lock_guard<std::mutex> lock(registry_mutex);
  auto& slot = registry[device.id];
  if (!slot) slot = std::make_unique<Context>(device);
  return *slot;
}

Context& Context::get(const std::string& spec) {
  static const std::vector<DeviceInfo> devices = enumerate_devices();
  return get(select_device(devices, spec));
}

const Program& Context::program(const std::string& label, const std::string& source,
                                const std::string& options) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto key = std::make_pair(options, source);
  if (auto it = programs_.find(key); it != programs_.end()) return *it->second;

  cl_int status = CL_SUCCESS;
  const char* src = source.c_str();
  const size_t len = source.size();
  cl_program p = clCreateProgramWithSource(context_.get(), 1, &src, &len, &status);
  check(status, "clCreateProgramWithSource", label);
  ProgramHandle handle(p);
  status = clBuildProgram(p, 1, &device_.id, options.c_str(), nullptr, nullptr);
  const std::string log = build_log(p, device_.id);
  if (show_kernels()) {
    std::cerr << "=== baresa kernel " << label << " on " << device_.name << " options '"
              << options << "'\n"
              << source << "\n=== build log (" << error_name(status) << ")\n"
              << log << "\n=== end " << label << "\n";
  }
  if (status != CL_SUCCESS) {
    throw DeviceError("clBuildProgram failed: " + error_name(status) + " (" + label + " on " +
                          device_.name + "; build log in details, or set BARESA_SHOW_KERNELS=1)",
                      log);
  }
  auto program = std::make_unique<Program>(handle.release(), label);
  const Program& ref = *program;
  programs_.emplace(std::move(key), std::move(program));
  return ref;
}

const Program& Context::embedded_program(const std::string& name, const std::string& options) {
  const char* source = embedded_kernel_source(name);
  if (!source) throw DeviceError("no embedded kernel named '" + name + "'");
  return program(name + ".cl", source, options);
}

void Context::run(const Kernel& kernel, const std::vector<size_t>& global,
                  const std::vector<size_t>& local) {
  if (global.empty() || global.size() > 3)
    throw DeviceError("Context::run: 1 to 3 dimensions expected for " + kernel.name());
  for (size_t g : global)
    if (g == 0) return;  // nothing to do
  if (!local.empty() && local.size() != global.size())
    throw DeviceError("Context::run: local and global sizes differ in rank for " + kernel.name());
  check(clEnqueueNDRangeKernel(queue_.get(), kernel.get(), static_cast<cl_uint>(global.size()),
                               nullptr, global.data(), local.empty() ? nullptr : local.data(), 0,
                               nullptr, nullptr),
        "clEnqueueNDRangeKernel", kernel.name() + " on " + device_.name);
}

void Context::finish() { check(clFinish(queue_.get()), "clFinish", device_.name); }

}  // namespace baresa::cl
