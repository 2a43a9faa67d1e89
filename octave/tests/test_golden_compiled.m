function test_golden_compiled()
%TEST_GOLDEN_COMPILED  One short round trip per compiled backend: the benchmark's golden head
%   (200 steps) and its 13 columns, t = k*dt. The gateways run the C++ core, whose every golden
%   file over the full horizon is the C++ suite's (cpp/tests/test_golden.cpp); test_golden_m
%   compares the .m backend with a compiled one on every golden head, test_golden_files runs
%   projection_active over its full horizon.
backends = fxt_compiled_backends();
g = fxt_golden('benchmark');
sc = flexarm_set(g.scenario_struct, 'sim.t_final', 200 * g.scenario_struct.sim.dt);
for b = 1:numel(backends)
    res = flexarm_simulate(sc, backends{b});
    what = sprintf('benchmark [%s, 200 steps]', backends{b});
    fxt_true(strcmp(res.backend, backends{b}), '%s: ran on %s', what, res.backend);
    fxt_compare_rows([what ' head'], res, g.head, g.columns, g.tolerance.trace_abs);
    fxt_true(numel(res.trace.t) == 201, '%s: %d samples, expected 201', what, numel(res.trace.t));
    fxt_true(isequal(res.trace.t, (0:200)' * res.scenario.sim.dt), '%s: t is not k*dt', what);
    for j = 1:numel(res.columns)
        fxt_true(isfield(res.trace, res.columns{j}) && numel(res.trace.(res.columns{j})) == 201, ...
            '%s: column %s missing or of the wrong length', what, res.columns{j});
    end
end
end
