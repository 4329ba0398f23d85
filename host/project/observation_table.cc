// The per-observation statistics of a result as CSV (docs/adjust.md, "Interfaces", `--table`):
// one header line, one row per observation of the result, empty cells where the document has null.
// What a spreadsheet or pandas opens without a JSON reader; the measured u, v and sigma come from
// the project (the result does not repeat them).
#include <cstdio>
#include <fstream>
#include <unordered_map>

#include "project/result.h"

namespace cib::project {
namespace {

// A CSV cell: ids are quoted when they hold a separator, a quote or a line break (RFC 4180).
std::string Cell(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void Number(std::string* row, double v) {
  char s[32];
  std::snprintf(s, sizeof s, ",%.10g", v);
  *row += s;
}

void Pair(std::string* row, const std::optional<std::array<double, 2>>& p) {
  if (!p) {
    *row += ",,";
    return;
  }
  Number(row, (*p)[0]);
  Number(row, (*p)[1]);
}

}  // namespace

const char* const kObservationTableHeader =
    "image,point,u_px,v_px,sigma_px,vx_px,vy_px,r_x,r_y,w_x,w_y,controllability_x,controllability_y,"
    "sensitivity_x,sensitivity_y,rejected,reason";

void WriteObservationTable(const Project& project, const Result& result, std::ostream& out) {
  std::unordered_map<std::string, const ObservationSpec*> measured;  // "image\npoint": one per image (validate.cc)
  measured.reserve(project.observations.size());
  for (const ObservationSpec& o : project.observations) measured.emplace(o.image + '\n' + o.point, &o);
  out << kObservationTableHeader << "\n";
  std::string row;
  for (const ObservationResult& o : result.observations) {
    row = Cell(o.image) + "," + Cell(o.point);
    const auto it = measured.find(o.image + '\n' + o.point);
    if (it != measured.end()) {
      Number(&row, it->second->u_px);
      Number(&row, it->second->v_px);
      Number(&row, it->second->sigma_px);
    } else {
      row += ",,,";
    }
    Pair(&row, o.v_px);
    Pair(&row, o.r);
    Pair(&row, o.w);
    Pair(&row, o.controllability);
    Pair(&row, o.sensitivity);
    row += o.rejected ? ",true," : ",false,";
    row += Cell(o.reason);
    out << row << "\n";
  }
}

void SaveObservationTable(const Project& project, const Result& result, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot be written");
  WriteObservationTable(project, result, out);
  if (!out) throw InputError(path, "could not be written completely");
}

}  // namespace cib::project
