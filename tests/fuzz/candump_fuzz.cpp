// candump logs: every line parsed; the lines that parse are formatted back and must parse
// again to the same frame (a writer that truncates is a finding).
#include <cstdlib>

#include <berann/input/candump.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  const CandumpLog log = parse_candump_text(fuzz::as_text(data, size), "fuzz.candump");
  for (const CandumpLog::Entry& e : log.frames) {
    const std::string line = format_candump_line(e.time_s, "can0", e.frame);
    const Result<CandumpLine> back = parse_candump_line(line);
    if (!back.ok() || back->frame.id != e.frame.id || back->frame.len != e.frame.len) std::abort();
  }
  return 0;
}
