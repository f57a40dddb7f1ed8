#include "bake/jobs/plan_table.hpp"

#include <filesystem>

#include "bake/jobs/plan_folder.hpp"

namespace berann::bake {

using namespace plan_folder;

PlanTable::PlanTable(const std::string& plan_dir, double tile_m)
    : plan_dir_(plan_dir),
      records_(plan_dir + "/keys.records"),
      index_(plan_dir + "/" + kTableDir),
      keys_(records_, std::ios::binary | std::ios::trunc),
      weights_(tile_m) {}

PlanTable::~PlanTable() {
  keys_.close();
  std::error_code ec;
  std::filesystem::remove(records_, ec);
}

Status PlanTable::add(const FeatureRow& row) {
  SceneFeature f = row.feature;
  f.id = static_cast<std::uint32_t>(features() + 1);
  if (Status s = index_.feature(f, row.kind, row.name, row.source); !s.ok()) return s;
  for (const SceneLabel& l : row.labels)
    if (Status s = index_.label({l.text, f.id, l.polyline_enu}); !s.ok()) return s;
  const KeyRecord record = key_record(feature_key(row), f.id, row.bounds);
  keys_.write(record.data(), std::streamsize(record.size()));
  if (!keys_) return Error{records_ + ": write error"};
  weights_.add(f);
  return ok_status();
}

Status PlanTable::add_all(const BakedScene& scene) {
  for (std::uint32_t id = 1; id < scene.features.size(); ++id)
    if (Status s = add(feature_row(scene, id)); !s.ok()) return s;
  return ok_status();
}

Status PlanTable::write_table(const BakedScene& rest, const GeoPoint& origin,
                              const PackOptions& options) {
  auto written = write_pack_index(index_, rest.loas, rest.far_base, PackTiles{}, origin,
                                  GlyphAtlas{}, plan_dir_ + "/" + kTableDir, options);
  if (!written.ok()) return written.error();
  return ok_status();
}

Status PlanTable::write_keys(const BakePlan& plan, std::vector<BakePlan::Checksum>& files,
                             std::size_t files_at_once) {
  keys_.close();
  if (!keys_) return Error{records_ + ": write error"};
  return write_job_keys(plan, records_, plan_dir_, files, files_at_once);
}

}  // namespace berann::bake
