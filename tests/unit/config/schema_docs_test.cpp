// docs/scenario.md against the scenario schema (config/schema.hpp), both ways: every key of the
// schema is documented in its section's table, every documented key is in the schema there, and a
// row's default cell says what the schema says (required, or its default value), and names every
// name of an enumeration.
//
// A section heading of the docs maps to schema places (kSections): a root path, and the variant
// (service kind, law, reference space) its keys belong to. A key goes to the matching section with
// the deepest root, so `control.law` is the controller's while `control.design` is a law's.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "config/schema.hpp"

namespace teleop::config::schema {
namespace {

// ------------------------------------------------------------------------ the docs' tables

struct Row {
  std::string heading;
  int line = 0;
  std::vector<std::string> keys;      ///< dotted, relative to the section's root
  std::vector<std::string> defaults;  ///< the default cell's text for each key
  std::string text;                   ///< the whole row
};

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') {
      cells.push_back(trim(cell));
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  return cells;
}

/// The backticked keys of a key cell; a later key without a dot takes the first key's prefix
/// (`reference.center_m`, `radius_m` is reference.center_m and reference.radius_m).
std::vector<std::string> keys_of(const std::string& cell) {
  std::vector<std::string> keys;
  for (auto open = cell.find('`'); open != std::string::npos; open = cell.find('`', open + 1)) {
    const auto close = cell.find('`', open + 1);
    if (close == std::string::npos) break;
    keys.push_back(cell.substr(open + 1, close - open - 1));
    open = close;
  }
  if (keys.empty()) return keys;
  const auto dot = keys.front().rfind('.');
  const std::string prefix = dot == std::string::npos ? "" : keys.front().substr(0, dot + 1);
  for (auto& k : keys)
    if (k.find('.') == std::string::npos && &k != &keys.front()) k = prefix + k;
  return keys;
}

/// `cell` split at the commas outside brackets and backticks, if it has one part per key; else
/// the whole cell for each key.
std::vector<std::string> defaults_of(const std::string& cell, std::size_t keys) {
  std::vector<std::string> parts(1);
  int depth = 0;
  bool code = false;
  for (char c : cell) {
    if (c == '`') code = !code;
    if (!code && (c == '(' || c == '[' || c == '{')) ++depth;
    if (!code && (c == ')' || c == ']' || c == '}')) --depth;
    if (c == ',' && depth == 0 && !code)
      parts.emplace_back();
    else
      parts.back() += c;
  }
  for (auto& p : parts) p = trim(p);
  if (parts.size() != keys) parts.assign(keys, cell);
  return parts;
}

std::vector<Row> read_rows(const std::filesystem::path& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << "cannot read " << file;
  std::vector<Row> rows;
  std::string line, heading;
  bool code = false;
  int number = 0, default_column = -1;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("```", 0) == 0) code = !code;
    if (code) continue;
    if (line.rfind("#", 0) == 0) {
      heading = trim(line.substr(line.find_first_not_of('#')));
      default_column = -1;
      continue;
    }
    if (line.rfind("|", 0) != 0) {
      if (!trim(line).empty()) default_column = -1;  // a table ends at its first other line
      continue;
    }
    const auto cells = cells_of(line);
    if (cells.empty() || cells[0].find_first_not_of("-: ") == std::string::npos) continue;  // |---|
    if (cells[0] == "key") {
      const auto it = std::find(cells.begin(), cells.end(), "default");
      default_column = it == cells.end() ? -1 : static_cast<int>(it - cells.begin());
      EXPECT_NE(default_column, -1) << file << ":" << number << ": a key table without a default column";
      continue;
    }
    if (default_column < 0 || static_cast<int>(cells.size()) <= default_column) continue;
    Row r{heading, number, keys_of(cells[0]), {}, line};
    r.defaults = defaults_of(cells[default_column], r.keys.size());
    rows.push_back(r);
  }
  return rows;
}

// ------------------------------------------------------------------------ the schema's places

