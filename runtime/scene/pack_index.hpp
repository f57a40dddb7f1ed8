// The scene pack's binary index (format version 2, docs/scene_pack.md): the feature table, the
// labels and the tiles' entries, read front to back through a small buffer, so that reading
// holds no more than the Scene it fills (no text, no document tree). Every value is checked
// as scene.json's are (classes known, indices in their dictionaries, a label's feature in the
// table, layers base or a LoA, files inside the pack, bounds ordered, counts no larger than
// the bytes left could hold); the first error names the file, the byte offset and the field:
//   pack/index.bin: byte 1234, features[17].class: 9 is not in classes (7 entries)
// Private to berann_scene (scene_pack.cpp is its one caller).
#pragma once

#include <cstdint>
#include <string>

#include <berann/core/result.hpp>
#include <berann/scene/scene.hpp>
#include <berann/scene/scene_pack.hpp>

namespace berann {

// Reads `path` into scene.features (and scene.source_ids where asked), scene.labels and
// scene.tiles (scene.loas must be read: tile layers index it). expected_bytes: the file's size
// as scene.json gives it (a shorter or longer file is an error before anything is read).
Status read_pack_index(const std::string& path, std::uint64_t expected_bytes,
                       SceneLoadOptions options, Scene& scene);

}  // namespace berann
