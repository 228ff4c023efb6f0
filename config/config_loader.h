#pragma once

#include <span>
#include <string>

#include "config/config.h"
#include "config/config_error.h"

namespace stepguard {

// Reads a configuration file. Keys the file leaves out keep their defaults; an empty file
// gives Config{}. Throws ConfigError listing every issue of the file: unreadable file,
// YAML syntax, unknown sections and keys, wrong types, out-of-range values and broken
// cross-parameter rules, each at its line and column.
Config load_config_file(const std::string& path);

// The same over a base: keys the file leaves out keep the base's values, so files layer
// (a site config, then a trained overlay written by `stepguard train`).
Config load_config_file(const std::string& path, const Config& base);

// The same for YAML text; source_name is the file name the issues carry.
Config parse_config(const std::string& yaml_text, const std::string& source_name);
Config parse_config(const std::string& yaml_text, const std::string& source_name,
                    const Config& base);

// Applies one command-line assignment "section.name=value" (`--set`), checking the value
// with the same declaration as the file. Issues carry the file "command line" and no
// position. Cross-parameter rules are not checked here, since one --set may only make
// sense with the next: call validate() once all of them are applied.
void apply_override(Config& config, const std::string& assignment);

// Applies several assignments, collecting the issues of all of them, then validates the
// result; throws ConfigError listing every issue.
void apply_overrides(Config& config, std::span<const std::string> assignments);

// Checks every value against its declaration and the cross-parameter rules, for a Config
// changed after loading (overrides) or built in code. Issues carry source_name and no
// position.
void validate(const Config& config, const std::string& source_name);

}  // namespace stepguard
