// The trace: one column per recorded signal, one entry per sample t_k = k dt. The recorder picks
// the columns from the signal registry once (profile columns first), allocates every column before
// the run, and copies slots into columns at each sample.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <string>
#include <vector>

#include <cstdio>

#include "../core/error.hpp"
#include "../core/parameters.hpp"
#include "signals.hpp"

namespace flexarm {

/// The most values a trace holds (spec/CLI.md "trace size"): 10,000,001 samples of the one-joint
/// profile's 13 columns, about 1.04 GB of doubles.
constexpr long long kMaxTraceValues = kMaxSamples * 13;

namespace detail {
/// 1234567 => "1,234,567".
inline std::string with_commas(long long v) {
    std::string digits = std::to_string(v < 0 ? -v : v), out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return (v < 0 ? "-" : "") + out;
}
}  // namespace detail

/// The trace-size rule with a run's real columns: `rows` kept samples of `columns` columns at the
/// stride `every` hold at most kMaxTraceValues values, else a ValidationError of sim.t_final naming
/// the sim.record_every that fits (the same words as the Python tool's).
inline void check_trace_size(long long rows, long long columns, long long every) {
    if (rows <= 0 || columns <= 0 || rows <= kMaxTraceValues / columns) return;
    const double values = static_cast<double>(rows) * static_cast<double>(columns);
    const long long need = static_cast<long long>(std::ceil(values * static_cast<double>(every) / static_cast<double>(kMaxTraceValues))) + 1;
    char gb[32];
    std::snprintf(gb, sizeof gb, "%.3g", values * 8.0 / 1e9);
    throw ValidationError("sim.t_final", "the trace would hold " + detail::with_commas(rows) + " samples of " + std::to_string(columns) +
                                             " columns (" + gb + " GB); at most " + detail::with_commas(kMaxTraceValues) +
                                             " values are recorded: shorten sim.t_final, raise sim.dt or keep every k-th sample with "
                                             "sim.record_every = " + std::to_string(need));
}

/// Recorded columns of a run.
struct Trace {
    std::vector<std::string> names;
    std::vector<std::string> units;
    std::vector<std::vector<double>> data;  ///< data[j][k]: column j at sample k

    std::size_t size() const { return data.empty() ? 0 : data[0].size(); }
    /// Column `name`, or nullptr.
    const std::vector<double>* column(const std::string& name) const {
        for (std::size_t j = 0; j < names.size(); ++j)
            if (names[j] == name) return &data[j];
        return nullptr;
    }
    std::vector<double>* column(const std::string& name) {
        return const_cast<std::vector<double>*>(static_cast<const Trace&>(*this).column(name));
    }
    /// The columns of the one-joint profile, in spec/CLI.md's order.
    static const std::vector<std::string>& columns() { return profile_columns(); }
    /// The profile columns' data, in the order of columns().
    std::vector<const std::vector<double>*> column_data() const {
        std::vector<const std::vector<double>*> out;
        for (const auto& n : columns()) out.push_back(column(n));
        return out;
    }
};

/// Running figures of one recorded column over every sample, also those the trace skips.
struct ColumnFigures {
    double sum_sq{0.0};   ///< sum of v^2
    double sum{0.0};      ///< sum of v
    double max_abs{0.0};  ///< max |v|
};

/// Copies signal slots into the trace, keeping every `every`-th sample (t_0, t_e, t_2e, ...) and
/// always the last one. The figures of tracked columns (track(), track_difference()) are taken over
/// every sample, so a summary is the same whatever the stride.
class Recorder {
public:
    /// Chooses the columns: the profile's first, then every other registered signal.
    /// `samples`: how many samples the run may take (N + 1); `every`: the stride, >= 1.
    Recorder(const SignalLayout& layout, std::size_t samples, long long every = 1)
        : every_(every < 1 ? 1 : static_cast<std::size_t>(every)) {
        std::vector<bool> taken(layout.size(), false);
        for (const auto& n : profile_columns()) {
            const std::size_t i = layout.find(n);
            if (i < layout.size()) {
                slots_.push_back(i);
                taken[i] = true;
            }
        }
        for (std::size_t i = 0; i < layout.size(); ++i)
            if (!taken[i]) slots_.push_back(i);
        const std::size_t rows = recorded_rows(samples, every_);
        check_trace_size(static_cast<long long>(rows), static_cast<long long>(slots_.size()), static_cast<long long>(every_));
        for (std::size_t i : slots_) {
            trace_.names.push_back(layout.names()[i]);
            trace_.units.push_back(layout.units()[i]);
            trace_.data.emplace_back(rows, 0.0);
        }
        for (auto& col : trace_.data) columns_.push_back(col.data());
        last_.assign(slots_.size(), 0.0);
    }

