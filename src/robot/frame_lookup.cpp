// Frame lookup by name, with suggestions of close names when a name is unknown.
#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>

#include "kido/robot/robot.hpp"

namespace kido {

namespace {

// Levenshtein distance, case-insensitive: "lf_foot" is one step from "LF_FOOT"'s lower case, so a
// wrong case alone costs nothing.
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// Up to 3 names within a third of the name's length (at least 2 edits) of `name`, closest first.
std::vector<std::string> closeNames(const std::string& name, const std::vector<std::string>& names) {
  std::vector<std::pair<std::size_t, std::string>> scored;
  const std::size_t limit = std::max<std::size_t>(2, name.size() / 3);
  for (const auto& candidate : names) {
    const std::size_t d = editDistance(name, candidate);
    if (d <= limit) scored.emplace_back(d, candidate);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (std::size_t k = 0; k < scored.size() && k < 3; ++k) out.push_back(scored[k].second);
  return out;
}

}  // namespace

pinocchio::FrameIndex Robot::frameId(const std::string& name) const {
  if (!model_->existFrame(name)) {
    const std::vector<std::string> names = frameNames();
    std::ostringstream msg;
    msg << "unknown frame '" << name << "' in robot '" << model_->name << "'";
    const auto close = closeNames(name, names);
    if (!close.empty()) {
      msg << "; did you mean";
      for (std::size_t k = 0; k < close.size(); ++k) msg << (k ? ", '" : " '") << close[k] << "'";
      msg << "?";
    }
    msg << " Frames are:";
    for (const auto& f : names) msg << " " << f;
    throw std::invalid_argument(msg.str());
  }
  return model_->getFrameId(name);
}

std::vector<std::string> Robot::frameNames() const {
  std::vector<std::string> names;
  for (const auto& f : model_->frames) names.push_back(f.name);
  return names;
}

}  // namespace kido
