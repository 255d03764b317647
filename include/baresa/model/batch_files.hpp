#pragma once
// The files a batch of registrations (`baresa register --out DIR`) leaves in DIR and reads
// back when it resumes or writes its summary:
//   DIR/<name>.claim        "HOST PID\n", created exclusively by the process registering <name>
//   DIR/<name>/result.json  written last (atomically) when <name> is done
// Reading them never trusts their content: a claim that does not parse names no live process,
// and a result.json of the wrong shape is an InputError naming the file.
#include <optional>
#include <string>

namespace baresa {

struct ClaimRecord {
  std::string host;  // empty: the claim does not parse (being written, or damaged)
  long long pid = 0;
};
// Parses a claim's text: a host name (no whitespace), a positive decimal process id, then
// nothing but whitespace.
ClaimRecord parse_claim(const std::string& text);
std::string claim_text(const std::string& host, long long pid);

// The fields of result.json that a batch summary lists (each type-checked).
struct ResultRecord {
  long long pose_dims = 0, shape_dims = 0;
  double energy = 0, varifold = 0, sqrt_varifold = 0, chamfer = 0, seconds = 0;
};
ResultRecord parse_result_record(const std::string& text, const std::string& path);

}  // namespace baresa
