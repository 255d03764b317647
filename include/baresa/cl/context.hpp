#pragma once
// One OpenCL context and in-order queue on one device, with its program cache, buffers and
// kernels. Contexts are shared per process and device (Context::get), so every program is
// built once per process per (device, options, source).
#include <CL/cl.h>
#include <baresa/cl/device.hpp>
#include <baresa/cl/error.hpp>
#include <baresa/cl/handle.hpp>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace baresa::cl {

class Context;

// Device memory. Sizes are in bytes.
class Buffer {
 public:
  Buffer() = default;
  Buffer(Context& context, size_t bytes, cl_mem_flags flags = CL_MEM_READ_WRITE);
  size_t bytes() const { return bytes_; }
  cl_mem get() const { return mem_.get(); }

  void write(const void* data, size_t bytes, size_t offset = 0);
  void read(void* data, size_t bytes, size_t offset = 0) const;
  template <class T>
  void write(const std::vector<T>& v) { write(v.data(), v.size() * sizeof(T)); }
  template <class T>
  void read(std::vector<T>& v) const { read(v.data(), v.size() * sizeof(T)); }

 private:
  Context* context_ = nullptr;
  MemHandle mem_;
  size_t bytes_ = 0;
};

class Kernel {
 public:
  Kernel(cl_kernel kernel, std::string name) : kernel_(kernel), name_(std::move(name)) {}
  const std::string& name() const { return name_; }
  cl_kernel get() const { return kernel_.get(); }

  void set_arg(cl_uint index, const Buffer& buffer);
  template <class T>
  void set_arg(cl_uint index, const T& value) {
    check(clSetKernelArg(kernel_.get(), index, sizeof(T), &value), "clSetKernelArg",
          name_ + " argument " + std::to_string(index));
  }
  template <class... Args>
  void set_args(const Args&... args) {
    cl_uint i = 0;
    (set_arg(i++, args), ...);
  }

 private:
  KernelHandle kernel_;
  std::string name_;
};

class Program {
 public:
  Program(cl_program program, std::string label) : program_(program), label_(std::move(label)) {}
  cl_program get() const { return program_.get(); }
  const std::string& label() const { return label_; }
  // A new kernel object (kernels carry argument state: one per concurrent use).
  Kernel kernel(const std::string& name) const;

 private:
  ProgramHandle program_;
  std::string label_;
};

class Context {
 public:
  explicit Context(const DeviceInfo& device);
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // The process-wide context of a device, created on first use.
  static Context& get(const DeviceInfo& device);
  // The process-wide context of the selected device (select_device(spec)); spec "" means
  // BARESA_DEVICE or the default rule.
  static Context& get(const std::string& spec = {});

  const DeviceInfo& device() const { return device_; }
  cl_context context() const { return context_.get(); }
  cl_command_queue queue() const { return queue_.get(); }

  // Builds (once) `source` with `options`; `label` names it in errors (e.g. "varifold.cl").
  // A failed build throws DeviceError carrying the build log in details(); with
  // BARESA_SHOW_KERNELS=1 every build prints its source and log on stderr.
  const Program& program(const std::string& label, const std::string& source,
                         const std::string& options = {});
  // A program from kernels/<name>.cl, embedded at build time.
  const Program& embedded_program(const std::string& name, const std::string& options = {});

  // Enqueues an NDRange of 1 to 3 dimensions; `local` empty lets the runtime choose.
  void run(const Kernel& kernel, const std::vector<size_t>& global,
           const std::vector<size_t>& local = {});
  void finish();

 private:
  DeviceInfo device_;
  ContextHandle context_;
  QueueHandle queue_;
  std::mutex mutex_;
  std::map<std::pair<std::string, std::string>, std::unique_ptr<Program>> programs_;
};

// Kernel sources embedded from kernels/*.cl (nullptr for an unknown name).
const char* embedded_kernel_source(const std::string& name);

}  // namespace baresa::cl
