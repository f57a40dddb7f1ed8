// A scene pack's binary index through the runtime loader: the input is index.bin, written
// beside a fixed version 2 scene.json (the three LoAs a bake writes) that gives its size;
// load_scene_index runs.
#include <berann/scene/scene_pack.hpp>
#include "fuzz_support.hpp"

BERANN_FUZZ_ENTRY(data, size) {
  using namespace berann;
  fuzz::scratch_file("index.bin", fuzz::as_text(data, size));
  fuzz::scratch_file("scene.json",
                     R"({"format":"berann-scene-pack","version":2,)"
                     R"("origin":{"lat_deg":43.7,"lon_deg":7.4,"alt_m":0},)"
                     R"("bounds_enu":{"min":[0,0,0],"max":[1,1,1]},"tolerance_m":0.02,)"
                     R"("loas":[{"name":"G0"},{"name":"G1"},{"name":"G2"}],)"
                     R"("index":{"file":"index.bin","bytes":)" +
                         std::to_string(size) + "}}");
  (void)load_scene_index(fuzz::scratch_dir());
  return 0;
}
