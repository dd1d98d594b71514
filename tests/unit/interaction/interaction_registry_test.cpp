// The interaction registries: their kinds and built-ins, a taken name refused naming both origins,
// an unknown or unread component a programming error, and each entry's schema() declaring exactly
// the keys its parse() reads.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sstream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "config/schema_node.hpp"
#include "interaction/builtin_interaction.hpp"
#include "interaction/interaction_registry.hpp"
#include "robots/robot_model.hpp"
#include "section_util.hpp"

namespace teleop::interaction {
namespace {

using config::schema::Node;
using config::schema::Type;
using test::component;
using test::read_section;

TEST(InteractionRegistries, ListTheBuiltIns) {
  EXPECT_EQ(environment_registry().kind(), "environment");
  EXPECT_EQ(operator_registry().kind(), "operator model");
  EXPECT_EQ(bilateral_registry().kind(), "bilateral architecture");
  EXPECT_EQ(environment_registry().names(), (std::vector<std::string>{"wall", "free_space"}));
  EXPECT_EQ(operator_registry().names(), std::vector<std::string>{"hand"});
  EXPECT_EQ(bilateral_registry().names(),
            (std::vector<std::string>{"position_position", "position_force", "wave_variables"}));
  EXPECT_EQ(environment_registry().origin("wall"), core::kBuiltIn);
  EXPECT_EQ(operator_registry().origin("hand"), core::kBuiltIn);
  EXPECT_EQ(bilateral_registry().origin("position_force"), core::kBuiltIn);
}

template <class Entry>
void expect_taken(core::Registry<Entry>& registry, const std::string& name) {
  const auto size = registry.size();
  try {
    registry.add(*registry.find(name), "another lab");
    ADD_FAILURE() << name << " added twice";
  } catch (const core::RegistryError& e) {
    EXPECT_EQ(std::string(e.what()),
              registry.kind() + " '" + name + "' of another lab: the name is already registered by built-in");
  }
  EXPECT_EQ(registry.size(), size);
}

TEST(InteractionRegistries, RefuseATakenName) {
  expect_taken(environment_registry(), "wall");
  expect_taken(operator_registry(), "hand");
  expect_taken(bilateral_registry(), "position_position");
  expect_taken(bilateral_registry(), "position_force");
}

TEST(InteractionRegistries, BuildingAnUnknownOrUnreadComponentIsALogicError) {
  const auto model = robots::make_robot_model("phantom_omni");
  const JointVector q0 = JointVector::Zero(3);
  const BuildContext ctx{*model, q0, 1e-3, "test.yaml: services.s.x"};
  const auto settings = std::make_shared<WallSettings>();
  EXPECT_THROW(build_environment(component("moon", settings), ctx), std::logic_error);
  EXPECT_THROW(build_environment(component("wall", nullptr), ctx), std::logic_error);
  EXPECT_THROW(build_operator(component("glove", std::make_shared<HandSettings>()), ctx), std::logic_error);
  EXPECT_THROW(build_master_port(component("wave_variables", settings), ctx), std::logic_error);
  // Another component's settings.
  EXPECT_THROW(build_master_port(component("position_force", settings), ctx), std::logic_error);
  EXPECT_NO_THROW(build_environment(component("wall", settings), ctx));
}

/// A value `node` accepts, as YAML: its default when it has one (a list's entries kept), else one
/// inside its range (its upper end's half, or 1), an enumeration's last name (not the default).
std::string valid_value(const Node& node) {
  std::ostringstream out;
  if (node.type == Type::enumeration) return node.names.back();
  double value = 1.0;
  if (const auto in = config::schema::numeric_interval(node.range)) value = in->hi > 0 ? in->hi / 2 : in->lo;
  if (const auto* d = std::get_if<double>(&node.fallback)) value = *d == 0.0 ? value : *d;
  if (node.type == Type::numbers) {
    out << "[";
    for (int i = 0; i < node.size; ++i) out << (i ? ", " : "") << value;
    out << "]";
  } else {
    out << value;
  }
  return out.str();
}

/// Every key of `entry`'s schema given a valid value; read by its parser, which must read each (an
/// unread key is unknown to finish()) and no other (an undeclared key is a std::logic_error).
template <class Entry>
void expect_schema_is_what_parse_reads(const Entry& entry) {
  SCOPED_TRACE(std::string(entry.name));
  ASSERT_NE(entry.schema, nullptr);
  ASSERT_TRUE(entry.parse);
  ASSERT_TRUE(entry.build);
  std::string yaml = "{";
  for (const auto& node : entry.schema()) {
    EXPECT_FALSE(node.meaning.empty()) << node.key;
    EXPECT_TRUE(node.type == Type::number || node.type == Type::numbers || node.type == Type::enumeration) << node.key;
    yaml += (yaml.size() > 1 ? ", " : "") + node.key + ": " + valid_value(node);
  }
  yaml += "}";
  try {
    EXPECT_NE(read_section(entry, yaml), nullptr);
  } catch (const std::exception& e) {
    ADD_FAILURE() << yaml << ": " << e.what();
  }
  // With only its required keys it reads too: the others have defaults.
  std::string required = "{";
  for (const auto& node : entry.schema())
    if (node.required) required += (required.size() > 1 ? ", " : "") + node.key + ": " + valid_value(node);
  try {
    EXPECT_NE(read_section(entry, required + "}"), nullptr);
  } catch (const std::exception& e) {
    ADD_FAILURE() << required << "}: " << e.what();
  }
}

TEST(InteractionRegistries, EachSchemaDeclaresExactlyTheKeysItsParserReads) {
  for (const auto* e : environment_registry().entries()) expect_schema_is_what_parse_reads(*e);
  for (const auto* e : operator_registry().entries()) expect_schema_is_what_parse_reads(*e);
  for (const auto* e : bilateral_registry().entries()) expect_schema_is_what_parse_reads(*e);
}

// The check itself: a parser reading a key its schema lacks, and a schema key no parser reads.
TEST(InteractionRegistries, TheSchemaCheckCatchesAMismatch) {
  OperatorEntry reads_more = *operator_registry().find("hand");
  reads_more.parse = [](config::Fields& f, const SectionContext&) -> std::shared_ptr<const config::ComponentSettings> {
    f.number("tremor_hz", 8.0);
    return std::make_shared<HandSettings>();
  };
  EXPECT_THROW(read_section(reads_more, "{}"), std::logic_error);
  OperatorEntry declares_more = *operator_registry().find("hand");
  declares_more.parse = [](config::Fields&, const SectionContext&) -> std::shared_ptr<const config::ComponentSettings> {
    return std::make_shared<HandSettings>();
  };
  EXPECT_THROW(read_section(declares_more, "{mass_kg: 1}"), config::ScenarioError);
}

TEST(InteractionRegistries, FreeSpaceTouchesNothing) {
  const auto model = robots::make_robot_model("phantom_omni");
  const JointVector q0 = JointVector::Zero(3);
  auto env = environment_registry().find("free_space")->build(config::ComponentSettings{}, {*model, q0, 1e-3, "test"});
  for (const Vector3& x : {Vector3(0, 0, 0), Vector3(0.1, -0.2, 0.3)}) {
    EXPECT_EQ(env->force(x, Vector3(1, 1, 1)), Vector3::Zero());
    EXPECT_EQ(env->penetration_m(x), 0.0);
  }
  EXPECT_EQ(env->stiffness_n_per_m(), 0.0);
  nlohmann::json j;
  env->report(j);
  EXPECT_EQ(j["type"], "free_space");
}

}  // namespace
}  // namespace teleop::interaction
