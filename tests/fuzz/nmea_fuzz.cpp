// NMEA: the byte splitter and every sentence parser, through a PoseSession (fixes assembled
// into epochs and fused), as a receiver's bytes would arrive.
#include <berann/input/nmea.hpp>
#include <berann/pose/pose_session.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  const std::string_view text = fuzz::as_text(data, size);
  PoseSession session(PoseSessionConfig{}, std::nullopt, std::nullopt);
  // Arrival times that move on with the lines, in two halves (a sentence split across reads).
  const std::size_t half = size / 2;
  session.on_nmea_bytes(100.0, text.substr(0, half));
  session.on_nmea_bytes(100.5, text.substr(half));
  session.finish_nmea(101.0);
  session.advance_to(102.0);
  return 0;
}
