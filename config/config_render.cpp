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

// Text for a roff text line: backslashes are printed (\e), every '-' is a minus (\-, so
// keys, options and negative numbers copy and search as typed), `code` in a description
// (as in "Where the frames of `stepguard run` come from.") is set in bold, and a line
// that would start with a control character ('.' or '\'') starts with a zero-width \&.
std::string roff(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 8);
  bool in_code = false;
  for (const char c : text) {
    if (c == '\\')
      out += "\\e";
    else if (c == '-')
      out += "\\-";
    else if (c == '`') {
      in_code = !in_code;
      out += in_code ? "\\fB" : "\\fR";
    } else {
      out += c;
    }
  }
  if (in_code)
    out += "\\fR";  // an unpaired backtick: end the bold at the end of the text
  if (!out.empty() && (out.front() == '.' || out.front() == '\''))
    out.insert(0, "\\&");
  return out;
}

// "bold" inside a text line (font escapes, not the .B macro: a macro argument would lose
// the double quotes of a string default such as "default").
std::string bold(std::string_view text) {
  return "\\fB" + roff(text) + "\\fR";
}

// What a key takes, after its description: its type, default and range.
std::string value_line(const ParameterSpec& spec) {
  std::string line = "Type: " + std::string(to_string(spec.type)) +
                     "; default: " + bold(format_value(spec, spec.default_value()));
  switch (spec.type) {
    case ParamType::kReal:
    case ParamType::kInteger:
      line += "; range " + roff(format_number(spec.min)) + " .. " + roff(format_number(spec.max));
      if (!spec.unit.empty())
        line += " " + roff(spec.unit);
      break;
    case ParamType::kEnum:
      line += "; " + roff(describe_range(spec));  // "one of: a, b, c"
      break;
    case ParamType::kBoolean:
    case ParamType::kPath:
    case ParamType::kText:
      break;  // the type says it all
  }
  return line + ".";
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

std::string render_manual_page() {
  std::string text =
      ".\\\" Rendered by render_manual_page() (config/config_render.cpp) from the\n"
      ".\\\" declarations in config/parameters.cpp; a unit test keeps this file equal to it.\n"
      ".\\\" Regenerate with: stepguard check-config --print-man > docs/stepguard.yaml.5\n"
      ".TH STEPGUARD.YAML 5 \"\" \"stepguard " STEPGUARD_VERSION
      "\" \"File Formats\"\n"
      ".SH NAME\n"
      "stepguard.yaml \\- configuration of the stepguard drop\\-off warning service\n"
      ".SH SYNOPSIS\n"
      ".I /etc/stepguard/stepguard.yaml\n"
      ".SH DESCRIPTION\n"
      ".BR stepguard (1)\n"
      "reads one YAML file of sections, each a mapping of keys to values.\n"
      "The shipped file lists every key with its default; a key left out keeps\n"
      "its default, so a site file needs only the keys it changes.\n"
      "Files given with repeated\n"
      ".B \\-c\n"
      "options are layered, keys of later files winning, and\n"
      ".BI \\-\\-set \" section.key=value\"\n"
      "overrides a single key after them.\n"
      ".PP\n"
      "Every problem of a file is reported at once, each as\n"
      ".IB FILE : LINE : COLUMN : \" KEY\" : \" PROBLEM\" ,\n"
      "and a file with a problem is not used: the service does not start, or on\n"
      "a reload (SIGHUP) keeps the configuration it runs with.\n"
      "Check a file without starting anything with\n"
      ".BR \"stepguard check\\-config\" \" \\fIFILE\\fP.\"\n"
      ".PP\n"
      "Numbers are plain YAML scalars: a real may be written as 38 or 38.0, an\n"
      "integer takes no decimal point, and a quoted number is a string, refused\n"
      "where a number is expected.\n"
      "Booleans are\n"
      ".B true\n"
      "or\n"
      ".B false\n"
      "(not yes, no, on or off).\n"
      "Paths and texts may be quoted; an enum is one of the names listed.\n"
      ".SS Rules between keys\n"
      "Beyond its own range, a key must relate to another as follows:\n";
  for (const CrossRule& rule : cross_rules()) {
    text += ".IP \\(bu 2\n" + bold(rule.key) + " " +
            (rule.relation == Relation::kGreater ? "greater than" : "at least") + " " +
            bold(rule.other) + "\n";
  }
  text += ".SH KEYS\n";
  for_each_section(
      [&](const SectionSpec& section) {
        text += ".SS " + roff(section.name) + "\n" + roff(section.description) + "\n";
      },
      [&](const ParameterSpec& spec) {
        text += ".TP\n.B " + roff(spec.key) + "\n" + roff(spec.description) + ".\n.br\n" +
                value_line(spec) + "\n";
      });
  text +=
      ".SH FILES\n"
      ".TP\n"
      ".I /etc/stepguard/stepguard.yaml\n"
      "The configuration\n"
      ".B stepguard run\n"
      "reads when no\n"
      ".B \\-c\n"
      "is given: the service's.\n"
      "The package ships it with every default and keeps local changes to it\n"
      "as a conffile.\n"
      ".SH EXAMPLES\n"
      "A site file for two V4L2 cameras, the motors on lines 17, 18 and 27 of\n"
      "the first GPIO chip, layered over the shipped file with\n"
      ".BR \"\\-c \\%/etc/stepguard/stepguard.yaml \\-c site.yaml\" :\n"
      ".PP\n"
      ".RS\n"
      ".EX\n"
      "source:\n"
      "  type: v4l2\n"
      "  calibration_file: /etc/stepguard/stereo.yaml\n"
      "camera:\n"
      "  left_device: /dev/v4l/by\\-id/usb\\-rig_left\\-video\\-index0\n"
      "  right_device: /dev/v4l/by\\-id/usb\\-rig_right\\-video\\-index0\n"
      "mount:\n"
      "  camera_height_m: 0.85\n"
      "  tilt_deg: 35.0\n"
      "haptics:\n"
      "  left_line: 17\n"
      "  centre_line: 18\n"
      "  right_line: 27\n"
      ".EE\n"
      ".RE\n"
      ".SH SEE ALSO\n"
      ".BR stepguard (1)\n";
  return text;
}

}  // namespace stepguard