/// A node of the tree (not an entries' <name>) with the variants it applies to: each
/// discriminator (by its last name: kind, space, law, ...) and the values it must have.
struct Place {
  const Node* node;
  std::vector<std::string> segments;  ///< its path, split at the dots
  std::map<std::string, std::vector<std::string>> variants;
};

std::vector<std::string> split(const std::string& path) {
  std::vector<std::string> out;
  if (path.empty()) return out;
  std::size_t from = 0;
  for (auto dot = path.find('.'); dot != std::string::npos; from = dot + 1, dot = path.find('.', from))
    out.push_back(path.substr(from, dot - from));
  out.push_back(path.substr(from));
  return out;
}

void collect(const Node& n, const std::map<std::string, std::vector<std::string>>& variants, std::vector<Place>& out) {
  for (const auto& c : n.children) {
    auto v = variants;
    for (const auto& w : c.when)
      if (w.test == When::Test::one_of) v[split(w.key).back()] = w.values;
    if (c.key != "<name>") out.push_back({&c, split(c.path), v});
    collect(c, v, out);
  }
}

bool contains(const Node& outer, const Node* inner) {
  for (const auto& c : outer.children)
    if (&c == inner || contains(c, inner)) return true;
  return false;
}

// ------------------------------------------------------------------------ docs sections

/// How a section's variant must match a place's: its discriminator names this value alone
/// (`kind: plant`), names it among others (a law's keys shared with another law), names it or is
/// unconditioned (the task-space station, the default), or is unconditioned or names several
/// values (the keys common to every service kind).
enum class Match { alone, among, among_or_any, not_alone };

struct Filter {
  std::string discriminator;
  std::string value;
  Match match;
};

struct Section {
  std::string heading;             ///< as in docs/scenario.md, without the #s
  std::vector<std::string> roots;  ///< paths; `*` stands for any one key
  std::vector<Filter> filters;
};

const std::vector<Section> kSections = {
    {"Top level", {""}, {}},
    {"`hosts.<name>`", {"hosts.<name>"}, {}},
    {"`robots.<name>`", {"robots.<name>"}, {}},
    {"`services.<name>`: common keys", {"services.<name>"}, {{"kind", "", Match::not_alone}}},
    {"QoS overrides", {"services.<name>.publish_qos", "services.<name>.*.qos", "services.<name>.feedback.*.qos"}, {}},
    {"`kind: station`",
     {"services.<name>"},
     {{"kind", "station", Match::alone}, {"space", "task", Match::among_or_any}}},
    {"Operator in the loop: `operator`", {"services.<name>.operator"}, {}},
    {"Bilateral feedback: `feedback`", {"services.<name>.feedback"}, {}},
    {"Joint space: `reference.space: joint`",
     {"services.<name>"},
     {{"kind", "station", Match::alone}, {"space", "joint", Match::among}}},
    {"`kind: plant`", {"services.<name>"}, {{"kind", "plant", Match::alone}}},
    {"Contact: `environment`", {"services.<name>.environment"}, {}},
    {"`kind: controller`", {"services.<name>"}, {{"kind", "controller", Match::alone}}},
    {"`law: state_feedback_integral`", {"services.<name>.control"}, {{"law", "state_feedback_integral", Match::among}}},
    {"`law: computed_torque`", {"services.<name>.control"}, {{"law", "computed_torque", Match::among}}},
    {"`law: linearized_integral`", {"services.<name>.control"}, {{"law", "linearized_integral", Match::among}}},
    {"`law: sliding_mode`", {"services.<name>.control"}, {{"law", "sliding_mode", Match::among}}},
    {"`law: kinematic_coupling`", {"services.<name>.control"}, {{"law", "kinematic_coupling", Match::among}}},
    {"`predictor` (optional): delay compensation", {"services.<name>.predictor"}, {}},
    {"`kind: delay_estimator`", {"services.<name>"}, {{"kind", "delay_estimator", Match::alone}}},
    {"Latency injection on a link", {"services.<name>.*.latency", "services.<name>.feedback.*.latency"}, {}},
};

