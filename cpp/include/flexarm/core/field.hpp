// One row of the description table (core/describe.hpp): a scenario key's kind, range rule, unit,
// profile and description. Its own header so a component can declare the rows of its keys
// (control/registry.hpp) without the table.
#pragma once

#include "parameters.hpp"

namespace flexarm {

/// How a key's value is written in a scenario file.
enum class Kind {
    number,           ///< double
    integer,          ///< long long, a whole number of magnitude <= 2^53
    bounds,           ///< [min, max] pair of doubles
    list,             ///< list of doubles
    state,            ///< [q, q_dot, theta, theta_dot]
    choice,           ///< one of a few strings (Field::choices, '|'-separated)
    number_or_plant,  ///< a number, or the string "plant" (std::optional<double>, empty = "plant")
    text,             ///< free string (name, description)
};

/// The range rule of a number (of each entry of a list; of the min of a [min, max] pair).
enum class Rule { any, positive, nonnegative };

/// One row of the table.
struct Field {
    const char* section;  ///< "" for the top-level keys name and description
    const char* key;
    Kind kind;
    Rule rule;
    const char* unit;
    bool core;            ///< "x-profile": "core": run by the C++ core and the Python package only
    const char* choices;  ///< Kind::choice: the allowed strings, '|'-separated
    const char* doc;
};

/// A number key a controller kind adds to [controller] (control/registry.hpp): its row and its field.
struct ControllerKeyRow {
    Field field;
    double ControllerParameters::*member;
};

}  // namespace flexarm
