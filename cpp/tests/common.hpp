// Helpers shared by the gtest files: spec/ paths and JSON loading.
#pragma once

#include <fstream>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <string>

#include <nlohmann/json.hpp>

#include "flexarm/flexarm.hpp"
#include "scenario_input.hpp"
#include "scenario_json.hpp"

namespace flexarm::test {

inline std::string spec_path(const std::string& rel) { return std::string(FLEXARM_SPEC_DIR) + "/" + rel; }

inline nlohmann::json read_json(const std::string& rel) {
    std::ifstream in(spec_path(rel));
    return nlohmann::json::parse(in);
}

inline Scenario load_scenario(const std::string& name) {
    Scenario sc;
    cli::apply_document(read_json("scenarios/json/" + name + ".json"), sc);
    sc.validate();
    return sc;
}

/// A shipped scenario of spec/scenarios/core (TOML), read as the CLI reads it.
inline Scenario load_core_scenario(const std::string& name) {
    const std::string path = spec_path("scenarios/core/" + name + ".toml");
    Scenario sc;
    cli::apply_document(cli::parse_document(cli::read_file_capped(path, path), cli::FileKind::toml, path), sc);
    sc.validate();
    return sc;
}

constexpr double kPi = 3.14159265358979323846;

/// Column `name` of a trace (an error naming it when it is missing).
inline const Column& col(const Trace& tr, const std::string& name) {
    const Column* c = tr.column(name);
    if (!c) throw std::runtime_error("no column " + name);
    return *c;
}
inline const Column& col(const Result& r, const std::string& name) { return col(r.trace, name); }

/// The Quanser link, spec/scenarios/core/quanser_flexible_link.toml.
inline Scenario quanser_link() { return load_core_scenario("quanser_flexible_link"); }

/// Runs `sc` and expects it refused with a ValidationError naming `key` (and whose message holds `text`).
inline void expect_rule(const Scenario& sc, const std::string& key, const std::string& text = "") {
    try {
        (void)simulate(sc);
        ADD_FAILURE() << "ran; expected an error of " << key;
    } catch (const ValidationError& e) {
        EXPECT_EQ(e.key(), key);
        if (!text.empty()) {
            EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
        }
    }
}

}  // namespace flexarm::test
