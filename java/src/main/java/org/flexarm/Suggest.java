package org.flexarm;

import java.util.List;
import java.util.Optional;

/**
 * "did you mean X?" for a misspelt key, scenario name or command: the choice Python's
 * {@code difflib.get_close_matches(word, choices, n=1, cutoff=0.6)} makes, so that every tool
 * suggests the same word (SequenceMatcher's ratio 2M/T over its matching blocks, no junk; the
 * best ratio wins, a tie goes to the greater choice).
 */
final class Suggest {
    private Suggest() {
    }

    /** difflib's find_longest_match without junk: {i, j, size}, the earliest block in a, then in b. */
    private static int[] longestMatch(String a, String b, int alo, int ahi, int blo, int bhi) {
        int besti = alo;
        int bestj = blo;
        int bestsize = 0;
        int[] len = new int[b.length() + 1];
        for (int i = alo; i < ahi; i++) {
            int[] next = new int[b.length() + 1];
            for (int j = blo; j < bhi; j++) {
                if (a.charAt(i) != b.charAt(j)) {
                    continue;
                }
                int k = (j > blo ? len[j - 1] : 0) + 1;
                next[j] = k;
                if (k > bestsize) {
                    besti = i + 1 - k;
                    bestj = j + 1 - k;
                    bestsize = k;
                }
            }
            len = next;
        }
        return new int[] {besti, bestj, bestsize};
    }

    /** The characters of SequenceMatcher's matching blocks, summed. */
    private static int matches(String a, String b, int alo, int ahi, int blo, int bhi) {
        int[] m = longestMatch(a, b, alo, ahi, blo, bhi);
        int i = m[0];
        int j = m[1];
        int k = m[2];
        if (k == 0) {
            return 0;
        }
        int total = k;
        if (alo < i && blo < j) {
            total += matches(a, b, alo, i, blo, j);
        }
        if (i + k < ahi && j + k < bhi) {
            total += matches(a, b, i + k, ahi, j + k, bhi);
        }
        return total;
    }

    /** SequenceMatcher(None, a, b).ratio(). */
    static double similarity(String a, String b) {
        int total = a.length() + b.length();
        return total == 0 ? 1.0 : 2.0 * matches(a, b, 0, a.length(), 0, b.length()) / total;
    }

    /** The one of {@code choices} closest to a misspelt {@code word}, or none (ratio below 0.6). */
    static Optional<String> closest(String word, List<String> choices) {
        String best = null;
        double bestScore = 0.0;
        for (String c : choices) {
            double score = similarity(c, word); // difflib sets the choice as its first sequence
            if (score < 0.6) {
                continue;
            }
            if (best == null || score > bestScore || (score == bestScore && c.compareTo(best) > 0)) {
                best = c;
                bestScore = score;
            }
        }
        return Optional.ofNullable(best);
    }

    /** " (did you mean X?)" for the closest of {@code choices} to {@code word}, else "". */
    static String didYouMean(String word, List<String> choices) {
        return closest(word, choices).map(c -> " (did you mean " + c + "?)").orElse("");
    }
}