bool matches(const Filter& f, const Place& p) {
  const auto it = p.variants.find(f.discriminator);
  if (it == p.variants.end()) return f.match == Match::among_or_any || f.match == Match::not_alone;
  const auto& values = it->second;
  const bool has = std::find(values.begin(), values.end(), f.value) != values.end();
  switch (f.match) {
    case Match::alone:
      return values.size() == 1 && has;
    case Match::among:
    case Match::among_or_any:
      return has;
    case Match::not_alone:
      return values.size() > 1;
  }
  return false;
}

/// The length of `root` if it is a strict prefix of `segments`, else -1.
int prefix_depth(const std::string& root, const std::vector<std::string>& segments) {
  const auto r = split(root);
  if (r.size() >= segments.size()) return -1;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (r[i] != "*" && r[i] != segments[i]) return -1;
  return static_cast<int>(r.size());
}

struct Assigned {
  const Place* place;
  std::string key;  ///< relative to the section's root
};

/// Each place in the sections whose root is deepest among those that match it.
std::map<std::string, std::vector<Assigned>> assign(const std::vector<Place>& places) {
  std::map<std::string, std::vector<Assigned>> out;
  for (const auto& p : places) {
    int best = -1;
    std::vector<std::pair<const Section*, int>> found;
    for (const auto& s : kSections) {
      if (!std::all_of(s.filters.begin(), s.filters.end(), [&](const Filter& f) { return matches(f, p); })) continue;
      for (const auto& root : s.roots) {
        const int depth = prefix_depth(root, p.segments);
        if (depth < 0) continue;
        if (depth > best) found.clear(), best = depth;
        if (depth == best) found.emplace_back(&s, depth);
      }
    }
    EXPECT_FALSE(found.empty()) << p.node->path << ": no section of docs/scenario.md is for it (kSections)";
    for (const auto& [s, depth] : found) {
      std::string key;
      for (std::size_t i = static_cast<std::size_t>(depth); i < p.segments.size(); ++i)
        key += (key.empty() ? "" : ".") + p.segments[i];
      out[s->heading].push_back({&p, key});
    }
  }
  return out;
}

// ------------------------------------------------------------------------ default cells

bool has_word(const std::string& text, const std::string& word) {
  auto ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  for (auto at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) {
    const bool left = at == 0 || !ident(text[at - 1]);
    const bool right = at + word.size() >= text.size() || !ident(text[at + word.size()]);
    if (left && right) return true;
  }
  return false;
}

bool has_number(const std::string& text, double value) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool starts = std::isdigit(static_cast<unsigned char>(text[i])) &&
                        (i == 0 || (!std::isalnum(static_cast<unsigned char>(text[i - 1])) && text[i - 1] != '.'));
    if (!starts) continue;
    char* end = nullptr;
    const double v = std::strtod(text.c_str() + i, &end);
    if (v == value || v == -value) return true;
    i = static_cast<std::size_t>(end - text.c_str());
  }
  return false;
}

/// What is wrong with `cell` as the default of `n`, or "".
std::string default_problem(const Node& n, const std::string& cell) {
  const bool says_required = has_word(cell, "required");
  if (n.required != says_required)
    return n.required ? "the schema requires it: the default cell must say 'required'"
                      : "the schema does not require it, the default cell says 'required'";
  if (const auto* d = std::get_if<double>(&n.fallback); d && !has_number(cell, *d))
    return "the default cell must state the default " + std::to_string(*d);
  if (const auto* b = std::get_if<bool>(&n.fallback); b && !has_word(cell, *b ? "true" : "false"))
    return std::string("the default cell must state the default ") + (*b ? "true" : "false");
  if (const auto* s = std::get_if<std::string>(&n.fallback); s && !s->empty() && !has_word(cell, *s))
    return "the default cell must state the default " + *s;
  return "";
}

class ScenarioDocs : public ::testing::Test {
 protected:
  void SetUp() override {
    rows_ = read_rows(teleop::test_paths::source_dir() / "docs/scenario.md");
    collect(scenario(), {}, places_);
    assigned_ = assign(places_);
  }

