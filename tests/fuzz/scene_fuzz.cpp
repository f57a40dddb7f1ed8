// A scene pack through the runtime loader: the input is scene.json, a NUL byte, then the bytes
// of tile t.drc (seeds name that tile); both written to a folder and load_scene_pack run on it.
#include <berann/scene/scene_pack.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  const std::string_view all = fuzz::as_text(data, size);
  const std::size_t nul = all.find('\0');
  fuzz::scratch_file("scene.json", all.substr(0, nul));
  fuzz::scratch_file("t.drc",
                     nul == std::string_view::npos ? std::string_view{} : all.substr(nul + 1));
  LoadReport report;
  (void)load_scene_pack(fuzz::scratch_dir(), report);
  return 0;
}
