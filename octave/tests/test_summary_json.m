function test_summary_json()
%TEST_SUMMARY_JSON  summary.json: the keys of spec/SEMANTICS.md in order, numbers that
%   read back as the same doubles, null for a non-finite number, atomic write.
d = fxt_tempdir('summary');
res = flexarm_simulate(flexarm_set(flexarm_default_scenario(), 'sim.t_final', 0.5));
file = fullfile(d, 'summary.json');
flexarm_write_summary(res.summary, file);
text = fileread(file);
back = jsondecode(text);
keys = {'status', 'reason', 'stop_time', 'steps', 'rms_error', 'max_abs_error', 'J_hat_final', ...
    'b_hat_final', 'q_final', 'q_dot_final', 'theta_final', 'theta_dot_final'};
fxt_true(isequal(fieldnames(back)', keys), 'summary.json keys: %s', strjoin(fieldnames(back)', ', '));
for i = 1:numel(keys)
    v = res.summary.(keys{i});
    if ischar(v)
        fxt_true(strcmp(back.(keys{i}), v), 'summary.json %s is "%s", expected "%s"', keys{i}, back.(keys{i}), v);
    else
        fxt_true(back.(keys{i}) == v, 'summary.json %s reads back as %.17g, expected %.17g', keys{i}, back.(keys{i}), v);
    end
end
fxt_true(~isempty(strfind(text, '"steps": 1000,')), 'steps is not written as an integer:\n%s', text);
s = res.summary;
s.rms_error = NaN;
s.reason = 'a "quoted" reason';
t2 = flexarm_write_summary(s);
fxt_true(~isempty(strfind(t2, '"rms_error": null')), 'NaN is not written as null:\n%s', t2);
back = jsondecode(t2);
fxt_true(strcmp(back.reason, s.reason), 'string escaping broke the reason: %s', back.reason);
fxt_true(isempty(dir(fullfile(d, '.*tmp'))), 'temporary file left');
rmdir(d, 's');
end
