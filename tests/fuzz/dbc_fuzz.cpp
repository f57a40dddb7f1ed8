// DBC files: parsed, and every signal of every message decoded from an all-ones payload.
#include <array>

#include <berann/input/dbc.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  Result<DbcDatabase> db = DbcDatabase::parse(fuzz::as_text(data, size), "fuzz.dbc");
  if (!db.ok()) return 0;
  std::array<std::uint8_t, 64> payload;
  payload.fill(0xFF);
  for (const DbcMessage& m : db->messages())
    for (const DbcSignal& s : m.signals) (void)decode_signal(m, s, payload.data(), payload.size());
  return 0;
}
