// What every benchmark suite shares: the output folder, CSV writing and gnuplot charts.
#pragma once

#include <string>
#include <vector>

namespace berann::bench {

struct BenchContext {
  std::string out_dir = "out/bench";
  bool quick = false;  // fewer frames/repetitions (CI smoke runs)
  int width = 1280;
  int height = 720;
};

// A CSV table: a header row and rows of cells, written with a trailing newline per row.
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> columns);
  void add_row(std::vector<std::string> cells);
  bool write(const std::string& path) const;  // logs an error naming the file on failure
  const std::vector<std::vector<std::string>>& rows() const { return rows_; }

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
};

std::string fmt(double value, int decimals = 3);

// Runs gnuplot on a script (written beside the chart as <png>.gp). Returns false with a log
// line when gnuplot is missing or fails; the CSV still stands.
bool run_gnuplot(const std::string& script, const std::string& png_path);

}  // namespace berann::bench
