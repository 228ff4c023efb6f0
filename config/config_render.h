#pragma once

#include <string>

namespace stepguard {

// The full default configuration as commented YAML, rendered from the parameter
// declarations: config/stepguard.yaml is this text (a unit test keeps them equal), and
// `stepguard check-config --print-defaults` prints it.
std::string render_default_yaml();

// The reference of every key as Markdown tables (docs/configuration.md is this text).
std::string render_reference_markdown();

// The stepguard.yaml(5) manual page in roff (docs/stepguard.yaml.5 is this text): every
// key with its description, type, default and range, and the rules between keys.
std::string render_manual_page();

}  // namespace stepguard
