// Trace CSV: seed columns first, shortest round-trip numbers (spec/SEMANTICS.md "Outputs").
#pragma once

#include <charconv>
#include <ostream>
#include <string>

#include "simulate.hpp"

namespace flexarm {

inline void write_trace_csv(std::ostream& os, const Trace& tr) {
    const auto& names = Trace::columns();
    for (std::size_t j = 0; j < names.size(); ++j) os << (j ? "," : "") << names[j];
    os << '\n';
    const auto cols = tr.column_data();
    char buf[32];
    std::string line;
    for (std::size_t k = 0; k < tr.size(); ++k) {
        line.clear();
        for (std::size_t j = 0; j < cols.size(); ++j) {
            if (j) line += ',';
            const auto r = std::to_chars(buf, buf + sizeof buf, (*cols[j])[k]);  // shortest form that reads back exactly
            line.append(buf, r.ptr);
        }
        line += '\n';
        os << line;
    }
}

}  // namespace flexarm
