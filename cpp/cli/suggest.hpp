// "did you mean X?" for a misspelt key, scenario name or command: the choice Python's
// difflib.get_close_matches(word, choices, n=1, cutoff=0.6) makes, so that both tools suggest the
// same word (SequenceMatcher's ratio 2M/T over its matching blocks, no junk; the best ratio wins,
// a tie goes to the greater choice).
#pragma once

#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace flexarm::cli {

namespace suggest_detail {

/// difflib's find_longest_match without junk: the longest common block of a[alo, ahi) and
/// b[blo, bhi), the first one found scanning a, then b (so the earliest in a, then in b).
inline std::tuple<std::size_t, std::size_t, std::size_t> longest_match(const std::string& a, const std::string& b, std::size_t alo,
                                                                       std::size_t ahi, std::size_t blo, std::size_t bhi) {
    std::size_t besti = alo, bestj = blo, bestsize = 0;
    std::vector<std::size_t> len(b.size() + 1, 0), next(b.size() + 1, 0);
    for (std::size_t i = alo; i < ahi; ++i) {
        std::fill(next.begin(), next.end(), 0);
        for (std::size_t j = blo; j < bhi; ++j) {
            if (a[i] != b[j]) continue;
            const std::size_t k = (j > blo ? len[j - 1] : 0) + 1;
            next[j] = k;
            if (k > bestsize) besti = i + 1 - k, bestj = j + 1 - k, bestsize = k;
        }
        std::swap(len, next);
    }
    return {besti, bestj, bestsize};
}

/// The characters of the matching blocks (SequenceMatcher.get_matching_blocks, summed).
inline std::size_t matches(const std::string& a, const std::string& b, std::size_t alo, std::size_t ahi, std::size_t blo, std::size_t bhi) {
    const auto [i, j, k] = longest_match(a, b, alo, ahi, blo, bhi);
    if (k == 0) return 0;
    std::size_t m = k;
    if (alo < i && blo < j) m += matches(a, b, alo, i, blo, j);
    if (i + k < ahi && j + k < bhi) m += matches(a, b, i + k, ahi, j + k, bhi);
    return m;
}

}  // namespace suggest_detail

/// SequenceMatcher(None, a, b).ratio().
inline double similarity(const std::string& a, const std::string& b) {
    const std::size_t total = a.size() + b.size();
    return total == 0 ? 1.0 : 2.0 * static_cast<double>(suggest_detail::matches(a, b, 0, a.size(), 0, b.size())) / static_cast<double>(total);
}

/// The one of `choices` closest to a misspelt `word`, or none when none is close (ratio < 0.6).
inline std::optional<std::string> closest(const std::string& word, const std::vector<std::string>& choices) {
    std::optional<std::string> best;
    double best_score = 0.0;
    for (const auto& c : choices) {
        const double score = similarity(c, word);  // difflib sets the choice as its first sequence
        if (score < 0.6) continue;
        if (!best || score > best_score || (score == best_score && c > *best)) best = c, best_score = score;
    }
    return best;
}

/// " (did you mean X?)" for the closest of `choices` to `word`, else "".
inline std::string did_you_mean(const std::string& word, const std::vector<std::string>& choices) {
    const auto c = closest(word, choices);
    return c ? " (did you mean " + *c + "?)" : "";
}

}  // namespace flexarm::cli
