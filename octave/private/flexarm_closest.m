function best = flexarm_closest(word, choices)
%FLEXARM_CLOSEST  The one of CHOICES (a cell of texts) closest to a misspelt WORD, or '' when none
%   is close (internal): the choice of Python's difflib.get_close_matches(word, choices, n=1,
%   cutoff=0.6), so that every tool suggests the same word (SequenceMatcher's ratio 2M/T over its
%   matching blocks, no junk; the best ratio wins, a tie goes to the greater choice).
best = '';
best_score = 0;
for i = 1:numel(choices)
    c = choices{i};
    score = ratio(c, word);   % difflib sets the choice as its first sequence
    if score < 0.6
        continue;
    end
    if isempty(best) || score > best_score || (score == best_score && greater(c, best))
        best = c;
        best_score = score;
    end
end
end

function r = ratio(a, b)
total = numel(a) + numel(b);
if total == 0
    r = 1;
else
    r = 2 * matches(a, b, 1, numel(a), 1, numel(b)) / total;
end
end

function m = matches(a, b, alo, ahi, blo, bhi)
% the characters of the matching blocks of a(alo:ahi) and b(blo:bhi) (inclusive bounds)
[i, j, k] = longest(a, b, alo, ahi, blo, bhi);
m = k;
if k == 0
    return;
end
if alo < i && blo < j
    m = m + matches(a, b, alo, i - 1, blo, j - 1);
end
if i + k <= ahi && j + k <= bhi
    m = m + matches(a, b, i + k, ahi, j + k, bhi);
end
end

function [besti, bestj, bestsize] = longest(a, b, alo, ahi, blo, bhi)
% difflib's find_longest_match without junk: the earliest longest block, in a, then in b
besti = alo;
bestj = blo;
bestsize = 0;
len = zeros(1, numel(b) + 1);
for i = alo:ahi
    nxt = zeros(1, numel(b) + 1);
    for j = blo:bhi
        if a(i) ~= b(j)
            continue;
        end
        if j > blo
            k = len(j - 1) + 1;
        else
            k = 1;
        end
        nxt(j) = k;
        if k > bestsize
            besti = i + 1 - k;
            bestj = j + 1 - k;
            bestsize = k;
        end
    end
    len = nxt;
end
end

function g = greater(a, b)
% a > b as Python compares texts (code point by code point; a prefix is the smaller)
n = min(numel(a), numel(b));
d = find(double(a(1:n)) ~= double(b(1:n)), 1);
if isempty(d)
    g = numel(a) > numel(b);
else
    g = double(a(d)) > double(b(d));
end
end
