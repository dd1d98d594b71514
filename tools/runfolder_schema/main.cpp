// teleop_runfolder_schema: prints the run folder's schema (common/runfolder/schema.hpp).
//   teleop_runfolder_schema                        JSON: CSV columns per kind, law columns, loop.json fields
//   teleop_runfolder_schema --markdown             the tables of docs/summary.md
//   teleop_runfolder_schema --update-doc docs/summary.md   rewrites those tables in place
#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "control/laws/law_registry.hpp"
#include "runfolder/schema.hpp"

int main(int argc, char** argv) {
  bool markdown = false;
  std::string doc;
  CLI::App app{"Prints the run folder's schema (every CSV column and loop.json field with its unit) as JSON, "
               "or as the markdown tables of docs/summary.md.",
               "teleop_runfolder_schema"};
  app.add_flag("--markdown", markdown, "print the markdown tables instead of JSON");
  app.add_option("--update-doc", doc, "replace the generated tables in this markdown file (between its markers)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  namespace rf = teleop::runfolder;
  const auto laws = teleop::control::law_columns();  // each registered law's own columns
  if (doc.empty()) {
    std::cout << (markdown ? rf::markdown_tables(laws) + "\n" : rf::to_json_text(laws));
    return 0;
  }
  std::ifstream in(doc);
  if (!in) {
    std::cerr << "teleop_runfolder_schema: " << doc << ": cannot read" << std::endl;
    return 2;
  }
  std::stringstream text;
  text << in.rdbuf();
  try {
    const std::string updated = rf::with_markdown_tables(text.str(), laws);
    in.close();
    std::ofstream(doc) << updated;
  } catch (const std::invalid_argument& e) {
    std::cerr << "teleop_runfolder_schema: " << doc << ": " << e.what() << std::endl;
    return 2;
  }
  return 0;
}
