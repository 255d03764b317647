#pragma once
// The current time as an ISO 8601 UTC timestamp, "YYYY-MM-DDTHH:MM:SSZ" (provenance dates).
#include <string>

namespace baresa {

std::string utc_timestamp();

}  // namespace baresa
