#pragma once
/// The scenario schema, declared once: a tree of every key a scenario file may hold, with its type,
/// whether it is required or its default, unit, range, a one-line meaning, and the variants it
/// applies to (service `kind`, control `law`, `reference.space` / `type`, `design`, ...).
///
/// Three things are checked against it: the reader (config::Fields knows the node of the mapping it
/// reads, and reading a key this tree does not declare there is a std::logic_error), the docs
/// (docs/scenario.md's tables, by tests/unit/config/schema_docs_test.cpp) and the JSON Schema that
/// `teleop_launch --schema` prints (json_schema()). The control laws' own section keys come from the
/// law registry (control::LawEntry::schema, control/laws/law_registry.hpp), so a new law brings its
/// schema with it. The nodes themselves are declared in config/schema_node.hpp (the floor below the
/// components, which the law files write their keys with); this tree is the loader's (teleop_config).
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "config/schema_node.hpp"

namespace teleop::config::schema {

/// The whole tree (its root is the file's top-level mapping, key and path ""); built once.
const Node& scenario();

/// The first child of `n` named `key`, or nullptr (a key may have one node per variant).
const Node* child(const Node& n, std::string_view key);

/// The JSON Schema (draft 2020-12) of a scenario file, generated from scenario(): per-variant keys
/// are conditioned with if/then on their discriminators (docs/scenario.md, "Schema").
nlohmann::json json_schema();

/// "kind is station, reference.space is task": the variants a node applies to, for descriptions.
std::string applies(const Node& n);

}  // namespace teleop::config::schema
