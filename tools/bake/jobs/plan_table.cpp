#include "bake/jobs/plan_table.hpp"

#include <filesystem>
#include <memory>

#include <berann/core/check.hpp>

#include "bake/jobs/plan_folder.hpp"

namespace berann::bake {

using namespace plan_folder;

PlanTable::PlanTable(const std::string& plan_dir, double tile_m)
    : plan_dir_(plan_dir),
      records_(plan_dir + "/keys.records"),
      cell_records_{plan_dir + "/cells_g1.records", plan_dir + "/cells_g2.records"},
      index_(plan_dir + "/" + kTableDir),
      keys_(records_, std::ios::binary | std::ios::trunc),
      cells_{std::ofstream(cell_records_[0], std::ios::binary | std::ios::trunc),
             std::ofstream(cell_records_[1], std::ios::binary | std::ios::trunc)},
      weights_(tile_m) {}

PlanTable::~PlanTable() {
  keys_.close();
  for (std::ofstream& c : cells_) c.close();
  std::error_code ec;
  std::filesystem::remove(records_, ec);
  for (const std::string& path : cell_records_) std::filesystem::remove(path, ec);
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

Status PlanTable::add_cell(std::size_t level, const BlockCell& cell) {
  BERANN_CHECK(level < cells_.size(), "a block cell of G1 or G2");
  std::ofstream& out = cells_[level];
  const std::string record = block_cell_record(cell);
  if (out.is_open()) out.write(record.data(), std::streamsize(record.size()));
  if (!out.is_open() || !out) return Error{cell_records_[level] + ": write error"};
  return ok_status();
}

Status PlanTable::add_cells(const BlockCellSets& sets) {
  for (std::size_t level = 0; level < 2; ++level)
    for (const BlockCell& c : level == 0 ? sets.g1 : sets.g2)
      if (Status s = add_cell(level, c); !s.ok()) return s;
  return ok_status();
}

Status PlanTable::close_cells() {
  for (std::size_t level = 0; level < cells_.size(); ++level) {
    if (cells_[level].is_open()) cells_[level].close();
    if (!cells_[level]) return Error{cell_records_[level] + ": write error"};  // now or before
  }
  return ok_status();
}

Result<NextBlockCell> PlanTable::read_cells() {
  if (Status s = close_cells(); !s.ok()) return s.error();
  auto levels = std::make_shared<std::array<std::unique_ptr<RecordFile>, 2>>();
  for (std::size_t level = 0; level < levels->size(); ++level) {
    (*levels)[level] = std::make_unique<RecordFile>(cell_records_[level]);
    if (Status s = (*levels)[level]->opened(); !s.ok()) return s.error();
  }
  return NextBlockCell([levels](std::size_t level, BlockCell& cell) -> Result<bool> {
    BERANN_CHECK(level < levels->size(), "a block cell of G1 or G2");
    return next_block_cell((*levels)[level]->in(), cell);
  });
}

Status PlanTable::write_job_files(const BakePlan& plan, std::vector<BakePlan::Checksum>& files,
                                  std::size_t files_at_once) {
  keys_.close();
  if (!keys_) return Error{records_ + ": write error"};
  if (Status s = close_cells(); !s.ok()) return s;
  if (Status s = write_job_keys(plan, records_, plan_dir_, files, files_at_once); !s.ok()) return s;
  return write_job_cells(plan, cell_records_, plan_dir_, files, files_at_once);
}

}  // namespace berann::bake
