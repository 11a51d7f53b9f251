#include "lola/model/model.hpp"

#include <algorithm>
#include <stdexcept>

namespace lola::model {
namespace {

template <class Element>
std::optional<int> find_by_name(const std::vector<Element>& elements, std::string_view name) {
  const auto it = std::find_if(elements.begin(), elements.end(),
                               [&](const Element& e) { return e.name == name; });
  if (it == elements.end()) return std::nullopt;
  return static_cast<int>(it - elements.begin());
}

}  // namespace

std::optional<JointIndex> Model::find_joint(std::string_view name) const {
  return find_by_name(joints_, name);
}

std::optional<FrameIndex> Model::find_frame(std::string_view name) const {
  return find_by_name(frames_, name);
}

JointIndex Model::joint_index(std::string_view name) const {
  if (const auto index = find_joint(name)) return *index;
  throw std::out_of_range("model '" + name_ + "' has no joint '" + std::string(name) + "'");
}

FrameIndex Model::frame_index(std::string_view name) const {
  if (const auto index = find_frame(name)) return *index;
  throw std::out_of_range("model '" + name_ + "' has no frame '" + std::string(name) + "'");
}

}  // namespace lola::model
