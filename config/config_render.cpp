#include "config/config_render.h"

#include <string_view>

#include "config/parameters.h"

namespace stepguard {

namespace {

// Section descriptions and key lists come from the same table, in file order.
template <typename PerSection, typename PerKey>
void for_each_section(PerSection per_section, PerKey per_key) {
  for (const SectionSpec& section : sections()) {
    per_section(section);
    for (const ParameterSpec& spec : parameters()) {
      if (spec.section() == section.name)
        per_key(spec);
    }
  }
}

}  // namespace

std::string render_default_yaml() {
  std::string text =
      "# stepguard configuration: every key with its default.\n"
      "#\n"
      "# Rendered from the declarations in config/parameters.cpp; regenerate it with\n"
      "# `stepguard check-config --print-defaults` rather than editing it by hand.\n"
      "# A key left out keeps its default, so a site file needs only the keys it changes;\n"
      "# single keys can be overridden with `--set section.key=value`.\n";
  for_each_section(
      [&](const SectionSpec& section) {
        text +=
            "\n# " + std::string(section.description) + "\n" + std::string(section.name) + ":\n";
      },
      [&](const ParameterSpec& spec) {
        text += "  # " + std::string(spec.description) + " [" + describe_range(spec) + "]\n";
        text += "  " + std::string(spec.name()) + ": " + format_value(spec, spec.default_value()) +
                "\n";
      });
  return text;
}

std::string render_reference_markdown() {
  std::string text =
      "# Configuration reference\n"
      "\n"
      "<!-- Rendered by render_reference_markdown() (config/config_render.cpp) from the\n"
      "     declarations in config/parameters.cpp; a unit test keeps this file equal to it. -->\n"
      "\n"
      "stepguard reads one YAML file of sections (the shipped `config/stepguard.yaml`\n"
      "lists every key with its default). Keys left out keep their defaults. On the\n"
      "command line, `--set section.key=value` overrides one key. Every problem of a file\n"
      "is reported at once as `FILE:LINE:COL: KEY: MESSAGE`.\n"
      "\n"
      "Rules between keys:\n"
      "\n";
  for (const CrossRule& rule : cross_rules()) {
    text += "- `" + std::string(rule.key) + "` " +
            (rule.relation == Relation::kGreater ? "greater than" : "at least") + " `" +
            std::string(rule.other) + "`\n";
  }
  for_each_section(
      [&](const SectionSpec& section) {
        text += "\n## " + std::string(section.name) + "\n\n" + std::string(section.description) +
                "\n\n| Key | Type | Unit | Default | Range | Description |\n"
                "|---|---|---|---|---|---|\n";
      },
      [&](const ParameterSpec& spec) {
        const bool numeric = spec.type == ParamType::kReal || spec.type == ParamType::kInteger;
        std::string range = spec.type == ParamType::kEnum ? describe_range(spec) : "";
        if (numeric)
          range = format_number(spec.min) + " .. " + format_number(spec.max);
        text += "| `" + std::string(spec.key) + "` | " + std::string(to_string(spec.type)) + " | " +
                std::string(spec.unit) + " | `" + format_value(spec, spec.default_value()) +
                "` | " + range + " | " + std::string(spec.description) + " |\n";
      });
  return text;
}

}  // namespace stepguard