    /// Rows a trace of `samples` samples keeps at stride `every`: t_0, t_e, ... and the last sample.
    static std::size_t recorded_rows(std::size_t samples, std::size_t every) {
        if (samples == 0) return 0;
        return (samples - 1) / every + 1 + ((samples - 1) % every != 0 ? 1 : 0);
    }

    /// Signal `name`'s running figures (ColumnFigures) from now on; returns its index for figures().
    /// A name not in the layout is tracked as always 0.
    std::size_t track(const SignalLayout& layout, const std::string& name) {
        const std::size_t i = layout.find(name);
        tracked_.push_back(i < layout.size() ? i : kAbsent);
        figures_.emplace_back();
        return figures_.size() - 1;
    }
    /// The running max |a - b| of two signals; returns its index for max_difference().
    std::size_t track_difference(const SignalLayout& layout, const std::string& a, const std::string& b) {
        pairs_.push_back({layout.find(a), layout.find(b)});
        max_diff_.push_back(0.0);
        return max_diff_.size() - 1;
    }

    /// (k, signal buffer) => sample k: its figures, and trace row k / every when k is on the stride.
    void record(std::size_t k, const double* sig) {
        const std::size_t n = slots_.size();
        const std::size_t* slot = slots_.data();
        for (std::size_t t = 0; t < tracked_.size(); ++t) {
            const std::size_t i = tracked_[t];
            if (i == kAbsent) continue;
            const double v = sig[i];
            ColumnFigures& f = figures_[t];
            f.sum_sq += v * v;
            f.sum += v;
            f.max_abs = std::max(f.max_abs, std::fabs(v));
        }
        for (std::size_t p = 0; p < pairs_.size(); ++p)
            max_diff_[p] = std::max(max_diff_[p], std::fabs(sig[pairs_[p].first] - sig[pairs_[p].second]));
        ++samples_;
        if (every_ == 1) {
            double* const* col = columns_.data();
            for (std::size_t j = 0; j < n; ++j) col[j][k] = sig[slot[j]];
            return;
        }
        for (std::size_t j = 0; j < n; ++j) last_[j] = sig[slot[j]];
        if (k % every_ == 0) {
            double* const* col = columns_.data();
            for (std::size_t j = 0; j < n; ++j) col[j][k / every_] = last_[j];
        }
    }

    /// Samples recorded so far (every one, also those the trace skips).
    std::size_t samples() const { return samples_; }
    const ColumnFigures& figures(std::size_t index) const { return figures_[index]; }
    double max_difference(std::size_t index) const { return max_diff_[index]; }

    /// Keeps the rows of the first `samples` samples and hands the trace over.
    Trace finish(std::size_t samples) {
        if (every_ == 1) {
            for (auto& col : trace_.data) col.resize(samples);
            return std::move(trace_);
        }
        const std::size_t rows = samples == 0 ? 0 : (samples - 1) / every_ + 1;
        const bool tail = samples > 0 && (samples - 1) % every_ != 0;
        for (std::size_t j = 0; j < trace_.data.size(); ++j) {
            auto& col = trace_.data[j];
            col.resize(rows);
            if (tail) col.push_back(last_[j]);
        }
        return std::move(trace_);
    }

private:
    static constexpr std::size_t kAbsent = static_cast<std::size_t>(-1);
    std::size_t every_;
    std::vector<std::size_t> slots_;
    std::vector<double*> columns_;  ///< trace_.data[j].data(), fixed before the run
    Trace trace_;
    std::vector<double> last_;       ///< the latest sample's row (every_ > 1)
    std::size_t samples_{0};
    std::vector<std::size_t> tracked_;
    std::vector<ColumnFigures> figures_;
    std::vector<std::pair<std::size_t, std::size_t>> pairs_;
    std::vector<double> max_diff_;
};

}  // namespace flexarm
