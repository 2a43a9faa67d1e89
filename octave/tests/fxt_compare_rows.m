function fxt_compare_rows(what, res, rows, columns, tol)
%FXT_COMPARE_ROWS  Compare golden ROWS (k, t, q, q_ref, theta, J_hat, b_hat, error) with
%   the trace of RES at the same k, column by column within TOL.
k = rows(:, 1);
fxt_true(all(k == round(k)) && all(k >= 0), '%s: bad k column', what);
n = numel(res.trace.t);
fxt_true(max(k) + 1 <= n, '%s: golden has k = %d, trace has only %d samples', what, max(k), n);
for j = 2:numel(columns)
    got = res.trace.(columns{j})(k + 1);
    fxt_close(sprintf('%s: column %s', what, columns{j}), got, rows(:, j), tol);
end
end