  /// The rows of a section's heading.
  std::vector<const Row*> rows_of(const std::string& heading) const {
    std::vector<const Row*> out;
    for (const auto& r : rows_)
      if (r.heading == heading) out.push_back(&r);
    return out;
  }

  /// The row and key index that document key `i` of `row`: its own, or with a default cell
  /// "as for `<law>`" that law's row of the same key.
  std::pair<const Row*, std::size_t> source_of(const Row& row, std::size_t i) const {
    const std::string& cell = row.defaults[i];
    if (cell.rfind("as for `", 0) != 0) return {&row, i};
    const std::string other = cell.substr(8, cell.find('`', 8) - 8);
    for (const auto& r : rows_)
      if (r.heading.find(other) != std::string::npos)
        for (std::size_t j = 0; j < r.keys.size(); ++j)
          if (r.keys[j] == row.keys[i]) return {&r, j};
    ADD_FAILURE() << "docs/scenario.md:" << row.line << ": " << row.keys[i] << " is 'as for " << other
                  << "', which has no row for it";
    return {&row, i};
  }

  std::vector<Row> rows_;
  std::vector<Place> places_;
  std::map<std::string, std::vector<Assigned>> assigned_;
};

TEST_F(ScenarioDocs, EveryTableIsASectionOfTheSchema) {
  std::set<std::string> headings;
  for (const auto& s : kSections) headings.insert(s.heading);
  for (const auto& r : rows_)
    EXPECT_TRUE(headings.count(r.heading)) << "docs/scenario.md:" << r.line << ": a key table under '" << r.heading
                                           << "', which kSections does not map to the schema";
  for (const auto& s : kSections)
    EXPECT_FALSE(rows_of(s.heading).empty()) << "no key table under '" << s.heading << "'";
}

TEST_F(ScenarioDocs, EveryDocumentedKeyIsInTheSchema) {
  for (const auto& r : rows_)
    for (const auto& key : r.keys) {
      const auto& here = assigned_[r.heading];
      EXPECT_TRUE(std::any_of(here.begin(), here.end(), [&](const Assigned& a) { return a.key == key; }))
          << "docs/scenario.md:" << r.line << ": `" << key << "` (under '" << r.heading
          << "') is not a key of the scenario schema there";
    }
}

TEST_F(ScenarioDocs, EveryKeyOfTheSchemaIsDocumented) {
  for (const auto& [heading, keys] : assigned_) {
    std::set<std::string> documented;
    for (const auto* r : rows_of(heading)) documented.insert(r->keys.begin(), r->keys.end());
    for (const auto& a : keys) {
      // A mapping whose keys are documented in this section needs no row of its own.
      const bool has_own = std::any_of(keys.begin(), keys.end(),
                                       [&](const Assigned& b) { return contains(*a.place->node, b.place->node); });
      if (has_own) continue;
      EXPECT_TRUE(documented.count(a.key)) << a.place->node->path << ": not documented: docs/scenario.md, '" << heading
                                           << "' has no row for `" << a.key << "`";
    }
  }
}

TEST_F(ScenarioDocs, DefaultCellsSayTheSchemasDefaultsAndNames) {
  for (const auto& r : rows_) {
    const auto& here = assigned_[r.heading];
    for (std::size_t i = 0; i < r.keys.size(); ++i) {
      std::set<std::string> checked;  // one check per variant, not per place (a link's qos is at five)
      for (const auto& a : here) {
        const Node& n = *a.place->node;
        if (a.key != r.keys[i] || !checked.insert(n.meaning).second) continue;
        const auto [source, j] = source_of(r, i);
        EXPECT_EQ(default_problem(n, source->defaults[j]), "")
            << "docs/scenario.md:" << source->line << ": `" << r.keys[i] << "` (" << n.path << ")";
        if (n.type != Type::enumeration) continue;
        for (const auto& name : n.names) {
          EXPECT_TRUE(has_word(source->text, name))
              << "docs/scenario.md:" << source->line << ": `" << r.keys[i] << "` does not name '" << name << "'";
        }
      }
    }
  }
}

}  // namespace
}  // namespace teleop::config::schema
