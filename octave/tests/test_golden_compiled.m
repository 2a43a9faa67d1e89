function test_golden_compiled()
%TEST_GOLDEN_COMPILED  Every golden file, full horizon, with each compiled backend:
%   summary, head (first 200 steps) and samples within the golden tolerances.
names = fxt_golden_names();
backends = fxt_compiled_backends();
for b = 1:numel(backends)
    for i = 1:numel(names)
        g = fxt_golden(names{i});
        res = flexarm_simulate(g.scenario_struct, backends{b});
        what = sprintf('%s [%s]', names{i}, backends{b});
        fxt_true(strcmp(res.backend, backends{b}), '%s: ran on %s', what, res.backend);
        fxt_compare_summary([what ' summary'], res.summary, g.summary, g.tolerance.summary_abs);
        fxt_compare_rows([what ' head'], res, g.head, g.columns, g.tolerance.trace_abs);
        fxt_compare_rows([what ' samples'], res, g.samples, g.columns, g.tolerance.trace_abs);
        n = g.summary.steps;
        fxt_true(numel(res.trace.t) == n + 1, '%s: %d samples, expected %d', what, numel(res.trace.t), n + 1);
        fxt_true(isequal(res.trace.t, (0:n)' * res.scenario.sim.dt), '%s: t is not k*dt', what);
        for j = 1:numel(res.columns)
            fxt_true(isfield(res.trace, res.columns{j}) && numel(res.trace.(res.columns{j})) == n + 1, ...
                '%s: column %s missing or of the wrong length', what, res.columns{j});
        end
    end
end
end
