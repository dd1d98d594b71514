// The scenario schema (config/schema.hpp) against the reader and the JSON Schema: every shipped
// scenario loads (so every key the reader reads in them is declared where it reads it), reading an
// undeclared key is a std::logic_error, and the JSON Schema of `teleop_launch --schema` has every key.
#include "test_paths.hpp"
#include "config/schema.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/fields.hpp"
#include "config/scenario.hpp"
#include "control/laws/law_registry.hpp"

namespace teleop::config::schema {
namespace {

using nlohmann::json;

TEST(ScenarioSchema, EveryShippedScenarioLoadsThroughIt) {
  const auto dir = teleop::test_paths::source_dir() / "deploy/scenarios";
  int loaded = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    try {
      load_scenario(e.path());
      ++loaded;
    } catch (const std::exception& ex) {
      ADD_FAILURE() << e.path() << ": " << ex.what();
    }
  }
  EXPECT_GE(loaded, 10);
}

/// Reading `key` from a mapping whose schema node is `node` (the YAML has the key).
void read(const Node& node, const std::string& key) {
  const std::string file = "test.yaml";
  Fields f(YAML::Load("{" + key + ": 1}"), "", file, node);
  f.number(key);
}

TEST(ScenarioSchema, ReadingAnUndeclaredKeyIsALogicError) {
  try {
    read(scenario(), "duration_s");
  } catch (const std::exception& e) {
    ADD_FAILURE() << "a declared key: " << e.what();
  }
  auto expect_undeclared = [](const Node& node, const std::string& key, const std::string& pattern) {
    try {
      read(node, key);
      ADD_FAILURE() << "reading " << key << " did not throw";
    } catch (const std::logic_error& e) {
      EXPECT_EQ(std::string(e.what()), "scenario schema does not declare " + pattern);
    }
  };
  expect_undeclared(scenario(), "duratoin_s", "duratoin_s");
  expect_undeclared(*child(scenario(), "analysis"), "settle", "analysis.settle");
  const Node& service = child(scenario(), "services")->children.front();
  expect_undeclared(service, "rate", "services.<name>.rate");
  // A map of named entries is read by entry(), not as a mapping of fixed keys.
  expect_undeclared(*child(scenario(), "robots"), "master", "robots.master");
}

TEST(ScenarioSchema, EveryLawDescribesItsSection) {
  ASSERT_GT(control::law_registry().size(), 0u);
  for (const auto* entry : control::law_registry().entries()) {
    EXPECT_NE(entry->schema, nullptr) << entry->name;
    EXPECT_TRUE(entry->parse) << entry->name;
    EXPECT_TRUE(entry->build) << entry->name;
  }
}

/// The JSON Schema under test: json_schema(), which `teleop_launch --schema` prints.
const json& document() {
  static const json s = json_schema();
  return s;
}

/// The schemas a value may take: `s` itself (or what its $ref names), or the alternatives of its anyOf.
std::vector<const json*> alternatives(const json& s) {
  if (s.contains("$ref"))
    return alternatives(document().at(json::json_pointer(s["$ref"].get<std::string>().substr(1))));
  if (!s.contains("anyOf")) return {&s};
  std::vector<const json*> out;
  for (const auto& a : s["anyOf"])
    for (const auto* b : alternatives(a)) out.push_back(b);
  return out;
}

/// Checks that the JSON Schema `s` of node `n` says what `n` says and holds each of its keys, recursively.
void expect_keys(const Node& n, const json& s) {
  EXPECT_TRUE(s.contains("description")) << n.path;
  if (n.type == Type::enumeration) {
    ASSERT_TRUE(s.contains("enum")) << n.path;
    EXPECT_EQ(s["enum"], json(n.names)) << n.path;
  }
  if (const auto* d = std::get_if<double>(&n.fallback)) {
    EXPECT_EQ(s.value("default", json()), json(*d)) << n.path;
  }
  std::vector<const json*> objects;  // the object schemas of n's keys
  for (const auto* a : alternatives(s)) {
    if (n.type == Type::entries && a->contains("additionalProperties")) {
      expect_keys(n.children.front(), (*a)["additionalProperties"]);
      return;
    }
    if (n.type == Type::list && a->contains("items"))
      objects.push_back(&(*a)["items"]);
    else if (a->contains("properties"))
      objects.push_back(a);
  }
  if (n.children.empty()) return;
  ASSERT_FALSE(objects.empty()) << n.path << ": no object schema";
  for (const auto& c : n.children) {
    // A key with one node per variant has them as the alternatives of its property: find this one's.
    const json* found = nullptr;
    for (const auto* o : objects) {
      if (!(*o)["properties"].contains(c.key)) continue;
      const json& p = (*o)["properties"][c.key];
      for (const auto* v : p.contains("description") ? std::vector<const json*>{&p} : alternatives(p))
        if (!found && v->value("description", "").rfind(c.meaning, 0) == 0) found = v;
    }
    if (found) {
      expect_keys(c, *found);
    } else {
      ADD_FAILURE() << c.path << ": not in the JSON Schema";
    }
  }
}

TEST(ScenarioSchema, JsonSchemaHasEveryKey) {
  const json& s = document();
  EXPECT_EQ(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(s["type"], "object");
  EXPECT_EQ(s["additionalProperties"], false);
  EXPECT_EQ(s["required"], json({"scenario", "duration_s", "robots", "services"}));
  expect_keys(scenario(), s);
}

TEST(ScenarioSchema, JsonSchemaConditionsAVariantsKeysOnItsDiscriminator) {
  const json& service = document()["properties"]["services"]["additionalProperties"];
  // command_timeout_s is a plant's: refused for the other kinds.
  bool found = false;
  for (const auto& rule : service["allOf"])
    if (rule.contains("else") && rule["else"]["properties"].contains("command_timeout_s")) {
      found = true;
      EXPECT_EQ(rule["if"]["properties"]["kind"]["enum"], json({"plant"}));
      EXPECT_EQ(rule["else"]["properties"]["command_timeout_s"], false);
    }
  EXPECT_TRUE(found) << service.dump(2).substr(0, 2000);
}

}  // namespace
}  // namespace teleop::config::schema
