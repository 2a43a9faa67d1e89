// The trace: one column per recorded signal, one entry per sample t_k = k dt. The recorder picks
// the columns from the signal registry once (profile columns first), allocates one block for every
// column before the run (the memory the Python package hands to numpy as it is: no copy), and
// copies slots into columns at each sample.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <stdexcept>
#include <utility>
#include <string>
#include <vector>

#include <cstdio>

#if defined(__linux__)
#include <sys/mman.h>
#endif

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

namespace detail {
/// Blocks this large are mapped on their own, aligned to 2 MiB and marked for transparent huge
/// pages: a trace of millions of values then costs a few page faults instead of one per 4 KiB
/// page (the faults on freshly mapped memory were about 40 % of a traced run). Smaller blocks
/// come from calloc.
constexpr std::size_t kHugeBlockBytes = std::size_t{1} << 20;
constexpr std::size_t kHugePage = std::size_t{2} << 20;

/// A zeroed block of n doubles, freed when the last owner lets go.
inline std::shared_ptr<double> zeroed_block(std::size_t n) {
    const std::size_t bytes = std::max<std::size_t>(n, 1) * sizeof(double);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes >= kHugeBlockBytes) {
        const std::size_t span = (bytes + kHugePage - 1) / kHugePage * kHugePage;
        const std::size_t mapped = span + kHugePage;  // room to start on a 2 MiB boundary
        void* m = ::mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (m != MAP_FAILED) {
            auto* base = static_cast<char*>(m);
            const auto addr = reinterpret_cast<std::uintptr_t>(base);
            char* start = base + ((kHugePage - addr % kHugePage) % kHugePage);
            ::madvise(start, span, MADV_HUGEPAGE);  // advice only: without huge pages it still works
            return std::shared_ptr<double>(reinterpret_cast<double*>(start), [base, mapped](double*) { ::munmap(base, mapped); });
        }
    }
#endif
    void* p = std::calloc(std::max<std::size_t>(n, 1), sizeof(double));
    if (p == nullptr) throw std::bad_alloc();
    return std::shared_ptr<double>(static_cast<double*>(p), [](double* q) { std::free(q); });
}
}  // namespace detail

/// One column of a trace: size() doubles inside a block that the trace's columns share (and that
/// a numpy array made from the column keeps alive). Reads like a std::vector<double>.
class Column {
public:
    Column() = default;
    /// A column of its own holding `values` (a column computed after a run).
    explicit Column(const std::vector<double>& values) : block_(detail::zeroed_block(values.size())), data_(block_.get()), size_(values.size()) {
        std::copy(values.begin(), values.end(), data_);
    }
    /// `size` doubles at `data`, inside `block`.
    Column(std::shared_ptr<double> block, double* data, std::size_t size) : block_(std::move(block)), data_(data), size_(size) {}

    std::size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    double* data() { return data_; }
    const double* data() const { return data_; }
    double& operator[](std::size_t k) { return data_[k]; }
    double operator[](std::size_t k) const { return data_[k]; }
    /// Value k, or std::out_of_range past the end.
    double at(std::size_t k) const {
        if (k >= size_) throw std::out_of_range("trace column: row " + std::to_string(k) + " of " + std::to_string(size_));
        return data_[k];
    }
    double front() const { return data_[0]; }
    double back() const { return data_[size_ - 1]; }
    const double* begin() const { return data_; }
    const double* end() const { return data_ + size_; }
    double* begin() { return data_; }
    double* end() { return data_ + size_; }
    /// The block the column lies in (shared by the trace's columns).
    const std::shared_ptr<double>& owner() const { return block_; }
    /// Keeps the first n values (n <= size()).
    void shrink(std::size_t n) { size_ = std::min(size_, n); }

private:
    std::shared_ptr<double> block_;
    double* data_{nullptr};
    std::size_t size_{0};
};

/// Recorded columns of a run. Copies of a trace share its columns' memory.
struct Trace {
    std::vector<std::string> names;
    std::vector<std::string> units;
    std::vector<Column> data;  ///< data[j][k]: column j at sample k

    std::size_t size() const { return data.empty() ? 0 : data[0].size(); }
    /// Column `name`, or nullptr.
    const Column* column(const std::string& name) const {
        for (std::size_t j = 0; j < names.size(); ++j)
            if (names[j] == name) return &data[j];
        return nullptr;
    }
    Column* column(const std::string& name) {
        return const_cast<Column*>(static_cast<const Trace&>(*this).column(name));
    }
    /// The columns of the one-joint profile, in spec/CLI.md's order.
    static const std::vector<std::string>& columns() { return profile_columns(); }
    /// The profile columns' data, in the order of columns().
    std::vector<const Column*> column_data() const {
        std::vector<const Column*> out;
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
        // one block, column after column, each written once where it stays
        const std::shared_ptr<double> block = detail::zeroed_block(rows * slots_.size());
        for (std::size_t j = 0; j < slots_.size(); ++j) {
            const std::size_t i = slots_[j];
            trace_.names.push_back(layout.names()[i]);
            trace_.units.push_back(layout.units()[i]);
            trace_.data.emplace_back(block, block.get() + j * rows, rows);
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
            for (auto& col : trace_.data) col.shrink(samples);
            return std::move(trace_);
        }
        const std::size_t rows = samples == 0 ? 0 : (samples - 1) / every_ + 1;
        const bool tail = samples > 0 && (samples - 1) % every_ != 0;
        for (std::size_t j = 0; j < trace_.data.size(); ++j) {
            auto& col = trace_.data[j];
            // the tail row is the slot after the kept rows: recorded_rows() counted it in
            if (tail) col[rows] = last_[j];
            col.shrink(rows + (tail ? 1 : 0));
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
