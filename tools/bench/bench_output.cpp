#include "bench_output.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <berann/core/log.hpp>

namespace berann::bench {

CsvTable::CsvTable(std::vector<std::string> columns) : columns_(std::move(columns)) {}

void CsvTable::add_row(std::vector<std::string> cells) {
  rows_.push_back(std::move(cells));
}

bool CsvTable::write(const std::string& path) const {
  std::ofstream out(path);
  if (!out) {
    BERANN_LOG_ERROR("cannot write %s", path.c_str());
    return false;
  }
  // RFC 4180: a cell holding a comma, a quote or a line break is quoted, its quotes doubled.
  auto write_row = [&out](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string& c = cells[i];
      out << (i ? "," : "");
      if (c.find_first_of(",\"\n") == std::string::npos) {
        out << c;
        continue;
      }
      out << '"';
      for (const char ch : c) out << (ch == '"' ? "\"\"" : std::string(1, ch));
      out << '"';
    }
    out << '\n';
  };
  write_row(columns_);
  for (const auto& row : rows_) write_row(row);
  return static_cast<bool>(out);
}

std::string fmt(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

bool run_gnuplot(const std::string& script, const std::string& png_path) {
  const std::string script_path = png_path + ".gp";
  {
    std::ofstream out(script_path);
    out << "set terminal pngcairo size 1100,700 font 'DejaVu Sans,11'\n"
        << "set output '" << png_path << "'\n"
        << "set termoption noenhanced\n"
        << script;
  }
  const std::string cmd = "gnuplot '" + script_path + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    BERANN_LOG_WARN("gnuplot failed on %s (exit %d); the CSV is still written", script_path.c_str(),
                    rc);
    return false;
  }
  return true;
}

}  // namespace berann::bench
