function fxt_compare_summary(what, got, want, tol)
%FXT_COMPARE_SUMMARY  status, reason and steps equal; every other number within TOL.
fxt_true(strcmp(got.status, want.status), '%s: status %s, expected %s', what, got.status, want.status);
fxt_true(strcmp(got.reason, want.reason), '%s: reason "%s", expected "%s"', what, got.reason, want.reason);
fxt_true(got.steps == want.steps, '%s: steps %d, expected %d', what, got.steps, want.steps);
keys = {'stop_time', 'rms_error', 'max_abs_error', 'J_hat_final', 'b_hat_final', 'q_final', ...
    'q_dot_final', 'theta_final', 'theta_dot_final'};
for i = 1:numel(keys)
    fxt_close(sprintf('%s: summary.%s', what, keys{i}), got.(keys{i}), want.(keys{i}), tol);
end
end
