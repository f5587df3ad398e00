#include "io/summary.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "archdem/types.hpp"

namespace archdem {

namespace {
std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (c == '\n') o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) o += ' ';
    else o += c;
  }
  return o + "\"";
}
std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
template <class T>
std::string optional_number(const std::optional<T>& v) {
  if (!v) return "null";
  if constexpr (std::is_integral_v<T>) return std::to_string(*v);
  else return number(*v);
}
}  // namespace

std::string summary_json(const RunSummary& s) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"case\": " << quoted(s.case_name) << ",\n";
  o << "  \"ranks\": " << s.ranks << ",\n";
  o << "  \"steps\": " << s.steps << ",\n";
  o << "  \"wall_time_s\": " << number(s.wall_time_s) << ",\n";
  o << "  \"status\": " << quoted(s.status) << ",\n";
  o << "  \"stages\": [";
  for (std::size_t k = 0; k < s.stages.size(); ++k) {
    const auto& g = s.stages[k];
    o << (k ? ",\n" : "\n") << "    {\"name\": " << quoted(g.name) << ", \"steps\": " << g.steps
      << ", \"equilibrium_reached\": " << (g.equilibrium_reached ? "true" : "false")
      << ", \"final_ratio\": " << number(g.final_ratio) << ", \"stop_reason\": " << quoted(g.stop_reason) << "}";
  }
  o << (s.stages.empty() ? "],\n" : "\n  ],\n");
  o << "  \"peak_load_kN\": " << optional_number(s.peak_load_kN) << ",\n";
  o << "  \"peak_load_raw_kN\": " << optional_number(s.peak_load_raw_kN) << ",\n";
  o << "  \"displacement_at_peak_mm\": " << optional_number(s.displacement_at_peak_mm) << ",\n";
  o << "  \"max_displacement_mm\": " << optional_number(s.max_displacement_mm) << ",\n";
  auto hinge_list = [&](const char* key, const std::vector<HingeSummary>& hs) {
    o << "  \"" << key << "\": [";
    for (std::size_t k = 0; k < hs.size(); ++k)
      o << (k ? ",\n    " : "\n    ") << "{\"joint\": " << hs[k].joint << ", \"x_m\": " << number(hs[k].x_m)
        << ", \"y_m\": " << number(hs[k].y_m) << ", \"face\": " << quoted(hs[k].face)
        << ", \"opening_mm\": " << number(hs[k].opening_mm) << "}";
    o << (hs.empty() ? "],\n" : "\n  ],\n");
  };
  hinge_list("hinges", s.hinges);
  hinge_list("hinges_at_peak", s.hinges_at_peak);
  o << "  \"first_damage_load_kN\": " << optional_number(s.first_damage_load_kN) << ",\n";
  o << "  \"first_fill_damage_load_kN\": " << optional_number(s.first_fill_damage_load_kN) << ",\n";
  o << "  \"cracked_contacts\": " << optional_number(s.cracked_contacts) << ",\n";
  o << "  \"slipped_contacts\": " << optional_number(s.slipped_contacts) << ",\n";
  o << "  \"contacts_by_region\": {";
  const std::pair<const char*, const RegionCounts*> regions[] = {{"ring", &s.ring}, {"fill", &s.fill}, {"interface", &s.interfaces}};
  for (std::size_t k = 0; k < 3; ++k)
    o << (k ? ", " : "") << "\"" << regions[k].first << "\": {\"contacts\": " << regions[k].second->contacts
      << ", \"cracked\": " << regions[k].second->cracked << ", \"slipped\": " << regions[k].second->slipped << "}";
  o << "},\n";
  o << "  \"gridpoints\": " << s.gridpoints << ",\n";
  o << "  \"zones\": " << s.zones << ",\n";
  o << "  \"contacts\": " << s.contacts << ",\n";
  o << "  \"remaps\": " << s.remaps << ",\n";
  o << "  \"rounding_m\": " << number(s.rounding_m) << ",\n";
  o << "  \"max_overlap_over_rounding\": " << number(s.max_overlap_over_rounding) << ",\n";
  o << "  \"max_overlap_step\": " << s.max_overlap_step << ",\n";
  o << "  \"max_overlap_at_peak_over_rounding\": " << optional_number(s.max_overlap_at_peak_over_rounding) << ",\n";
  o << "  \"rebuilds\": " << s.rebuilds << ",\n";
  o << "  \"damping_resums\": " << s.damping_resums << ",\n";
  o << "  \"energy_J_per_m\": {\"from_step\": " << s.energy_from_step;
  for (const auto& [name, value] : s.energy) o << ", " << quoted(name) << ": " << number(value);
  o << "},\n";
  o << "  \"partition\": {\"edge_cut\": " << s.edge_cut << ", \"load_imbalance\": " << number(s.imbalance) << "},\n";
  o << "  \"phase_seconds\": {";
  for (std::size_t k = 0; k < s.phase_seconds.size(); ++k)
    o << (k ? ", " : "") << quoted(s.phase_seconds[k].first) << ": " << number(s.phase_seconds[k].second);
  o << "}";
  if (!s.phase_seconds_by_rank.empty()) {
    auto list = [&](auto const& v) {
      o << "[";
      for (std::size_t r = 0; r < v.size(); ++r) o << (r ? ", " : "") << number(static_cast<double>(v[r]));
      o << "]";
    };
    o << ",\n  \"by_rank\": {\"zones\": ";
    list(s.zones_by_rank);
    o << ", \"contacts\": ";
    list(s.contacts_by_rank);
    o << ",\n    \"phase_seconds\": {";
    for (std::size_t k = 0; k < s.phase_seconds_by_rank.size(); ++k) {
      o << (k ? ", " : "") << quoted(s.phase_seconds_by_rank[k].first) << ": ";
      list(s.phase_seconds_by_rank[k].second);
    }
    o << "}}";
  }
  o << "\n}\n";
  return o.str();
}

void write_summary(const RunSummary& s, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    f << summary_json(s);
    if (!f) throw RunError("cannot write '" + tmp + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw RunError("cannot rename '" + tmp + "' to '" + path + "'");
}

}  // namespace archdem
