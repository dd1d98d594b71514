#pragma once
/// The core of the framework's one extension mechanism (docs/extending.md): a registry of the
/// components of one kind (control laws, robot models, simulated devices, station inputs, analysers,
/// ...), keyed by the name a scenario uses for them. A built-in component and a lab's plugin register
/// the same way, through add(); a second entry under a taken name is refused, naming both origins.
///
/// Each kind has one registry, owned by the library that defines the kind's entry type and reached
/// through an accessor of that library (e.g. control::law_registry()). Registration happens while
/// the process loads its components, before the scenario is read and before any loop runs; a
/// registry is not safe to change from several threads, and nothing changes it once a run started.
/// Entries keep their address for the registry's life (find() results may be kept).
#include <cstdint>
#include <deque>
#include <regex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace teleop::core {

/// A registration refused: a taken or malformed name. The message names the kind, the name and
/// the origins (built-in, or the plugin's file).
class RegistryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How many entries every registry of the process has gained so far: what a cache built from the
/// registries (the scenario schema tree) compares to know it is stale. One counter per process
/// (an inline function's static: one instance across the framework's shared libraries).
inline std::uint64_t& registry_additions_counter() {
  static std::uint64_t additions = 0;
  return additions;
}
/// The count of registry_additions_counter().
inline std::uint64_t registry_additions() { return registry_additions_counter(); }

/// What every entry's origin is called when the framework itself registers it.
inline constexpr std::string_view kBuiltIn = "built-in";

/// The components of one kind. `Entry` has a member `name` convertible to std::string_view.
template <class Entry>
class Registry {
 public:
  /// `kind` names the kind in messages and docs, e.g. "control law".
  explicit Registry(std::string kind) : kind_(std::move(kind)) {}
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  [[nodiscard]] const std::string& kind() const { return kind_; }

  /// Adds `entry`, registered by `origin` ("built-in" or the plugin's file). Throws RegistryError if
  /// its name is not 1..63 characters of a-z A-Z 0-9 _ (a scenario key's) or is already registered.
  const Entry& add(Entry entry, std::string origin = std::string(kBuiltIn)) {
    const std::string name(std::string_view(entry.name));
    static const std::regex valid("[A-Za-z0-9_]{1,63}");
    if (!std::regex_match(name, valid))
      throw RegistryError(kind_ + " '" + name + "' of " + origin +
                          ": not a name (1..63 characters of A-Z a-z 0-9 _)");
    if (const auto* taken = find_slot(name))
      throw RegistryError(kind_ + " '" + name + "' of " + origin + ": the name is already registered by " +
                          taken->origin);
    slots_.push_back(Slot{std::move(entry), std::move(origin)});
    ++registry_additions_counter();
    return slots_.back().entry;
  }

  /// The entry named `name`, or nullptr.
  [[nodiscard]] const Entry* find(std::string_view name) const {
    const auto* slot = find_slot(name);
    return slot != nullptr ? &slot->entry : nullptr;
  }

  /// Who registered `name` ("built-in" or a plugin's file), or "" if nobody did.
  [[nodiscard]] std::string origin(std::string_view name) const {
    const auto* slot = find_slot(name);
    return slot != nullptr ? slot->origin : std::string();
  }

  /// Every entry, in registration order (the built-ins first, in documentation order).
  [[nodiscard]] std::vector<const Entry*> entries() const {
    std::vector<const Entry*> all;
    all.reserve(slots_.size());
    for (const auto& slot : slots_) all.push_back(&slot.entry);
    return all;
  }

  /// Every name, in registration order.
  [[nodiscard]] std::vector<std::string> names() const {
    std::vector<std::string> all;
    all.reserve(slots_.size());
    for (const auto& slot : slots_) all.emplace_back(std::string_view(slot.entry.name));
    return all;
  }

  [[nodiscard]] std::size_t size() const { return slots_.size(); }

 private:
  struct Slot {
    Entry entry;
    std::string origin;
  };
  const Slot* find_slot(std::string_view name) const {
    for (const auto& slot : slots_)
      if (std::string_view(slot.entry.name) == name) return &slot;
    return nullptr;
  }

  std::string kind_;
  std::deque<Slot> slots_;  // a deque: entries keep their address as more are added
};

}  // namespace teleop::core
