#pragma once
// core: a registry of entries chosen by name (each Entry has a `name`), in the order they were added.
// The contact- and bond-law registries of sim/ are built on it.
#include <string>
#include <string_view>
#include <vector>

namespace crushlab::core {

template <class Entry>
class NamedRegistry {
 public:
  // The entry's index, or -1.
  int index_of(std::string_view name) const {
    for (size_t i = 0; i < entries_.size(); ++i)
      if (entries_[i].name == name) return static_cast<int>(i);
    return -1;
  }
  const Entry& at(int i) const { return entries_.at(static_cast<size_t>(i)); }
  const std::vector<Entry>& entries() const { return entries_; }
  // The first entry's name: the default where a file names none ("" if empty).
  std::string_view default_name() const { return entries_.empty() ? std::string_view{} : entries_.front().name; }
  // "a, b, c": for messages that list what may be named.
  std::string names() const {
    std::string s;
    for (const auto& e : entries_) s += (s.empty() ? "" : ", ") + std::string(e.name);
    return s;
  }

 protected:
  std::vector<Entry> entries_;
};

}  // namespace crushlab::core
