function test_golden_m()
%TEST_GOLDEN_M  The pure .m backend: every golden head (first 200 steps, run with
%   sim.t_final = 0.1), its short-run summary and all 13 columns equal to the compiled
%   backend's, and the whole benchmark horizon once against the golden summary.
names = fxt_golden_names();
backends = fxt_compiled_backends();
for i = 1:numel(names)
    g = fxt_golden(names{i});
    sc = flexarm_set(g.scenario_struct, 'sim.t_final', 200 * g.scenario_struct.sim.dt);
    res = flexarm_simulate(sc, 'm');
    what = sprintf('%s [m, 200 steps]', names{i});
    fxt_true(strcmp(res.backend, 'm'), '%s: ran on %s', what, res.backend);
    fxt_true(numel(res.trace.t) == 201, '%s: %d samples, expected 201', what, numel(res.trace.t));
    fxt_compare_rows([what ' head'], res, g.head, g.columns, g.tolerance.trace_abs);
    ref = flexarm_simulate(sc, backends{1});
    fxt_compare_summary([what ' summary vs ' backends{1}], res.summary, ref.summary, 1e-12);
    for j = 1:numel(ref.columns)
        c = ref.columns{j};
        fxt_close(sprintf('%s column %s vs %s', what, c, backends{1}), res.trace.(c), ref.trace.(c), 1e-12);
    end
end
g = fxt_golden('benchmark');
res = flexarm_simulate(g.scenario_struct, 'm');
fxt_compare_summary('benchmark [m, full horizon] summary', res.summary, g.summary, g.tolerance.summary_abs);
fxt_compare_rows('benchmark [m, full horizon] samples', res, g.samples, g.columns, g.tolerance.trace_abs);
end
