#pragma once
// The schedules compiled into the library (schedule_defaults.cpp), as JSON text.
#include <vector>

namespace baresa::detail {

struct BuiltinSchedule {
  const char* name;
  const char* json;
};

const std::vector<BuiltinSchedule>& builtin_schedules();

}  // namespace baresa::detail
