#pragma once
/// summary.json (docs/outputs.md): the scores of a run as text, and written atomically.
#include <string>

#include "wheelload/harness/types.hpp"

namespace wheelload::harness {

/// Writes summary.json atomically (wheelload/common/atomic_file.hpp). Throws std::runtime_error.
void write_summary_json(const std::string& path, const Summary& s);
/// summary.json's text (docs/outputs.md). A statistic that was not measured (no scored
/// estimate, no estimate at all, never settled) is null, never a made-up number.
std::string summary_to_json(const Summary& s);


}  // namespace wheelload::harness
